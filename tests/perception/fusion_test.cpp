#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_support.h"
#include "wren/formats/manifest.h"
#include "wren/perception/perceive.h"

namespace wren::perception {
namespace {

using D = Direction;

TEST(Classify, SteeringAtTheEtaBoundaries) {
  const float eta = 0.1f;
  EXPECT_EQ(classify_steering(eta, eta), D::straight);
  EXPECT_EQ(classify_steering(-eta, eta), D::straight);
  EXPECT_EQ(classify_steering(std::nextafter(eta, 1.0f), eta), D::left);
  EXPECT_EQ(classify_steering(std::nextafter(-eta, -1.0f), eta), D::right);
  EXPECT_EQ(classify_steering(std::nextafter(eta, 0.0f), eta), D::straight);
  EXPECT_EQ(classify_steering(0.0f, eta), D::straight);
  EXPECT_EQ(classify_steering(1.0f, eta), D::left);
  EXPECT_EQ(classify_steering(-1.0f, eta), D::right);
  EXPECT_EQ(classify_steering(NAN, eta), D::straight);
}

TEST(Classify, ToFColumns) {
  const D expected[8] = {D::left,     D::left,  D::left,  D::straight,
                         D::straight, D::right, D::right, D::right};
  for (int c = 0; c < 8; ++c) EXPECT_EQ(classify_tof_column(c), expected[c]) << c;
}

// A ToF frame whose free column has class `tof`, with d_C far (full speed).
ToFFrame frame_free_towards(D tof) {
  ToFFrame f = test::uniform_frame(2500);
  if (tof == D::left) test::set_columns(f, 0, 1, 3900);
  if (tof == D::right) test::set_columns(f, 6, 7, 3900);
  if (tof == D::straight) test::set_columns(f, 3, 4, 3900);
  return f;
}

float steering_for(D cnn) {
  return cnn == D::left ? 0.5f : cnn == D::right ? -0.5f : 0.0f;
}

int sign(D d) {
  return d == D::left ? 1 : d == D::right ? -1 : 0;
}

// docs/perception.md stated as rules: opposite sides → no agreement, full rate towards
// the ToF's free side; agreement → full rate; one straight → half rate
// towards the other.
void expected_cell(D cnn, D tof, int& agreement, float& yaw_fraction) {
  const int a = sign(cnn);
  const int b = sign(tof);
  agreement = (a * b == -1) ? 0 : 1;
  if (a * b == -1)
    yaw_fraction = static_cast<float>(b);
  else if (a == b)
    yaw_fraction = static_cast<float>(a);
  else
    yaw_fraction = 0.5f * static_cast<float>(a + b);
}

TEST(Fusion, EveryCellOfTheDefaultTable) {
  const PerceptionParams params;  // fused, v_t 1.5, θ̇_t 60
  for (D cnn : {D::left, D::straight, D::right}) {
    for (D tof : {D::left, D::straight, D::right}) {
      SCOPED_TRACE(std::string(direction_name(cnn)) + "/" + std::string(direction_name(tof)));
      const ToFFrame f = frame_free_towards(tof);
      PerceptionState state;
      const PerceptionOutput out = perceive(params, state, CnnOutputs{steering_for(cnn), 0.2f}, &f);
      ASSERT_EQ(out.cnn_class, cnn);
      ASSERT_EQ(out.x_class, tof);
      ASSERT_GE(out.d_c_mm, 1400);
      int agreement = 0;
      float yaw_fraction = 0.0f;
      expected_cell(cnn, tof, agreement, yaw_fraction);
      EXPECT_EQ(out.agreement, agreement);
      EXPECT_EQ(out.yaw_rate_dps, yaw_fraction * 60.0f);
      EXPECT_EQ(out.forward_mps, agreement * 1.5f);
    }
  }
}

TEST(Fusion, DefaultTomlIsTheBuiltInTable) {
  const auto path = test::source_dir() / "models/fusion/default.toml";
  const FusionTable loaded = formats::load_fusion_table(path);
  const FusionTable built_in = default_fusion_table();
  EXPECT_EQ(loaded.agreement, built_in.agreement);
  EXPECT_EQ(loaded.yaw_half_steps, built_in.yaw_half_steps);
}

const char* kAllStraight = R"(
[left]
left = { agreement = 1, yaw = 0.0 }
straight = { agreement = 1, yaw = 0.0 }
right = { agreement = 1, yaw = 0.0 }
[straight]
left = { agreement = 1, yaw = 0.0 }
straight = { agreement = 1, yaw = 0.0 }
right = { agreement = 1, yaw = 0.0 }
[right]
left = { agreement = 1, yaw = 0.0 }
straight = { agreement = 1, yaw = 0.0 }
right = { agreement = 1, yaw = -0.5 }
)";

TEST(Fusion, ATableFromTextReplacesTheDefault) {
  PerceptionParams params;
  params.fusion.table = formats::parse_fusion_table(kAllStraight, "mine.toml");
  const ToFFrame f = frame_free_towards(D::left);
  PerceptionState state;
  const auto out = perceive(params, state, CnnOutputs{-0.5f, 0.0f}, &f);  // right vs left
  EXPECT_EQ(out.agreement, 1);
  EXPECT_EQ(out.yaw_rate_dps, 0.0f);
  EXPECT_EQ(out.forward_mps, 1.5f);
  const ToFFrame r = frame_free_towards(D::right);
  EXPECT_EQ(perceive(params, state, CnnOutputs{-0.5f, 0.0f}, &r).yaw_rate_dps, -30.0f);
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(Fusion, TableErrorsNameTheFileAndCell) {
  const std::string good = kAllStraight;
  const auto parse = [](const std::string& text) {
    return [text] { formats::parse_fusion_table(text, "t.toml"); };
  };
  test::expect_error(parse(replace(good, "right = { agreement = 1, yaw = -0.5 }", "")),
                     ErrorCode::invalid_config, {"t.toml", "missing cell cnn=right tof=right"});
  test::expect_error(parse(replace(good, "yaw = -0.5", "yaw = -0.7")), ErrorCode::invalid_config,
                     {"t.toml", "cnn=right tof=right", "-0.7"});
  test::expect_error(parse(replace(good, "yaw = -0.5", "yaw = 1.5")), ErrorCode::invalid_config,
                     {"cnn=right tof=right", "1.5"});
  test::expect_error(parse(replace(good, "right = { agreement = 1, yaw = -0.5 }",
                                   "right = { agreement = 2, yaw = -0.5 }")),
                     ErrorCode::invalid_config, {"cnn=right tof=right", "agreement 2"});
  test::expect_error(parse(replace(good, "yaw = -0.5", "yaw = -0.5, gain = 2")),
                     ErrorCode::invalid_config, {"unknown key 'right.right.gain'"});
  test::expect_error(parse(good + "[up]\nleft = { agreement = 1, yaw = 0.0 }\n"),
                     ErrorCode::invalid_config, {"unknown section [up]"});
  test::expect_error(parse(replace(good, "[straight]\nleft", "[straight]\nforward = 1\nleft")),
                     ErrorCode::invalid_config, {"[straight]", "unknown ToF class 'forward'"});
  test::expect_error(parse(replace(good, "yaw = -0.5", "yaw = \"half\"")),
                     ErrorCode::invalid_config, {"t.toml:", "'right.right.yaw' must be a number"});
  test::expect_error(parse("[left\n"), ErrorCode::invalid_config, {"t.toml:1:"});
  test::expect_error([] { formats::load_fusion_table("/nonexistent/table.toml"); }, ErrorCode::io,
                     {"/nonexistent/table.toml"});
}

TEST(Fusion, ValidateRejectsOutOfRangeCells) {
  FusionTable t = default_fusion_table();
  t.yaw_half_steps[static_cast<size_t>(fusion_cell(D::straight, D::left))] = 3;
  test::expect_error([&] { validate_fusion_table(t, "plan"); }, ErrorCode::invalid_config,
                     {"plan", "cnn=straight tof=left"});
  t = default_fusion_table();
  t.agreement[0] = 7;
  test::expect_error([&] { validate_fusion_table(t, "plan"); }, ErrorCode::invalid_config,
                     {"cnn=left tof=left", "agreement 7"});
}

}  // namespace
}  // namespace wren::perception
