// Fusion of global (CNN) and local (ToF) perception, docs/perception.md: θ_CNN and the
// ToF free column are each discretised to left / straight / right, and a 3x3
// table maps the pair to an agreement bit 1_a and a yaw rate that is a
// multiple of θ̇_t/2 in {+θ̇_t, +θ̇_t/2, 0, −θ̇_t/2, −θ̇_t} (positive = left).
//
// Default table (rows θ_CNN class, columns x_dmax class; cell = 1_a, yaw/θ̇_t),
// the same as models/fusion/default.toml:
//                ToF left     ToF straight   ToF right
//   CNN left     1, +1        1, +1/2        0, −1
//   CNN straight 1, +1/2      1,  0          1, −1/2
//   CNN right    0, +1        1, −1/2        1, −1
// Both agree → full rate; one says straight → half rate towards the other;
// opposite sides ("S") → 1_a = 0 (forward speed 0) and a full-rate rotation
// towards the side the depth map finds free.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "wren/perception/direction.h"

namespace wren::perception {

struct FusionTable {
  // Index cnn * 3 + tof (Direction numbering).
  std::array<uint8_t, 9> agreement{};      // 0 or 1
  std::array<int8_t, 9> yaw_half_steps{};  // yaw = steps · θ̇_t / 2, steps in [-2, 2]
};

constexpr int fusion_cell(Direction cnn, Direction tof) {
  return static_cast<int>(cnn) * kDirections + static_cast<int>(tof);
}

FusionTable default_fusion_table();

// Throws Error(invalid_config) naming `origin` and the cell ("cnn=left
// tof=right") when an agreement is not 0/1 or a yaw step is outside [-2, 2].
void validate_fusion_table(const FusionTable& table, std::string_view origin);

struct FusionParams {
  float eta = 0.1f;  // θ_CNN discretisation threshold, in [0, 1)
  FusionTable table = default_fusion_table();
};

}  // namespace wren::perception
