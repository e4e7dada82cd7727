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

#include "expect_error.h"
#include "perception_params_equal.h"
#include "wren/backend/post_nodes.h"
#include "wren/base/error.h"
#include "wren/perception/perceive.h"
#include "wren/schema/plan_reader.h"

namespace wren::postproc_test {

using wren::test::expect_error;
using wren::test::source_dir;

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

}  // namespace wren::postproc_test
