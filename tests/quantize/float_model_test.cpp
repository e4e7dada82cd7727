// The float front end: BatchNormalization folding against the unfolded
// graph, and wren's Eigen float executor against OpenCV DNN.
#include "wren/frontend/float_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "expect_error.h"
#include "float_executor.h"
#include "float_graph.h"
#include "onnx_model.h"
#include "test_data.h"
#include "wren/base/error.h"
#include "wren/evaluation/float_reference.h"

namespace wren::frontend {
namespace {

constexpr double kInputScale = 1.0 / 255.0;

std::vector<formats::GrayImage> some_images() {
  std::vector<formats::GrayImage> images;
  const auto himax = formats::list_image_files(test::data_dir("data/himax-frames"));
  for (const auto& f : himax) images.push_back(formats::load_gray_image(f));
  const auto calib = formats::list_image_files(test::calibration_dir());
  images.push_back(formats::load_gray_image(calib.front()));
  return images;
}

TEST(FloatGraph, ReadsPulpDronetV2) {
  const OnnxModel m(test::float_model());
  ASSERT_TRUE(is_float_model(m));
  const FloatGraph g = read_float_model(m);
  // conv, maxpool, 3 x (conv, conv, bypass conv, add), linear.
  ASSERT_EQ(g.ops.size(), 15u);
  EXPECT_EQ(g.ops[0].type, FloatOpType::conv);
  EXPECT_TRUE(std::isinf(g.ops[0].lo)) << "the first conv has no ReLU";
  EXPECT_FALSE(g.tensor(g.ops[0].output).non_negative);
  EXPECT_FALSE(g.tensor(g.ops[1].output).non_negative) << "max pool of a signed tensor";
  EXPECT_EQ(g.ops[1].type, FloatOpType::maxpool);
  int bn_folded = 0, clipped = 0;
  for (const auto& op : g.ops) {
    for (const auto& s : op.source_nodes) bn_folded += s.rfind("BatchNormalization", 0) == 0;
    if (op.hi == 6.0 && op.lo == 0.0) ++clipped;
  }
  EXPECT_EQ(bn_folded, 6);
  // Every conv but the first (9), and the last add.
  EXPECT_EQ(clipped, 10);
  EXPECT_TRUE(std::isinf(g.ops[5].hi)) << "the first residual add is not clipped";
  EXPECT_EQ(g.ops.back().type, FloatOpType::linear);
  EXPECT_EQ(g.ops.back().in_features, 7 * 7 * 128);
  EXPECT_EQ(g.heads.steering_index, 0);
  EXPECT_EQ(g.heads.collision_index, 1);
  EXPECT_TRUE(g.heads.collision_sigmoid);
}

TEST(FloatGraph, BatchNormFoldingMatchesUnfoldedEvaluation) {
  const OnnxModel m(test::float_model());
  const FloatExecutor folded(read_float_model(m));
  const FloatExecutor unfolded(read_float_model(m, FloatReadOptions{.fold_batchnorm = false}));
  EXPECT_EQ(unfolded.graph().ops.size(), folded.graph().ops.size() + 6);
  for (const auto& img : some_images()) {
    const auto a = folded.run(normalised_input(img, kInputScale));
    const auto b = unfolded.run(normalised_input(img, kInputScale));
    // Same ONNX value -> same tensor contents.
    std::map<std::string, const std::vector<float>*> by_value;
    for (std::size_t i = 0; i < b.size(); ++i)
      by_value[unfolded.graph().tensor(unfolded.graph().ops[i].output).name] = &b[i];
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string& value = folded.graph().tensor(folded.graph().ops[i].output).name;
      ASSERT_TRUE(by_value.count(value)) << value;
      const auto& ref = *by_value[value];
      ASSERT_EQ(ref.size(), a[i].size());
      double worst = 0.0;
      for (std::size_t k = 0; k < ref.size(); ++k)
        worst = std::max(worst, std::fabs(double{ref[k]} - a[i][k]));
      EXPECT_LT(worst, 2e-5) << folded.graph().ops[i].name;
    }
  }
}

TEST(FloatExecutor, MatchesOpenCvDnn) {
  evaluation::OpenCvReference cv(test::float_model());
  const FloatModel eigen(test::float_model());
  for (const auto& img : some_images()) {
    const HeadValues a = cv.run(img, kInputScale);
    const HeadValues b = eigen.heads(eigen.run(img, kInputScale));
    EXPECT_NEAR(a.steering, b.steering, 1e-4);
    EXPECT_NEAR(a.collision, b.collision, 1e-4);
    EXPECT_GE(a.collision, 0.0);
    EXPECT_LE(a.collision, 1.0);
  }
}

TEST(FloatGraph, NemoModelIsNotFloat) {
  const OnnxModel m(find_data("models/nemo-dronet/model_int.onnx"));
  EXPECT_FALSE(is_float_model(m));
}

TEST(FloatGraph, UnsupportedOperatorNamesTheNode) {
  // The NEMO export has Cast / Div chains the float reader does not take.
  const OnnxModel m(find_data("models/nemo-dronet/model_int.onnx"));
  test::expect_error([&] { (void)read_float_model(m); }, ErrorCode::invalid_model, "node '");
}

}  // namespace
}  // namespace wren::frontend
