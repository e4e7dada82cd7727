// Per-channel activation scales in the PTQ lowering, on a two-conv graph
// small enough to check by hand: conv A (1 -> 2 channels, signed output
// with one scale per channel) read by conv B (2 -> 1), whose weights fold
// the channel scales and whose rounding sees the moments rescaled to match.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "float_graph.h"
#include "ptq_lowering.h"
#include "ptq_rounding.h"
#include "wren/frontend/heads.h"

namespace wren::frontend {
namespace {

kernels::Conv2dParams pointwise(int in_c, int out_c) {
  kernels::Conv2dParams p;
  p.in_h = p.in_w = p.out_h = p.out_w = 4;
  p.in_c = in_c;
  p.out_c = out_c;
  return p;
}

FloatGraph two_convs() {
  FloatGraph g;
  g.name = "two_convs";
  g.tensors = {{"x", {4, 4, 1}, true}, {"a", {4, 4, 2}, false}, {"b", {4, 4, 1}, false}};
  g.input = 0;
  g.output = 2;
  FloatOp a;
  a.name = "A";
  a.inputs = {0};
  a.output = 1;
  a.conv = pointwise(1, 2);
  a.weights = {1.0, -0.5};  // each its channel's max: codes 127 and -127, exact
  a.bias = {0.0, 0.0};
  FloatOp b;
  b.name = "B";
  b.inputs = {1};
  b.output = 2;
  b.conv = pointwise(2, 1);
  b.conv.k_h = b.conv.k_w = 3;
  b.conv.pad_top = b.conv.pad_left = b.conv.pad_bottom = b.conv.pad_right = 1;
  for (int k = 0; k < 18; ++k) b.weights.push_back(0.5 * std::sin(1.0 + 2.3 * k));  // (ky, kx, c)
  b.bias = {0.01};
  g.ops = {a, b};
  return g;
}

PtqCalibration calibration() {
  PtqCalibration c;
  c.thresholds = {0.0, 2.0, 1.0};
  c.channel_thresholds = {{}, {2.0, 0.25}, {}};  // channel 1 is 8x narrower
  c.conv_moments.resize(2);
  // Correlated patches: a common level plus detail.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd x(18, 60);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const double level = n(rng);
    for (Eigen::Index k = 0; k < x.rows(); ++k) x(k, j) = level + 0.3 * n(rng);
  }
  c.conv_moments[1] = x * x.transpose();
  return c;
}

TEST(ChannelScales, TheReaderFoldsThemIntoItsWeightsAndMoments) {
  const ir::Graph g = lower_quantized(two_convs(), calibration(), {1.0 / 255.0});
  const ir::Tensor& a = g.tensor(g.ops[0].output);
  ASSERT_EQ(a.channel_scales.size(), 2u);
  EXPECT_EQ(a.scale, 0.0);
  EXPECT_DOUBLE_EQ(a.channel_scales[0], 2.0 / 127);
  EXPECT_DOUBLE_EQ(a.channel_scales[1], 0.25 / 127);
  // B reads A at s_ref = 2/127: input channel 1's weights times 1/8, and its
  // codes read as multiples of s_ref are 8x its real values, so the moments
  // become H' = D H D with D = 8 on channel 1's positions.
  const FloatGraph f = two_convs();
  std::vector<double> folded = f.ops[1].weights;
  Eigen::VectorXd d(18);
  double m = 0.0;
  for (std::size_t k = 0; k < folded.size(); ++k) {
    const double gain = k % 2 == 1 ? 1.0 / 8.0 : 1.0;
    folded[k] *= gain;
    d(static_cast<Eigen::Index>(k)) = 1.0 / gain;
    m = std::max(m, std::fabs(folded[k]));
  }
  const std::vector<double> s_w{m / 127.0};
  const Eigen::MatrixXd h = d.asDiagonal() * calibration().conv_moments[1] * d.asDiagonal();
  const ir::Op& b = g.ops[1];
  EXPECT_EQ(b.weights, round_with_error_feedback(folded, s_w, h));
  EXPECT_NE(b.weights, round_with_error_feedback(folded, s_w, calibration().conv_moments[1]))
      << "the unscaled moments would round differently: the check above can fail";
  EXPECT_EQ(b.rq.mul.size(), 1u);
}

TEST(ChannelScales, EachChannelIsDecodedWithItsOwnStep) {
  const ir::Graph g = lower_quantized(two_convs(), calibration(), {1.0 / 255.0});
  formats::GrayImage img;
  img.width = img.height = 4;
  for (int i = 0; i < 16; ++i) img.pixels.push_back(static_cast<uint8_t>(i * 17));  // 0..255
  const std::vector<ir::TensorData> out = run_quantized(g, img);
  ASSERT_EQ(out.size(), 2u);
  const ir::Tensor& a = g.tensor(g.ops[0].output);
  for (int px = 0; px < 16; ++px) {
    const double x = img.pixels[static_cast<std::size_t>(px)] / 255.0;
    // Channel 0: x in [0, 1] at step 2/127; channel 1: -x/2 at step 0.25/127,
    // saturating at -128 steps (int8 without a clip).
    const double y[2] = {x, -0.5 * x};
    for (int c = 0; c < 2; ++c) {
      const double s = a.channel_scales[c];
      const double want = std::clamp(y[c], -128 * s, 127 * s);
      const double got = out[0].at(static_cast<std::size_t>(px * 2 + c)) * s;
      EXPECT_LE(std::fabs(got - want), s * 0.5 * (1 + 1e-9)) << "pixel " << px << " channel " << c;
    }
  }
}

}  // namespace
}  // namespace wren::frontend
