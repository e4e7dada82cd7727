// Corrupted post-node parameters are rejected when the plan is bound.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "postproc_support.h"
#include "wren/runtime/post_process.h"

namespace wren {
namespace {

using postproc_test::expect_error;

fb::PostNodeT& node(fb::PlanT& plan, const std::string& kind) {
  for (auto& n : plan.post_nodes) {
    if (n->kind == kind) return *n;
  }
  throw std::logic_error("no node " + kind);
}

// Applies `corrupt` to a valid plan, packs it and expects bind to fail with
// invalid_plan mentioning `part`.
void expect_rejected(const std::function<void(fb::PlanT&)>& corrupt, const std::string& part) {
  auto plan = postproc_test::plan_with_post_nodes(perception::PerceptionParams{});
  corrupt(*plan);
  const auto bytes = pack_plan(*plan);
  const LoadedPlan loaded = load_plan_bytes(bytes, "bad.wplan");
  expect_error([&] { runtime::PostProcess post(*loaded.plan(), "bad.wplan"); },
               ErrorCode::invalid_plan, part);
}

TEST(Corrupt, TheUncorruptedPlanBinds) {
  auto plan = postproc_test::plan_with_post_nodes(perception::PerceptionParams{});
  const auto bytes = pack_plan(*plan);
  const LoadedPlan loaded = load_plan_bytes(bytes, "good.wplan");
  EXPECT_NO_THROW(runtime::PostProcess(*loaded.plan(), "good.wplan"));
}

TEST(Corrupt, BadFusionTableValues) {
  expect_rejected([](fb::PlanT& p) { node(p, "fusion").fusion->cells[2]->agreement = 2; },
                  "cnn=left tof=right");
  expect_rejected([](fb::PlanT& p) { node(p, "fusion").fusion->cells[4]->yaw_half_steps = 3; },
                  "cnn=straight tof=straight");
  expect_rejected([](fb::PlanT& p) { node(p, "fusion").fusion->cells.pop_back(); },
                  "8 table cells, expected 9");
  expect_rejected([](fb::PlanT& p) { node(p, "fusion").fusion->eta = 1.5f; }, "bad.wplan");
}

TEST(Corrupt, WrongKernel) {
  expect_rejected(
      [](fb::PlanT& p) { node(p, "local_perception").local_perception->kernel_q15.pop_back(); },
      "kernel_q15 has 24 weights, expected 25");
  expect_rejected(
      [](fb::PlanT& p) { node(p, "local_perception").local_perception->kernel_q15.clear(); },
      "kernel_q15 has 0 weights");
  // Sum still 32768 but not the Gaussian of the stored σ.
  expect_rejected(
      [](fb::PlanT& p) {
        auto& k = node(p, "local_perception").local_perception->kernel_q15;
        k[0] += 1;
        k[12] -= 1;
      },
      "bad.wplan");
  expect_rejected([](fb::PlanT& p) { node(p, "local_perception").local_perception->sigma = 2.0f; },
                  "bad.wplan");
  expect_rejected(
      [](fb::PlanT& p) {
        node(p, "local_perception").local_perception->invalid_zones =
            static_cast<fb::InvalidZonePolicy>(9);
      },
      "invalid_zones 9 unknown");
}

TEST(Corrupt, MissingNodesTablesAndFields) {
  expect_rejected([](fb::PlanT& p) { p.post_nodes.clear(); }, "no post-processing nodes");
  expect_rejected([](fb::PlanT& p) { p.post_nodes.erase(p.post_nodes.begin() + 4); },
                  "no 'control' post node");
  expect_rejected([](fb::PlanT& p) { node(p, "decode").decode.reset(); },
                  "post node 'decode' has no decode parameters");
  expect_rejected([](fb::PlanT& p) { node(p, "control").control->staircase.reset(); },
                  "lacks its staircase");
  expect_rejected([](fb::PlanT& p) { node(p, "filter").kind.clear(); },
                  "post node 'filter' has no kind");
  // An absent scalar reads as 0, which the parameter checks refuse.
  expect_rejected([](fb::PlanT& p) { node(p, "decode").decode->quantum = 0.0f; }, "bad.wplan");
  expect_rejected([](fb::PlanT& p) { node(p, "crop").crop->camera_width = 0; }, "bad.wplan");
  expect_rejected([](fb::PlanT& p) { node(p, "control").control->target_speed_mps = 0.0f; },
                  "bad.wplan");
  expect_rejected([](fb::PlanT& p) { node(p, "control").control->staircase->react_mm = 0; },
                  "bad.wplan");
  expect_rejected([](fb::PlanT& p) { node(p, "filter").filter->alpha_yaw = 1.0f; }, "bad.wplan");
  expect_rejected([](fb::PlanT& p) { p.post_mode = static_cast<fb::PerceptionMode>(5); },
                  "post_mode 5 unknown");
}

TEST(Corrupt, DuplicateNode) {
  expect_rejected(
      [](fb::PlanT& p) {
        auto copy = std::make_unique<fb::PostNodeT>();
        copy->kind = "crop";
        p.post_nodes.push_back(std::move(copy));
      },
      "two 'crop' post nodes");
}

TEST(Corrupt, CompilingInvalidParametersFails) {
  perception::PerceptionParams params;
  params.fusion.table.agreement[0] = 3;
  fb::PlanT plan;
  expect_error([&] { backend::append_post_nodes(plan, params, ""); }, ErrorCode::invalid_config,
               "cnn=left tof=left");
}

}  // namespace
}  // namespace wren
