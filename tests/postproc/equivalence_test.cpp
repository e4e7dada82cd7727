// Running the plan's post nodes equals calling perception/ directly, for all
// three modes, over every ToF frame of a recorded flight.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "postproc_support.h"
#include "wren/base/data_path.h"
#include "wren/formats/tof_csv.h"
#include "wren/runtime/post_process.h"

namespace wren {
namespace {

namespace p = perception;

void expect_outputs_equal(const p::PerceptionOutput& a, const p::PerceptionOutput& b,
                          size_t frame) {
  EXPECT_EQ(a.x_dmax, b.x_dmax) << "frame " << frame;
  EXPECT_EQ(a.x_class, b.x_class) << "frame " << frame;
  EXPECT_EQ(a.d_c_mm, b.d_c_mm) << "frame " << frame;
  EXPECT_EQ(a.steering, b.steering) << "frame " << frame;
  EXPECT_EQ(a.collision, b.collision) << "frame " << frame;
  EXPECT_EQ(a.cnn_class, b.cnn_class) << "frame " << frame;
  EXPECT_EQ(a.agreement, b.agreement) << "frame " << frame;
  EXPECT_EQ(a.yaw_rate_dps, b.yaw_rate_dps) << "frame " << frame;
  EXPECT_EQ(a.forward_mps, b.forward_mps) << "frame " << frame;
  EXPECT_EQ(a.braked, b.braked) << "frame " << frame;
}

// Raw FC outputs that sweep both heads over their range (steering beyond
// the clamp, collision logits on both sides), deterministic per frame.
std::array<int32_t, 2> raw_outputs(size_t frame) {
  const auto i = static_cast<int32_t>(frame);
  return {(i * 397) % 4001 - 2000, (i * 131) % 6001 - 3000};
}

void check_flight(const p::PerceptionParams& params) {
  const auto frames = formats::read_tof_csv(find_data("data/flights/O0/state_ToF.csv"));
  ASSERT_GT(frames.size(), 100u);
  auto plan = postproc_test::plan_with_post_nodes(params);
  const auto bytes = pack_plan(*plan);
  const LoadedPlan loaded = load_plan_bytes(bytes, "equivalence");
  const runtime::PostProcess post(*loaded.plan(), "equivalence");

  int fused_disagreements = 0;
  for (p::PerceptionMode mode :
       {p::PerceptionMode::fused, p::PerceptionMode::global, p::PerceptionMode::local}) {
    p::PerceptionParams direct = params;
    direct.mode = mode;
    p::PerceptionState plan_state, direct_state;
    for (size_t k = 0; k < frames.size(); ++k) {
      const auto raw = raw_outputs(k);
      const p::PerceptionOutput got = post.run(raw, &frames[k], mode, plan_state);
      const p::PerceptionOutput want =
          p::perceive(direct, direct_state, p::decode_outputs(raw, direct.decode), &frames[k]);
      expect_outputs_equal(got, want, k);
      if (mode == p::PerceptionMode::fused && got.agreement == 0) ++fused_disagreements;
    }
    EXPECT_EQ(plan_state.forward_mps, direct_state.forward_mps);
    EXPECT_EQ(plan_state.yaw_rate_dps, direct_state.yaw_rate_dps);
  }
  // The sweep reaches the table's veto cells, so agreement is exercised too.
  EXPECT_GT(fused_disagreements, 0);
}

TEST(Equivalence, DefaultParametersOverFlightO0) {
  check_flight(p::PerceptionParams{});
}

TEST(Equivalence, LowPassBrakeAndOtherPolicyOverFlightO0) {
  p::PerceptionParams params;
  params.filter.low_pass = true;
  params.filter.emergency_brake = true;
  params.filter.brake_collision = 0.6f;
  params.local = p::local_perception_params(1.4f);
  params.local.invalid_zones = p::InvalidZonePolicy::nearest_valid;
  params.local.tie_break = p::ArgmaxTieBreak::nearest_centre;
  check_flight(params);
}

}  // namespace
}  // namespace wren
