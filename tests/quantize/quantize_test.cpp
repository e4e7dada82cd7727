// Invariants of the post-training quantization of PULP-Dronet v2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>

#include "shared_graph.h"
#include "wren/base/error.h"
#include "wren/frontend/import.h"
#include "wren/frontend/ptq_accuracy.h"
#include "wren/ir/text.h"
#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"

namespace wren::frontend {
namespace {

using kernels::DType;

TEST(Quantize, EveryRequantValidatesAndWeightsAreSymmetricInt8) {
  const ir::Graph& g = test::quantized_dronet().graph;
  EXPECT_EQ(g.dialect, ir::Dialect::float_ptq);
  ASSERT_EQ(g.ops.size(), 15u);
  int convs = 0;
  for (const ir::Op& op : g.ops) {
    SCOPED_TRACE(op.name);
    const ir::Tensor& out = g.tensor(op.output);
    if (op.type == ir::OpType::linear) {
      ASSERT_EQ(out.channel_scales.size(), 2u) << "the FC output is scaled per row";
      for (double s : out.channel_scales) EXPECT_GT(s, 0.0);
    } else if (op.name == "Conv_0" || op.name == "MaxPool_1") {
      // Only convs read the first conv's (pooled) output: one scale per
      // channel, none finer than 1/16 of the widest.
      ASSERT_EQ(out.channel_scales.size(), 32u);
      const double widest = *std::max_element(out.channel_scales.begin(), out.channel_scales.end());
      for (double s : out.channel_scales) {
        EXPECT_GE(s, widest / 16.0 * (1 - 1e-12));
        EXPECT_LE(s, widest);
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
        // Symmetric: -128 never used; each channel reaches about +-127 (scale
        // from its own max; error feedback may move the peak weight by a step
        // or two), except channels BatchNormalization switched off (all 0).
        const std::size_t per_oc = op.weights.size() / static_cast<std::size_t>(p.out_c);
        int live = 0;
        for (int c = 0; c < p.out_c; ++c) {
          int peak = 0;
          for (std::size_t k = 0; k < per_oc; ++k) {
            const int w = op.weights[static_cast<std::size_t>(c) * per_oc + k];
            EXPECT_GE(w, -127);
            peak = std::max(peak, std::abs(w));
          }
          // Bias-dominated channels (bias at the int32 limit) trade weight bits for bias range.
          const int64_t rounding = op.rq.shift > 0 ? int64_t{1} << (op.rq.shift - 1) : 0;
          const int64_t bias = (op.rq.add[static_cast<std::size_t>(c)] - rounding) /
                               op.rq.mul[static_cast<std::size_t>(c)];
          EXPECT_TRUE(peak >= 124 || peak == 0 || std::llabs(bias) > (int64_t{1} << 30))
              << "channel " << c << " peaks at " << peak << " with bias " << bias;
          live += peak >= 124;
        }
        EXPECT_GE(live, p.out_c / 2);  // resblock 3 has ~30 % channels switched off by BN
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
  ASSERT_EQ(first.type, ir::OpType::conv2d);
  EXPECT_EQ(first.conv().out_type, DType::i8);
  EXPECT_EQ(first.rq.lo, -128);
  EXPECT_EQ(first.rq.hi, 127);
  ASSERT_EQ(g.ops[1].type, ir::OpType::maxpool);
  EXPECT_EQ(g.ops[1].pool().in_type, DType::i8);
  EXPECT_EQ(g.tensor(g.ops[1].output).channel_scales, g.tensor(first.output).channel_scales)
      << "max pool keeps its input's scales";
  EXPECT_EQ(g.tensor(g.ops[1].output).scale, g.tensor(first.output).scale);
  for (std::size_t i = 2; i < g.ops.size(); ++i) {
    const ir::Op& op = g.ops[i];
    if (op.type == ir::OpType::conv2d) {
      EXPECT_EQ(op.conv().out_type, DType::u8) << op.name;
      EXPECT_EQ(op.rq.lo, 0) << op.name << ": Clip(0, 6) lower bound";
      EXPECT_EQ(op.rq.hi, 255) << op.name;
    }
  }
  // The residual blocks' first convs read the signed pooled map.
  EXPECT_EQ(g.ops[2].conv().in_type, DType::i8);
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
  try {
    (void)quantize_onnx(test::float_model(), QuantizeOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::usage);
    EXPECT_NE(std::string(e.what()).find("--calib"), std::string::npos);
  }
}

TEST(Quantize, ImportOnnxDetectsTheFloatModel) {
  try {
    (void)import_onnx(test::float_model());
    FAIL() << "a float model without calibration images must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--calib"), std::string::npos) << e.what();
  }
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
  try {
    (void)quantize_onnx(test::float_model(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_data);
    EXPECT_NE(std::string(e.what()).find("small.pgm"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wren::frontend
