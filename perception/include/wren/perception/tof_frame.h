// One frame of the VL53L5CX 8x8 Time-of-Flight sensor, as recorded in a
// flight's state_ToF.csv. Zone i is row i / 8, column i % 8 (row 0 first).
// Distances are integer millimetres, exactly as the sensor driver reports them.
#pragma once

#include <array>
#include <cstdint>

namespace wren::perception {

inline constexpr int kToFRows = 8;
inline constexpr int kToFCols = 8;
inline constexpr int kToFZones = kToFRows * kToFCols;

struct ToFZone {
  int32_t distance_mm = 0;       // int16 range in the driver; [-32768, 32767]
  uint8_t targets_detected = 0;  // number of targets the zone saw
  uint8_t target_status = 255;   // driver status code; 5 and 9 mean a valid range
};

struct ToFFrame {
  int64_t timestamp_ms = 0;
  std::array<ToFZone, kToFZones> zones{};
};

// A zone carries a usable distance when it saw a target with status 5 or 9.
constexpr bool zone_is_valid(const ToFZone& zone) {
  return zone.targets_detected >= 1 && (zone.target_status == 5 || zone.target_status == 9);
}

}  // namespace wren::perception
