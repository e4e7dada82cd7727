// Reader for the flight recordings' state_ToF.csv (VL53L5CX 8x8 frames).
//
// Format: frames of 65 lines. A header `t,0,0` (t = timestamp in ms, the two
// other fields exactly 0), then 64 zone lines
// `distance_mm,targets_detected,target_status`, zone-major (row 0 first).
// Integers only; distance in [-32768, 32767] (the driver's int16), targets
// and status in [0, 255]. A trailing '\r' (CRLF files) and a final newline
// are accepted; blank lines are not.
//
// Every malformed file is an Error(invalid_data) naming the file and line:
// a wrong field count, a non-numeric or out-of-range field, a header with
// non-zero fields, a timestamp that decreases, an empty file, and a
// truncated last frame (an error, not dropped: all four recorded flights
// end on a complete frame, so a partial one means a damaged file).
//
// Hard limits keep a bad file from making the reader allocate absurdly: at
// most kToFMaxFileBytes bytes and 80 characters per line, so the frames take
// at most 1.4 times the file's size (a frame is ≥ 390 bytes of text, 520 in
// memory).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "wren/perception/tof_frame.h"

namespace wren::formats {

inline constexpr std::uintmax_t kToFMaxFileBytes = 256u << 20;
inline constexpr size_t kToFMaxLineChars = 80;
inline constexpr int kToFLinesPerFrame = 1 + perception::kToFZones;

// Throws Error(io) when the file cannot be read, Error(invalid_data) as above.
std::vector<perception::ToFFrame> read_tof_csv(const std::filesystem::path& path);

// Parses CSV text; `origin` names it in error messages.
std::vector<perception::ToFFrame> parse_tof_csv(std::string_view text, std::string_view origin);

// Index of the frame whose timestamp is nearest `timestamp_ms`; on a tie
// (equidistant, or repeated timestamps) the earliest frame. `frames` must be
// non-empty and sorted by time (as read_tof_csv guarantees).
size_t nearest_tof_frame(const std::vector<perception::ToFFrame>& frames, int64_t timestamp_ms);

}  // namespace wren::formats
