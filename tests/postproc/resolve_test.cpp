// runtime::resolve_perception: the one precedence of run, replay and
// accuracy (manifest > post nodes > defaults; quantum: manifest > post nodes
// > output scales > kDefaultOutputQuantum; heads: post nodes > Plan.heads).
#include <gtest/gtest.h>

#include "postproc_support.h"
#include "wren/runtime/post_process.h"

namespace wren::postproc_test {
namespace {

namespace p = perception;
using runtime::ManifestPerception;
using runtime::resolve_perception;

// A binding with heads 0 / 1 and, when `scaled`, output scales 0.002 / 0.004.
runtime::BoundPlan bound(bool scaled) {
  runtime::BoundPlan b;
  runtime::BoundTensor out;
  out.c = 2;
  if (scaled) out.channel_scales = {0.002, 0.004};
  b.tensors.push_back(out);
  b.outputs = {0};
  b.steering_index = 0;
  b.collision_index = 1;
  b.collision_sigmoid = true;
  return b;
}

// The plan's post nodes: slow, quantum 0.0005, heads swapped, no sigmoid.
p::PerceptionParams plan_params() {
  p::PerceptionParams params;
  params.control.target_speed_mps = 0.75f;
  params.decode.quantum = 0.0005f;
  params.decode.steering_index = 1;
  params.decode.collision_index = 0;
  params.decode.collision_sigmoid = false;
  return params;
}

ManifestPerception manifest(bool has_quantum) {
  ManifestPerception m;
  m.params.control.target_speed_mps = 1.25f;
  m.params.decode.quantum = 0.0003f;
  m.params.decode.collision_quantum = 0.001f;
  m.params.decode.steering_index = 2;  // never used: heads come from the plan
  m.params.decode.collision_index = 3;
  m.has_quantum = has_quantum;
  m.source = "m.toml";
  return m;
}

LoadedPlan bare_plan() {
  fb::PlanT plan;
  plan.schema_version = kPlanSchemaVersion;
  return load_plan_bytes(pack_plan(plan), "bare.wplan");
}

class Resolve : public ::testing::Test {
 protected:
  const fb::Plan& with_post() const { return *with_post_.plan(); }
  const fb::Plan& bare() const { return *bare_.plan(); }

  LoadedPlan with_post_ =
      load_plan_bytes(pack_plan(*plan_with_post_nodes(plan_params())), "post.wplan");
  LoadedPlan bare_ = bare_plan();
};

TEST_F(Resolve, PostNodesGiveEverythingWithoutAManifest) {
  const auto r = resolve_perception(with_post(), bound(true), "post.wplan", nullptr);
  EXPECT_EQ(r.params_source, "plan");
  EXPECT_EQ(r.quantum_source, "plan");
  EXPECT_EQ(r.params.control.target_speed_mps, 0.75f);
  EXPECT_EQ(r.params.decode.quantum, 0.0005f);
  EXPECT_EQ(r.params.decode.collision_quantum, 0.0f);
  EXPECT_EQ(r.params.decode.steering_index, 1);
  EXPECT_FALSE(r.params.decode.collision_sigmoid);
}

TEST_F(Resolve, AManifestWinsOverThePostNodesButNotForTheHeads) {
  const ManifestPerception m = manifest(true);
  const auto r = resolve_perception(with_post(), bound(true), "post.wplan", &m);
  EXPECT_EQ(r.params_source, "m.toml");
  EXPECT_EQ(r.quantum_source, "m.toml");
  EXPECT_EQ(r.params.control.target_speed_mps, 1.25f);
  EXPECT_EQ(r.params.decode.quantum, 0.0003f);
  EXPECT_EQ(r.params.decode.collision_quantum, 0.001f);
  EXPECT_EQ(r.params.decode.steering_index, 1);  // the post nodes'
  EXPECT_EQ(r.params.decode.collision_index, 0);
  EXPECT_FALSE(r.params.decode.collision_sigmoid);
}

TEST_F(Resolve, AManifestWithoutQuantumTakesThePlansQuantum) {
  const ManifestPerception m = manifest(false);
  const auto with = resolve_perception(with_post(), bound(true), "post.wplan", &m);
  EXPECT_EQ(with.quantum_source, "plan");
  EXPECT_EQ(with.params.decode.quantum, 0.0005f);
  EXPECT_EQ(with.params.decode.collision_quantum, 0.0f);
  EXPECT_EQ(with.params.control.target_speed_mps, 1.25f);

  const auto scaled = resolve_perception(bare(), bound(true), "bare.wplan", &m);
  EXPECT_EQ(scaled.quantum_source, "plan output scale");
  EXPECT_EQ(scaled.params.decode.quantum, 0.002f);
  EXPECT_EQ(scaled.params.decode.collision_quantum, 0.004f);

  const auto fallback = resolve_perception(bare(), bound(false), "bare.wplan", &m);
  EXPECT_EQ(fallback.quantum_source, "default");
  EXPECT_EQ(fallback.params.decode.quantum, p::kDefaultOutputQuantum);
  EXPECT_EQ(fallback.params.decode.collision_quantum, 0.0f);
}

TEST_F(Resolve, APlanWithoutPostNodesUsesItsHeadsAndScalesOrTheDefaults) {
  const auto scaled = resolve_perception(bare(), bound(true), "bare.wplan", nullptr);
  EXPECT_EQ(scaled.params_source, "default");
  EXPECT_EQ(scaled.quantum_source, "plan output scale");
  EXPECT_EQ(scaled.params.decode.quantum, 0.002f);
  EXPECT_EQ(scaled.params.control.target_speed_mps, p::ControlParams{}.target_speed_mps);

  runtime::BoundPlan heads = bound(false);
  heads.steering_index = 1;
  heads.collision_index = 0;
  heads.collision_sigmoid = false;
  const ManifestPerception m = manifest(true);
  const auto r = resolve_perception(bare(), heads, "bare.wplan", &m);
  EXPECT_EQ(r.quantum_source, "m.toml");
  EXPECT_EQ(r.params.decode.quantum, 0.0003f);
  EXPECT_EQ(r.params.decode.steering_index, 1);
  EXPECT_EQ(r.params.decode.collision_index, 0);
  EXPECT_FALSE(r.params.decode.collision_sigmoid);

  const auto fallback = resolve_perception(bare(), bound(false), "bare.wplan", nullptr);
  EXPECT_EQ(fallback.quantum_source, "default");
  EXPECT_EQ(fallback.params.decode.quantum, 0.0006f);  // the v3 flight firmware's
}

}  // namespace
}  // namespace wren::postproc_test
