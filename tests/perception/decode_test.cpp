#include "wren/perception/decode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace wren::perception {
namespace {

// The int32 outputs of DORY's last golden file (header line, then one value
// per line such as "-3415.000,\").
std::vector<int32_t> golden_fc(const std::string& relative) {
  std::ifstream in(find_data(relative));
  std::string line;
  std::getline(in, line);  // "# fc (shape [2]),"
  std::vector<int32_t> values;
  while (std::getline(in, line)) {
    if (!line.empty()) values.push_back(static_cast<int32_t>(std::stod(line)));
  }
  return values;
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

TEST(Decode, NemoGoldenOutputs) {
  const auto raw = golden_fc("models/nemo-dronet/out_layer14.txt");
  ASSERT_EQ(raw, (std::vector<int32_t>{-3415, -503}));
  const CnnOutputs out = decode_outputs(raw, DecodeParams{});  // quantum 0.0006
  EXPECT_EQ(out.steering, -1.0f);                              // -3415 · 0.0006 = -2.049, clamped
  EXPECT_NEAR(out.collision, sigmoid(-503 * 0.0006), 1e-6);    // 0.42512...
  EXPECT_NEAR(out.collision, 0.4251175, 1e-6);
}

TEST(Decode, QuantlabGoldenOutputs) {
  const auto raw = golden_fc("models/quantlab-dronet-v3/out_layer14.txt");
  ASSERT_EQ(raw.size(), 2u);
  const CnnOutputs out = decode_outputs(raw, DecodeParams{});
  EXPECT_NEAR(out.steering, raw[0] * 0.0006, 1e-6);
  EXPECT_NEAR(out.collision, sigmoid(raw[1] * 0.0006), 1e-6);
}

TEST(Decode, ClampsSteeringBothWays) {
  const std::vector<int32_t> high{2000, 0};
  const std::vector<int32_t> low{-1667, 0};
  EXPECT_EQ(decode_outputs(high, DecodeParams{}).steering, 1.0f);
  EXPECT_EQ(decode_outputs(low, DecodeParams{}).steering, -1.0f);
  EXPECT_EQ(decode_outputs(high, DecodeParams{}).collision, 0.5f);  // sigmoid(0)
  const std::vector<int32_t> inside{1000, 0};
  EXPECT_NEAR(decode_outputs(inside, DecodeParams{}).steering, 0.6, 1e-6);
}

TEST(Decode, HeadIndicesAndSigmoidSwitch) {
  DecodeParams p;
  p.steering_index = 2;
  p.collision_index = 0;
  p.collision_sigmoid = false;
  p.quantum = 0.5f;
  const std::vector<int32_t> raw{1, 99, -1};
  const CnnOutputs out = decode_outputs(raw, p);
  EXPECT_EQ(out.steering, -0.5f);
  EXPECT_EQ(out.collision, 0.5f);
}

TEST(Decode, CollisionHeadHasItsOwnQuantumWhenGiven) {
  DecodeParams p;
  p.collision_sigmoid = false;
  p.quantum = 0.25f;
  const std::vector<int32_t> raw{2, 3};
  EXPECT_EQ(decode_outputs(raw, p).collision, 0.75f) << "0: the steering quantum";
  p.collision_quantum = 0.5f;
  const CnnOutputs out = decode_outputs(raw, p);
  EXPECT_EQ(out.steering, 0.5f);
  EXPECT_EQ(out.collision, 1.5f);
}

TEST(Decode, RejectsBadParamsAndShortOutputs) {
  DecodeParams p;
  p.quantum = 0.0f;
  test::expect_error([&] { validate_decode(p); }, ErrorCode::invalid_config, {"quantum"});
  p = DecodeParams{};
  p.collision_quantum = -1.0f;
  test::expect_error([&] { validate_decode(p); }, ErrorCode::invalid_config,
                     {"collision_quantum", "-1"});
  p = DecodeParams{};
  p.collision_index = 0;
  test::expect_error([&] { validate_decode(p); }, ErrorCode::invalid_config, {"distinct"});
  const std::vector<int32_t> one{5};
  test::expect_error([&] { decode_outputs(one, DecodeParams{}); }, ErrorCode::invalid_data,
                     {"at least 2", "got 1"});
}

}  // namespace
}  // namespace wren::perception
