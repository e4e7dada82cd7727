// Helpers for the post-node tests: plans carrying post nodes, field-by-field
// equality of perception parameters, and error checks.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wren/backend/post_nodes.h"
#include "wren/base/error.h"
#include "wren/perception/perceive.h"
#include "wren/schema/plan_reader.h"

namespace wren::postproc_test {

// A plan without layers (the post nodes do not look at them) carrying the
// post nodes of `params`, in object form so tests can corrupt it.
inline std::unique_ptr<fb::PlanT> plan_with_post_nodes(const perception::PerceptionParams& params) {
  auto plan = std::make_unique<fb::PlanT>();
  plan->schema_version = kPlanSchemaVersion;
  plan->input = 0;
  plan->outputs = {1};
  backend::append_post_nodes(*plan, params, "");
  return plan;
}

inline void expect_params_equal(const perception::PerceptionParams& a,
                                const perception::PerceptionParams& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.crop.camera_width, b.crop.camera_width);
  EXPECT_EQ(a.crop.camera_height, b.crop.camera_height);
  EXPECT_EQ(a.crop.top, b.crop.top);
  EXPECT_EQ(a.crop.left, b.crop.left);
  EXPECT_EQ(a.crop.width, b.crop.width);
  EXPECT_EQ(a.crop.height, b.crop.height);
  EXPECT_EQ(a.decode.quantum, b.decode.quantum);
  EXPECT_EQ(a.decode.steering_index, b.decode.steering_index);
  EXPECT_EQ(a.decode.collision_index, b.decode.collision_index);
  EXPECT_EQ(a.decode.collision_sigmoid, b.decode.collision_sigmoid);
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

// The repository root, from the WREN_SOURCE_DIR that ctest sets.
inline std::filesystem::path source_dir() {
  const char* dir = std::getenv("WREN_SOURCE_DIR");
  if (dir == nullptr) ADD_FAILURE() << "WREN_SOURCE_DIR is not set (run the tests through ctest)";
  return dir ? dir : ".";
}

// Runs `fn`, expects Error(code) whose message contains `part`.
inline void expect_error(const std::function<void()>& fn, ErrorCode code, const std::string& part) {
  try {
    fn();
    ADD_FAILURE() << "no error, expected one containing '" << part << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

}  // namespace wren::postproc_test
