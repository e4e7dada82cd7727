// Pooled copies in the PTQ lowering, on a graph small enough to check by
// hand: conv A (1 -> 2 channels, one scale per channel) read only by a 2x2
// max pool P, read by conv B. With k copies, A and P become one
// conv2d_maxpool whose k copies per channel sum to the value at 1/k of the
// channel's step; B repeats each weight over the copies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "float_graph.h"
#include "ptq_lowering.h"
#include "wren/evaluation/ptq_accuracy.h"
#include "wren/frontend/heads.h"

namespace wren::frontend {
namespace {

FloatGraph conv_pool_conv() {
  FloatGraph g;
  g.name = "conv_pool_conv";
  g.tensors = {{"x", {6, 6, 1}, true},
               {"a", {6, 6, 2}, false},
               {"p", {3, 3, 2}, false},
               {"b", {3, 3, 1}, false}};
  g.input = 0;
  g.output = 3;
  FloatOp a;
  a.name = "A";
  a.inputs = {0};
  a.output = 1;
  a.conv.in_h = a.conv.in_w = a.conv.out_h = a.conv.out_w = 6;
  a.conv.in_c = 1, a.conv.out_c = 2;
  a.weights = {1.0, -0.5};
  a.bias = {0.0, 0.0};
  a.source_nodes = {"A"};
  FloatOp p;
  p.name = "P";
  p.type = FloatOpType::maxpool;
  p.inputs = {1};
  p.output = 2;
  p.pool.in_h = p.pool.in_w = 6, p.pool.c = 2, p.pool.out_h = p.pool.out_w = 3;
  p.source_nodes = {"P"};
  FloatOp b;
  b.name = "B";
  b.inputs = {2};
  b.output = 3;
  b.conv.in_h = b.conv.in_w = b.conv.out_h = b.conv.out_w = 3;
  b.conv.in_c = 2, b.conv.out_c = 1;
  b.weights = {0.7, -0.3};
  b.bias = {0.01};
  g.ops = {a, p, b};
  return g;
}

PtqCalibration calibration() {
  PtqCalibration c;
  c.thresholds = {0.0, 2.0, 2.0, 1.0};
  c.channel_thresholds = {{}, {2.0, 0.25}, {}, {}};
  return c;
}

formats::GrayImage ramp() {
  formats::GrayImage img;
  img.width = img.height = 6;
  for (int i = 0; i < 36; ++i) img.pixels.push_back(static_cast<uint8_t>((i * 53) % 256));
  return img;
}

TEST(PooledCopies, OneCopyKeepsConvAndPoolApart) {
  const ir::Graph g = lower_quantized(conv_pool_conv(), calibration(), {.pooled_copies = 1});
  ASSERT_EQ(g.ops.size(), 3u);
  EXPECT_EQ(g.ops[0].type, ir::OpType::conv2d);
  EXPECT_EQ(g.ops[1].type, ir::OpType::maxpool);
}

TEST(PooledCopies, CopiesSumToTheMaxAtAFinerStep) {
  const ir::Graph plain = lower_quantized(conv_pool_conv(), calibration(), {.pooled_copies = 1});
  for (int k : {2, 4}) {
    SCOPED_TRACE(k);
    const ir::Graph g = lower_quantized(conv_pool_conv(), calibration(), {.pooled_copies = k});
    ASSERT_EQ(g.ops.size(), 2u);
    const ir::Op& fused = g.ops[0];
    ASSERT_EQ(fused.type, ir::OpType::conv2d_maxpool);
    EXPECT_EQ(fused.name, "A+P");
    EXPECT_EQ(fused.source_nodes, (std::vector<std::string>{"A", "P"}));
    EXPECT_EQ(fused.conv_pool().copies, k);
    EXPECT_EQ(fused.weights, plain.ops[0].weights) << "one filter per channel, not per copy";
    const ir::Tensor& t = g.tensor(fused.output);
    EXPECT_EQ(t.name, "p");
    EXPECT_EQ(t.copies, k);
    ASSERT_EQ(t.shape, (ir::Shape{3, 3, 2 * k}));
    ASSERT_EQ(t.channel_scales.size(), static_cast<std::size_t>(2 * k));
    const double step[2] = {2.0 / 127 / k, 0.25 / 127 / k};
    for (int q = 0; q < 2 * k; ++q) EXPECT_DOUBLE_EQ(t.channel_scales[q], step[q / k]);

    const formats::GrayImage img = ramp();
    const std::vector<ir::TensorData> out = run_quantized(g, img);
    for (int py = 0; py < 3; ++py) {
      for (int px = 0; px < 3; ++px) {
        double hi = 0.0;
        for (int y = 2 * py; y < 2 * py + 2; ++y)
          for (int x = 2 * px; x < 2 * px + 2; ++x)
            hi = std::max(hi, img.pixels[static_cast<std::size_t>(y * 6 + x)] / 255.0);
        double lo = 1.0;
        for (int y = 2 * py; y < 2 * py + 2; ++y)
          for (int x = 2 * px; x < 2 * px + 2; ++x)
            lo = std::min(lo, img.pixels[static_cast<std::size_t>(y * 6 + x)] / 255.0);
        // Channel 0 pools x, channel 1 pools -x / 2 (its max is -min / 2),
        // each clamped to the coarse step's int8 range.
        const double want[2] = {std::min(hi, 127 * 2.0 / 127),
                                std::max(-0.5 * lo, -128 * 0.25 / 127)};
        for (int c = 0; c < 2; ++c) {
          int sum = 0, first = 0;
          for (int j = 0; j < k; ++j) {
            const int q = out[0].at(static_cast<std::size_t>((py * 3 + px) * 2 * k + c * k + j));
            if (j == 0) first = q;
            EXPECT_LE(q - first, 1) << "copies differ by at most one step";
            sum += q;
          }
          EXPECT_LE(std::fabs(sum * step[c] - want[c]), step[c] * 0.5 * (1 + 1e-9))
              << "pixel " << py << "," << px << " channel " << c;
        }
      }
    }

    // B: the same integer weights as with one copy, each repeated over the
    // copies of its input channel (OHWI, channel c * k + j).
    const ir::Op& b = g.ops[1];
    ASSERT_EQ(b.conv().in_c, 2 * k);
    ASSERT_EQ(b.weights.size(), static_cast<std::size_t>(2 * k));
    for (int q = 0; q < 2 * k; ++q) EXPECT_EQ(b.weights[q], plain.ops[2].weights[q / k]);
  }
}

TEST(PooledCopies, TheMeterSumsTheCopiesOfAChannel) {
  evaluation::AccuracyMeter m;
  // Two channels, two copies each, step 0.5: decoded 1.5 (want 1) and 2 (want 2).
  const std::vector<float> reference{1.0f, 2.0f};
  const std::vector<int32_t> quantized{1, 2, 2, 2};
  const std::vector<double> scales(4, 0.5);
  m.add_layer("fused", reference, quantized, scales, 2);
  const evaluation::AccuracyReport r = m.report();
  ASSERT_EQ(r.layers.size(), 1u);
  EXPECT_NEAR(r.layers[0].sqnr_db, 10.0 * std::log10(5.0 / 0.25), 1e-9);
}

}  // namespace
}  // namespace wren::frontend
