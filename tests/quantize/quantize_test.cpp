// Invariants of the post-training quantization of PULP-Dronet v2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>

#include "expect_error.h"
#include "shared_graph.h"
#include "wren/base/error.h"
#include "wren/frontend/heads.h"
#include "wren/frontend/import.h"
#include "wren/ir/text.h"
#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"

namespace wren::frontend {
namespace {

using kernels::DType;

TEST(Quantize, EveryRequantValidatesAndWeightsAreSymmetricInt8) {
  const ir::Graph& g = test::quantized_dronet().graph;
  EXPECT_EQ(g.dialect, ir::Dialect::float_ptq);
  ASSERT_EQ(g.ops.size(), 14u) << "the first conv and its max pool are one layer";
  int convs = 0;
  // Symmetric: -128 never used; each channel reaches about +-127 (scale
  // from its own max; error feedback may move the peak weight by a step
  // or two), except channels BatchNormalization switched off (all 0).
  // `step` is the requant's channel stride (2 with copies).
  const auto check_weights = [](const ir::Op& op, int out_c, int step) {
    const std::size_t per_oc = op.weights.size() / static_cast<std::size_t>(out_c);
    int live = 0;
    for (int c = 0; c < out_c; ++c) {
      int peak = 0;
      for (std::size_t k = 0; k < per_oc; ++k) {
        const int w = op.weights[static_cast<std::size_t>(c) * per_oc + k];
        EXPECT_GE(w, -127);
        peak = std::max(peak, std::abs(w));
      }
      // Bias-dominated channels (bias at the int32 limit) trade weight bits for bias range.
      const auto q = static_cast<std::size_t>(c * step);
      const int64_t rounding = op.rq.shift > 0 ? int64_t{1} << (op.rq.shift - 1) : 0;
      const int64_t bias = (op.rq.add[q] - rounding) / op.rq.mul[q];
      EXPECT_TRUE(peak >= 124 || peak == 0 || std::llabs(bias) > (int64_t{1} << 30))
          << "channel " << c << " peaks at " << peak << " with bias " << bias;
      live += peak >= 124;
    }
    EXPECT_GE(live, out_c / 2);  // resblock 3 has ~30 % channels switched off by BN
  };
  for (const ir::Op& op : g.ops) {
    SCOPED_TRACE(op.name);
    const ir::Tensor& out = g.tensor(op.output);
    if (op.type == ir::OpType::linear) {
      ASSERT_EQ(out.channel_scales.size(), 2u) << "the FC output is scaled per row";
      for (double s : out.channel_scales) EXPECT_GT(s, 0.0);
    } else if (op.type == ir::OpType::conv2d_maxpool) {
      // Only convs read the first conv's pooled output: one scale per
      // channel, none finer than 1/16 of the widest, each channel as two
      // copies of half its step.
      EXPECT_EQ(op.name, "Conv_0+MaxPool_1");
      ASSERT_EQ(out.copies, 2);
      ASSERT_EQ(out.channel_scales.size(), 64u);
      const double widest = *std::max_element(out.channel_scales.begin(), out.channel_scales.end());
      for (std::size_t c = 0; c < 64; c += 2) {
        EXPECT_EQ(out.channel_scales[c], out.channel_scales[c + 1]) << "copies of channel " << c;
        EXPECT_GE(out.channel_scales[c], widest / 16.0 * (1 - 1e-12));
        EXPECT_LE(out.channel_scales[c], widest);
      }
      EXPECT_LT(*std::min_element(out.channel_scales.begin(), out.channel_scales.end()),
                widest / 4.0)
          << "the narrow channels of the first conv get finer steps";
    } else {
      EXPECT_GT(out.scale, 0.0) << "every tensor carries its real scale";
      EXPECT_TRUE(out.channel_scales.empty()) << "too few values per channel, or read by an add";
    }
    switch (op.type) {
      case ir::OpType::conv2d: {
        ++convs;
        const auto& p = op.conv();
        EXPECT_EQ(kernels::validate_conv2d(p), "");
        EXPECT_EQ(kernels::validate_requant(op.rq, p.out_c), "");
        EXPECT_EQ(op.rq.mul.size(), static_cast<std::size_t>(p.out_c)) << "per output channel";
        for (int64_t m : op.rq.mul) {
          EXPECT_GT(m, 0);
          EXPECT_LT(m, int64_t{1} << 31);
        }
        EXPECT_EQ(op.weights.size(),
                  static_cast<std::size_t>(p.out_c * p.k_h * p.k_w * p.in_c_per_group()));
        check_weights(op, p.out_c, 1);
        break;
      }
      case ir::OpType::conv2d_maxpool: {
        ++convs;
        const auto& p = op.conv_pool();
        EXPECT_EQ(kernels::validate_conv2d_maxpool(p), "");
        EXPECT_EQ(kernels::validate_requant(op.rq, p.out_channels()), "");
        ASSERT_EQ(op.rq.mul.size(), 64u) << "per copy";
        for (std::size_t c = 0; c < 64; c += 2) {
          // Copy 1 is copy 0 plus half a fine step before the final halving.
          EXPECT_EQ(op.rq.mul[c], op.rq.mul[c + 1]);
          EXPECT_EQ(op.rq.add[c + 1] - op.rq.add[c], int64_t{1} << (op.rq.shift - 1));
        }
        EXPECT_EQ(op.weights.size(),
                  static_cast<std::size_t>(p.conv.out_c * p.conv.k_h * p.conv.k_w * p.conv.in_c));
        check_weights(op, p.conv.out_c, p.copies);
        break;
      }
      case ir::OpType::add:
        EXPECT_EQ(kernels::validate_add(op.add()), "");
        EXPECT_TRUE(op.add().in1.enabled && op.add().in2.enabled) << "both branches are rescaled";
        break;
      case ir::OpType::linear:
        EXPECT_EQ(op.linear().out_type, DType::i32);
        EXPECT_EQ(op.bias.size(), 2u);
        // Each row's scale comes from its own max: both rows reach +-127, and
        // the real weights (int * scale / s_in) differ in range by ~2.8x.
        for (std::size_t r = 0; r < 2; ++r) {
          const auto row =
              op.weights.begin() + static_cast<std::ptrdiff_t>(r * op.linear().in_features);
          int peak = 0;
          for (auto it = row; it != row + op.linear().in_features; ++it) {
            EXPECT_GE(*it, -127);
            peak = std::max(peak, std::abs(static_cast<int>(*it)));
          }
          EXPECT_EQ(peak, 127) << "row " << r;
        }
        EXPECT_GT(out.channel_scales[1], 2.0 * out.channel_scales[0])
            << "collision row spans more than twice the steering row";
        break;
      default: break;
    }
  }
  EXPECT_EQ(convs, 10);
}

TEST(Quantize, SignedFirstLayerUnsignedAfterClip) {
  const ir::Graph& g = test::quantized_dronet().graph;
  EXPECT_EQ(g.tensor(g.input).dtype, DType::u8);
  EXPECT_DOUBLE_EQ(g.tensor(g.input).scale, 1.0 / 255.0);
  const ir::Op& first = g.ops[0];
  ASSERT_EQ(first.type, ir::OpType::conv2d_maxpool);
  EXPECT_EQ(first.conv_pool().conv.out_type, DType::i8);
  EXPECT_EQ(first.conv_pool().pool.in_type, DType::i8);
  EXPECT_EQ(first.rq.lo, -128);
  EXPECT_EQ(first.rq.hi, 127);
  for (std::size_t i = 1; i < g.ops.size(); ++i) {
    const ir::Op& op = g.ops[i];
    if (op.type == ir::OpType::conv2d) {
      EXPECT_EQ(op.conv().out_type, DType::u8) << op.name;
      EXPECT_EQ(op.rq.lo, 0) << op.name << ": Clip(0, 6) lower bound";
      EXPECT_EQ(op.rq.hi, 255) << op.name;
    }
  }
  // The first residual block's convs read the signed pooled map, each weight
  // repeated over the two copies of its input channel.
  for (const std::string name : {"Conv_2", "Conv_8"}) {
    const auto op =
        std::find_if(g.ops.begin(), g.ops.end(), [&](const ir::Op& o) { return o.name == name; });
    ASSERT_NE(op, g.ops.end()) << name;
    EXPECT_EQ(op->conv().in_type, DType::i8) << name;
    ASSERT_EQ(op->conv().in_c, 64) << name;
    for (std::size_t k = 0; k < op->weights.size(); k += 2)
      ASSERT_EQ(op->weights[k], op->weights[k + 1]) << name << " weight " << k;
  }
}

TEST(Quantize, ReferenceExecutionIsDeterministic) {
  const ir::Graph& g = test::quantized_dronet().graph;
  const auto img = formats::load_gray_image(test::data_dir("data/himax-frames") / "frame_3.pgm");
  const auto a = run_quantized(g, img);
  const auto b = run_quantized(g, img);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].bytes, b[i].bytes) << g.ops[i].name;
}

TEST(Quantize, QuantizingTwiceGivesTheSameGraph) {
  QuantizeOptions o;
  o.calibration = {test::calibration_dir()};
  o.estimator = test::quantized_dronet().estimator;
  const QuantizeResult again = quantize_onnx_detailed(test::float_model(), o);
  EXPECT_EQ(ir::to_text(again.graph), ir::to_text(test::quantized_dronet().graph));
}

TEST(Quantize, BestEstimatorIsTheBestScoreOnCalibration) {
  QuantizeOptions o;
  o.calibration = {test::calibration_dir()};
  o.estimator = RangeEstimator::best;
  const QuantizeResult r = quantize_onnx_detailed(test::float_model(), o);
  ASSERT_EQ(r.scores.size(), 3u);
  EXPECT_EQ(r.calibration_images, 49);
  double best = 1e9;
  RangeEstimator which = RangeEstimator::best;
  for (const auto& s : r.scores) {
    if (s.objective() < best) best = s.objective(), which = s.estimator;
  }
  EXPECT_EQ(r.estimator, which);
}

TEST(Quantize, NeedsCalibrationImages) {
  test::expect_error([] { (void)quantize_onnx(test::float_model(), QuantizeOptions{}); },
                     ErrorCode::usage,
                     {"pulp_dronet_v2.onnx", "calibration images", "none were given"});
}

TEST(Quantize, ImportOnnxDetectsTheFloatModel) {
  // A float model without calibration images is refused, naming what is missing.
  test::expect_error([] { (void)import_onnx(test::float_model()); }, ErrorCode::usage,
                     {"pulp_dronet_v2.onnx", "calibration images"});
}

TEST(Quantize, RejectsCalibrationImagesOfTheWrongSize) {
  const auto dir = std::filesystem::temp_directory_path() / "wren_quantize_test";
  std::filesystem::create_directories(dir);
  formats::GrayImage small;
  // A 100x100 PGM written by hand.
  {
    std::ofstream f(dir / "small.pgm", std::ios::binary);
    f << "P5\n100 100\n255\n" << std::string(100 * 100, '\x40');
  }
  QuantizeOptions o;
  o.calibration = {dir};
  test::expect_error([&] { (void)quantize_onnx(test::float_model(), o); }, ErrorCode::invalid_data,
                     "small.pgm");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wren::frontend
