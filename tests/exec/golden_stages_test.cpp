// Golden files of a fused add's stage (evaluation/golden_stages.h): the
// stage value by hand, and how extra golden files are placed on the layers
// that have a stage, or refused.
#include "wren/evaluation/golden_stages.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "expect_error.h"
#include "wren/evaluation/golden.h"
#include "wren/evaluation/layer_checks.h"

namespace wren::evaluation {
namespace {

namespace fs = std::filesystem;

// NEMO's floor(floor((32 x1 + 64 x2) / 64) * 58 / 64) (dronet_no_pooling's last add).
kernels::AddParams rescaled_add(int pixels, int c) {
  kernels::AddParams p;
  p.pixels = pixels, p.c = c;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 64, 0, 0};
  p.sum_shift = 6;
  p.out = {true, 58, 0, 6};
  return p;
}

TEST(GoldenStages, AddStageIsTheSumBeforeTheRescale) {
  const kernels::AddParams p = rescaled_add(1, 3);
  const ir::TensorData a = ir::TensorData::from_values({1, 1, 3}, ir::DType::u8, {1, 255, 3});
  const ir::TensorData b = ir::TensorData::from_values({1, 1, 3}, ir::DType::u8, {0, 255, 1});
  const ir::TensorData s = add_stage_value(p, a, b);
  EXPECT_EQ(s.dtype, ir::DType::i32);
  // floor(32/64) = 0, floor((8160 + 16320) / 64) = 382, floor((96 + 64) / 64) = 2.
  EXPECT_EQ(s.at(0), 0);
  EXPECT_EQ(s.at(1), 382);
  EXPECT_EQ(s.at(2), 2);
  EXPECT_TRUE(has_golden_stage(p));
  kernels::AddParams plain = p;
  plain.out = {true, 1, 0, 6};  // a shift only: no rescale DORY writes on its own
  EXPECT_FALSE(has_golden_stage(plain));
  EXPECT_FALSE(has_golden_stage(kernels::LinearParams{}));
}

class StagedGoldens : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("wren-golden-stages-{}", ::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(int index, int value) {
    const ir::TensorData t = ir::TensorData::from_values({1, 1, 1}, ir::DType::u8, {value});
    formats::write_dory_golden(
        dir_ / fmt::format("out_layer{}.txt", index),
        to_golden(t, fmt::format("f{}", index), formats::GoldenStyle::integer));
  }
  fs::path dir_;
  const std::vector<std::string> names_{"Conv_0", "Add_1", "Conv_2"};
};

TEST_F(StagedGoldens, OneFilePerLayerHasNoStages) {
  for (int i = 0; i < 3; ++i) write(i, 10 + i);
  const auto g = read_staged_goldens(dir_, names_, {false, true, false}, dir_ / "input.txt");
  ASSERT_EQ(g.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(g[i].stage.has_value());
    EXPECT_EQ(g[i].output.name, fmt::format("f{}", i));
  }
}

TEST_F(StagedGoldens, AnExtraFileIsTheStageOfTheLayerThatHasOne) {
  for (int i = 0; i < 4; ++i) write(i, 10 + i);
  const auto g = read_staged_goldens(dir_, names_, {false, true, false}, dir_ / "input.txt");
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].output.name, "f0");
  ASSERT_TRUE(g[1].stage.has_value());
  EXPECT_EQ(g[1].stage->name, "f1");
  EXPECT_EQ(g[1].output.name, "f2");
  EXPECT_EQ(g[2].output.name, "f3");
}

TEST_F(StagedGoldens, ExtraFilesThatFitNoStageAreRefused) {
  for (int i = 0; i < 5; ++i) write(i, 10 + i);
  test::expect_error(
      [&] {
        read_staged_goldens(dir_, names_, {false, true, false}, dir_ / "input.txt");
      },
      ErrorCode::invalid_data, {"5 golden files for 3 layers", "cannot be placed"});
  test::expect_error(
      [&] {
        read_staged_goldens(dir_, names_, {false, false, false}, dir_ / "input.txt");
      },
      ErrorCode::invalid_data, {"0 layers have a fused stage"});
}

// One rescaled add of the input with itself, and its folder: the stage file,
// then the output file.
class StagedLayerChecks : public StagedGoldens {
 protected:
  void SetUp() override {
    StagedGoldens::SetUp();
    input_ = graph_.add_tensor({"input", {1, 1, 3}, ir::DType::u8, 0});
    graph_.input = input_;
    ir::Op add;
    add.name = "Add_0";
    add.type = ir::OpType::add;
    add.inputs = {input_, input_};
    kernels::AddParams p = rescaled_add(1, 3);
    p.lo = 0, p.hi = 255;
    add.params = p;
    add.output = graph_.add_tensor({"sum", {1, 1, 3}, ir::DType::u8, 0});
    graph_.ops.push_back(add);
    graph_.outputs = {add.output};
    in_ = ir::TensorData::from_values({1, 1, 3}, ir::DType::u8, {1, 255, 3});
    stored_ = ir::run_reference(graph_, in_);
    write_tensor(1, stored_[0]);
  }
  void write_tensor(int index, const ir::TensorData& t) {
    formats::write_dory_golden(
        dir_ / fmt::format("out_layer{}.txt", index),
        to_golden(t, fmt::format("f{}", index), formats::GoldenStyle::integer));
  }
  ir::Graph graph_;
  int input_ = -1;
  ir::TensorData in_;
  std::vector<ir::TensorData> stored_;
};

TEST_F(StagedLayerChecks, TheStageFileIsComparedBeforeItsLayer) {
  // floor((32 x + 64 x) / 64) for x = 1, 255, 3.
  write_tensor(0, ir::TensorData::from_values({1, 1, 3}, ir::DType::i32, {1, 382, 4}));
  const std::vector<LayerCheck> c = check_layers(graph_, in_, stored_, dir_, dir_ / "input.txt");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(c[0].stage);
  EXPECT_EQ(c[0].name, "Add_0 (sum)");
  EXPECT_EQ(c[0].comparison.elements, 3);
  EXPECT_TRUE(c[0].comparison.ok());
  EXPECT_FALSE(c[1].stage);
  EXPECT_EQ(c[1].layer, 0u);
  EXPECT_TRUE(c[1].comparison.ok());
}

TEST_F(StagedLayerChecks, AWrongStageValueIsFoundAndTheLayerStillMatches) {
  write_tensor(0, ir::TensorData::from_values({1, 1, 3}, ir::DType::i32, {1, 383, 4}));
  const std::vector<LayerCheck> c = check_layers(graph_, in_, stored_, dir_, dir_ / "input.txt");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].comparison.mismatches, 1);
  EXPECT_EQ(c[0].comparison.first_mismatch, 1);
  EXPECT_EQ(c[0].comparison.expected, 383);
  EXPECT_EQ(c[0].comparison.actual, 382);
  EXPECT_TRUE(c[1].comparison.ok());
}

TEST_F(StagedLayerChecks, WithoutAStageFileEveryLayerHasOneCheck) {
  fs::rename(dir_ / "out_layer1.txt", dir_ / "out_layer0.txt");
  const std::vector<LayerCheck> c = check_layers(graph_, in_, stored_, dir_, dir_ / "input.txt");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FALSE(c[0].stage);
  EXPECT_TRUE(c[0].comparison.ok());
}

}  // namespace
}  // namespace wren::evaluation
