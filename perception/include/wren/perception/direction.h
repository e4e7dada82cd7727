// The three-way direction that both the CNN's steering and the ToF map's
// free column are discretised to before fusion.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace wren::perception {

// Numbering is the row/column order of the fusion table.
enum class Direction : uint8_t { left = 0, straight = 1, right = 2 };
inline constexpr int kDirections = 3;

std::string_view direction_name(Direction d);  // "left", "straight", "right"
std::optional<Direction> parse_direction(std::string_view name);

// ToF column class: columns 0-2 left, 3-4 straight, 5-7 right.
Direction classify_tof_column(int column);

// θ_CNN class: θ > η left, θ < −η right, else straight (θ = ±η is straight).
Direction classify_steering(float steering, float eta);

}  // namespace wren::perception
