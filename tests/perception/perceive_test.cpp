#include "wren/perception/perceive.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace wren::perception {
namespace {

using D = Direction;

// A map whose four central zones read `d_c_mm`, free towards the centre.
ToFFrame centre_at(int32_t d_c_mm) {
  ToFFrame f = test::uniform_frame(d_c_mm);
  return f;
}

TEST(Staircase, EachThresholdJustBelowAndAbove) {
  const StaircaseParams s;  // 1400 / 700 / 400 mm → 1, 0.5, 0.25, 0
  EXPECT_EQ(staircase_level(4000, s), 1.0f);
  EXPECT_EQ(staircase_level(1400, s), 1.0f);
  EXPECT_EQ(staircase_level(1399, s), 0.5f);
  EXPECT_EQ(staircase_level(700, s), 0.5f);
  EXPECT_EQ(staircase_level(699, s), 0.25f);
  EXPECT_EQ(staircase_level(400, s), 0.25f);
  EXPECT_EQ(staircase_level(399, s), 0.0f);
  EXPECT_EQ(staircase_level(0, s), 0.0f);
}

TEST(Staircase, DrivesTheFusedForwardSpeed) {
  PerceptionParams params;
  params.local.tie_break = ArgmaxTieBreak::nearest_centre;  // uniform map → straight
  const struct {
    int32_t d_c_mm;
    float forward_mps;
  } cases[] = {{1400, 1.5f},  {1399, 0.75f}, {700, 0.75f},
               {699, 0.375f}, {400, 0.375f}, {399, 0.0f}};
  for (const auto& c : cases) {
    PerceptionState state;
    const ToFFrame f = centre_at(c.d_c_mm);
    const auto out = perceive(params, state, CnnOutputs{0.0f, 0.0f}, &f);
    EXPECT_EQ(out.d_c_mm, c.d_c_mm);
    EXPECT_EQ(out.x_class, D::straight);
    EXPECT_EQ(out.agreement, 1);
    EXPECT_EQ(out.forward_mps, c.forward_mps) << c.d_c_mm;
    EXPECT_EQ(out.yaw_rate_dps, 0.0f);
  }
}

TEST(Staircase, CustomLevels) {
  StaircaseParams s;
  s.react_mm = 2000;
  s.slow_mm = 1000;
  s.stop_mm = 500;
  s.level_react = 0.8f;
  s.level_slow = 0.4f;
  s.level_stop = 0.1f;
  EXPECT_EQ(staircase_level(1999, s), 0.8f);
  EXPECT_EQ(staircase_level(999, s), 0.4f);
  EXPECT_EQ(staircase_level(499, s), 0.1f);
}

TEST(Modes, GlobalUsesTheFlightCodeLaw) {
  PerceptionParams params;
  params.mode = PerceptionMode::global;
  PerceptionState state;
  const ToFFrame f = test::uniform_frame(300);  // would stop a fused drone
  const auto out = perceive(params, state, CnnOutputs{0.5f, 0.25f}, &f);
  EXPECT_EQ(out.forward_mps, 1.5f * 0.75f);
  EXPECT_EQ(out.yaw_rate_dps, 30.0f);
  EXPECT_EQ(out.agreement, 1);
  EXPECT_EQ(out.d_c_mm, 300);  // still reported
  const auto no_tof = perceive(params, state, CnnOutputs{-1.0f, 1.0f}, nullptr);
  EXPECT_EQ(no_tof.forward_mps, 0.0f);
  EXPECT_EQ(no_tof.yaw_rate_dps, -60.0f);
  EXPECT_EQ(no_tof.x_dmax, -1);
  EXPECT_EQ(no_tof.d_c_mm, -1);
}

TEST(Modes, LocalForcesCollisionAndSteeringToZero) {
  PerceptionParams local;
  local.mode = PerceptionMode::local;
  local.filter.emergency_brake = true;
  PerceptionParams fused;
  ToFFrame f = test::uniform_frame(1000);
  test::set_columns(f, 6, 7, 3000);  // free on the right
  for (const CnnOutputs cnn : {CnnOutputs{0.9f, 0.95f}, CnnOutputs{-0.7f, 0.0f}}) {
    PerceptionState s1;
    PerceptionState s2;
    const auto out = perceive(local, s1, cnn, &f);
    const auto reference = perceive(fused, s2, CnnOutputs{0.0f, 0.0f}, &f);
    EXPECT_EQ(out.steering, 0.0f);
    EXPECT_EQ(out.collision, 0.0f);
    EXPECT_EQ(out.cnn_class, D::straight);
    EXPECT_FALSE(out.braked);
    EXPECT_EQ(out.x_class, D::right);
    EXPECT_EQ(out.agreement, reference.agreement);
    EXPECT_EQ(out.yaw_rate_dps, reference.yaw_rate_dps);
    EXPECT_EQ(out.forward_mps, reference.forward_mps);
    EXPECT_EQ(out.yaw_rate_dps, -30.0f);      // half rate towards the free side
    EXPECT_EQ(out.forward_mps, 0.5f * 1.5f);  // d_C = 1000 mm
  }
}

TEST(Modes, FusedAndLocalNeedAToFFrame) {
  PerceptionParams params;
  PerceptionState state;
  test::expect_error([&] { perceive(params, state, CnnOutputs{}, nullptr); },
                     ErrorCode::invalid_data, {"'fused'", "ToF frame"});
  params.mode = PerceptionMode::local;
  test::expect_error([&] { perceive(params, state, CnnOutputs{}, nullptr); },
                     ErrorCode::invalid_data, {"'local'"});
}

TEST(Modes, NamesRoundTrip) {
  for (auto m : {PerceptionMode::fused, PerceptionMode::global, PerceptionMode::local}) {
    EXPECT_EQ(parse_mode(mode_name(m)), m);
  }
  EXPECT_FALSE(parse_mode("hybrid").has_value());
}

TEST(Filters, LowPassSmoothsAcrossFramesFromZero) {
  PerceptionParams params;
  params.mode = PerceptionMode::global;
  params.filter.low_pass = true;
  params.filter.alpha_forward = 0.25f;
  params.filter.alpha_yaw = 0.5f;
  PerceptionState state;
  double forward = 0.0;
  double yaw = 0.0;
  for (int step = 0; step < 5; ++step) {
    const auto out = perceive(params, state, CnnOutputs{1.0f, 0.0f}, nullptr);
    forward = 0.75 * 1.5 + 0.25 * forward;
    yaw = 0.5 * 60.0 + 0.5 * yaw;
    EXPECT_NEAR(out.forward_mps, forward, 1e-5) << step;
    EXPECT_NEAR(out.yaw_rate_dps, yaw, 1e-4) << step;
    EXPECT_EQ(state.forward_mps, out.forward_mps);
  }
  PerceptionState fresh;  // states are independent
  EXPECT_NEAR(perceive(params, fresh, CnnOutputs{1.0f, 0.0f}, nullptr).forward_mps, 0.75 * 1.5,
              1e-6);
}

TEST(Filters, LowPassIsOffByDefault) {
  PerceptionParams params;
  params.mode = PerceptionMode::global;
  PerceptionState state;
  perceive(params, state, CnnOutputs{1.0f, 0.0f}, nullptr);
  EXPECT_EQ(perceive(params, state, CnnOutputs{0.0f, 1.0f}, nullptr).forward_mps, 0.0f);
}

TEST(Filters, EmergencyBrakeAboveTheThreshold) {
  PerceptionParams params;
  params.mode = PerceptionMode::global;
  PerceptionState state;
  EXPECT_FALSE(perceive(params, state, CnnOutputs{0.0f, 0.9f}, nullptr).braked);  // off
  params.filter.emergency_brake = true;
  const auto at = perceive(params, state, CnnOutputs{0.0f, 0.7f}, nullptr);
  EXPECT_FALSE(at.braked);  // not above 0.7
  EXPECT_GT(at.forward_mps, 0.0f);
  const auto above = perceive(params, state, CnnOutputs{0.5f, 0.71f}, nullptr);
  EXPECT_TRUE(above.braked);
  EXPECT_EQ(above.forward_mps, 0.0f);
  EXPECT_EQ(above.yaw_rate_dps, 30.0f);  // the brake leaves the yaw rate alone

  // Fused: the brake overrides an agreeing table cell.
  params.mode = PerceptionMode::fused;
  const ToFFrame f = test::uniform_frame(3000);
  const auto fused = perceive(params, state, CnnOutputs{0.0f, 0.8f}, &f);
  EXPECT_TRUE(fused.braked);
  EXPECT_EQ(fused.forward_mps, 0.0f);

  // With the low-pass, the braked value is what the next frame smooths from.
  params.mode = PerceptionMode::global;
  params.filter.low_pass = true;
  params.filter.alpha_forward = 0.5f;
  PerceptionState s;
  perceive(params, s, CnnOutputs{0.0f, 0.9f}, nullptr);
  EXPECT_EQ(s.forward_mps, 0.0f);
  EXPECT_NEAR(perceive(params, s, CnnOutputs{0.0f, 0.0f}, nullptr).forward_mps, 0.75, 1e-6);
}

TEST(Validate, RejectsBadParameters) {
  EXPECT_NO_THROW(validate_perception(PerceptionParams{}));
  PerceptionParams p;
  p.fusion.eta = 1.0f;
  test::expect_error([&] { validate_perception(p); }, ErrorCode::invalid_config, {"eta"});
  p = PerceptionParams{};
  p.control.staircase.slow_mm = 1500;
  test::expect_error([&] { validate_perception(p); }, ErrorCode::invalid_config,
                     {"react > slow > stop"});
  p = PerceptionParams{};
  p.control.staircase.level_slow = 0.9f;
  test::expect_error([&] { validate_perception(p); }, ErrorCode::invalid_config, {"levels"});
  p = PerceptionParams{};
  p.control.target_speed_mps = -1.0f;
  test::expect_error([&] { validate_perception(p); }, ErrorCode::invalid_config,
                     {"target_speed_mps"});
  p = PerceptionParams{};
  p.filter.alpha_yaw = 1.0f;
  test::expect_error([&] { validate_perception(p); }, ErrorCode::invalid_config, {"alpha"});
}

}  // namespace
}  // namespace wren::perception
