// Field-by-field equality of perception parameters for tests (each field
// its own expectation, so that a failure names the field).
#pragma once

#include <gtest/gtest.h>

#include "wren/perception/perceive.h"

namespace wren::test {

inline void expect_perception_params_equal(const perception::PerceptionParams& a,
                                           const perception::PerceptionParams& b,
                                           bool compare_quantum = true) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.crop.camera_width, b.crop.camera_width);
  EXPECT_EQ(a.crop.camera_height, b.crop.camera_height);
  EXPECT_EQ(a.crop.top, b.crop.top);
  EXPECT_EQ(a.crop.left, b.crop.left);
  EXPECT_EQ(a.crop.width, b.crop.width);
  EXPECT_EQ(a.crop.height, b.crop.height);
  if (compare_quantum) {
    EXPECT_EQ(a.decode.quantum, b.decode.quantum);
  }
  EXPECT_EQ(a.decode.steering_index, b.decode.steering_index);
  EXPECT_EQ(a.decode.collision_index, b.decode.collision_index);
  EXPECT_EQ(a.decode.collision_sigmoid, b.decode.collision_sigmoid);
  EXPECT_EQ(a.decode.collision_quantum, b.decode.collision_quantum);
  EXPECT_EQ(a.local.sigma, b.local.sigma);
  EXPECT_EQ(a.local.max_range_mm, b.local.max_range_mm);
  EXPECT_EQ(a.local.invalid_zones, b.local.invalid_zones);
  EXPECT_EQ(a.local.tie_break, b.local.tie_break);
  EXPECT_EQ(a.local.kernel_q15, b.local.kernel_q15);
  EXPECT_EQ(a.fusion.eta, b.fusion.eta);
  EXPECT_EQ(a.fusion.table.agreement, b.fusion.table.agreement);
  EXPECT_EQ(a.fusion.table.yaw_half_steps, b.fusion.table.yaw_half_steps);
  EXPECT_EQ(a.control.target_speed_mps, b.control.target_speed_mps);
  EXPECT_EQ(a.control.max_yaw_rate_dps, b.control.max_yaw_rate_dps);
  EXPECT_EQ(a.control.target_height_m, b.control.target_height_m);
  EXPECT_EQ(a.control.staircase.react_mm, b.control.staircase.react_mm);
  EXPECT_EQ(a.control.staircase.slow_mm, b.control.staircase.slow_mm);
  EXPECT_EQ(a.control.staircase.stop_mm, b.control.staircase.stop_mm);
  EXPECT_EQ(a.control.staircase.level_far, b.control.staircase.level_far);
  EXPECT_EQ(a.control.staircase.level_react, b.control.staircase.level_react);
  EXPECT_EQ(a.control.staircase.level_slow, b.control.staircase.level_slow);
  EXPECT_EQ(a.control.staircase.level_stop, b.control.staircase.level_stop);
  EXPECT_EQ(a.filter.low_pass, b.filter.low_pass);
  EXPECT_EQ(a.filter.alpha_forward, b.filter.alpha_forward);
  EXPECT_EQ(a.filter.alpha_yaw, b.filter.alpha_yaw);
  EXPECT_EQ(a.filter.emergency_brake, b.filter.emergency_brake);
  EXPECT_EQ(a.filter.brake_collision, b.filter.brake_collision);
}

}  // namespace wren::test
