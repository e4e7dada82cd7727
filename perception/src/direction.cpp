#include "wren/perception/direction.h"

#include "wren/base/error.h"

namespace wren::perception {

std::string_view direction_name(Direction d) {
  switch (d) {
    case Direction::left: return "left";
    case Direction::straight: return "straight";
    case Direction::right: return "right";
  }
  return "unknown";
}

std::optional<Direction> parse_direction(std::string_view name) {
  for (Direction d : {Direction::left, Direction::straight, Direction::right}) {
    if (name == direction_name(d)) return d;
  }
  return std::nullopt;
}

Direction classify_tof_column(int column) {
  WREN_ASSERT(column >= 0 && column < 8);
  if (column <= 2) return Direction::left;
  if (column >= 5) return Direction::right;
  return Direction::straight;
}

Direction classify_steering(float steering, float eta) {
  if (steering > eta) return Direction::left;
  if (steering < -eta) return Direction::right;
  return Direction::straight;  // includes ±η exactly, and NaN
}

}  // namespace wren::perception
