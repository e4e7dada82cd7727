// NEMO's residual add without a Clip (dronet_complete_2, ProxylessNAS-Dronet):
// the graph keeps the unsaturated sum, which wren stores as channel copies
// read by the next convolution and fully connected layer. A synthetic model
// whose sums exceed 255 is compared layer by layer with the ONNX graph's own
// evaluation, then compiled at two L1 budgets and run in emulate (1 and 8
// cores) and fast mode, every layer equal to the reference. A reader that
// cannot take copies (a max pool) keeps the documented 8-bit saturation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "../frontend/onnx_builder.h"
#include "../frontend/onnx_eval.h"
#include "exec_support.h"
#include "onnx_values.h"
#include "wren/evaluation/golden.h"
#include "wren/frontend/import.h"
#include "wren/ir/text.h"

namespace wren::exec_test {
namespace {

namespace fs = std::filesystem;
using runtime::ExecMode;
using test::OnnxBuilder;
using test::OnnxEval;
using test::Value;
using Dims = std::vector<int64_t>;

fs::path temp_model(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "wren-wide-add-tests";
  fs::create_directories(dir);
  return dir / (name + "-" + std::to_string(::getpid()) + ".onnx");
}

// Conv + NEMO's chain Mul(1) Add(0) Cast Mul(1) Div(d) Cast Clip(0, 255).
std::string conv_chain(OnnxBuilder& b, const std::string& x, int in_c, int out_c, int k,
                       const std::vector<float>& w, int64_t divisor) {
  auto& c = b.node("Conv", {x, b.init_float({out_c, in_c, k, k}, w)});
  OnnxBuilder::attr(c, "kernel_shape", Dims{k, k});
  OnnxBuilder::attr(c, "pads", Dims{k / 2, k / 2, k / 2, k / 2});
  const Dims ch{1, out_c, 1, 1};
  auto& mk =
      b.node("Mul", {b.init_float(ch, std::vector<float>(out_c, 1.0f)), OnnxBuilder::out(c)});
  auto& al =
      b.node("Add", {OnnxBuilder::out(mk), b.init_float(ch, std::vector<float>(out_c, 0.0f))});
  auto& c1 = b.node("Cast", {OnnxBuilder::out(al)});
  OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
  auto& mm = b.node("Mul", {OnnxBuilder::out(c1), b.const_int64({}, {1})});
  auto& dv = b.node("Div", {OnnxBuilder::out(mm), b.const_int64({}, {divisor})});
  auto& c2 = b.node("Cast", {OnnxBuilder::out(dv)});
  OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::FLOAT});
  auto& cl = b.node("Clip", {OnnxBuilder::out(c2)});
  OnnxBuilder::attr_f(cl, "min", 0.0f);
  OnnxBuilder::attr_f(cl, "max", 255.0f);
  return OnnxBuilder::out(cl);
}

// x1 + x2 as NEMO writes it without a Clip: floor((32 x1 + 32 x2) / 32).
std::string unclipped_add(OnnxBuilder& b, const std::string& x1, const std::string& x2) {
  auto& m1 = b.node("Mul", {x1, b.const_float({}, {32.0f})});
  auto& m2 = b.node("Mul", {x2, b.const_float({}, {32.0f})});
  auto& add = b.node("Add", {OnnxBuilder::out(m1), OnnxBuilder::out(m2)});
  auto& dv = b.node("Div", {OnnxBuilder::out(add), b.const_float({}, {32.0f})});
  auto& fl = b.node("Floor", {OnnxBuilder::out(dv)});
  return OnnxBuilder::out(fl);
}

// Two 1x1 identity-like branches of the input, summed without a Clip.
std::string residual_of_input(OnnxBuilder& b, int c) {
  std::vector<float> id(static_cast<std::size_t>(c) * c, 0.0f), swap(id);
  for (int i = 0; i < c; ++i) id[i * c + i] = 1.0f, swap[i * c + (c - 1 - i)] = 1.0f;
  const std::string x1 = conv_chain(b, "x", c, c, 1, id, 1);
  const std::string x2 = conv_chain(b, "x", c, c, 1, swap, 1);
  return unclipped_add(b, x1, x2);
}

constexpr int kC = 3, kH = 7, kW = 6;

// Imports `b` (its add is op 2), checks the reference executor against the
// ONNX evaluation layer by layer (copies summed), then the plans at two
// budgets in every mode against the reference.
void check_wide(OnnxBuilder& b, const std::string& name, std::size_t expected_ops,
                std::mt19937& rng) {
  const fs::path path = temp_model(name);
  b.save(path);
  const ir::Graph g = frontend::import_onnx(path).graph;
  fs::remove(path);
  ASSERT_EQ(g.ops.size(), expected_ops) << ir::to_text(g);
  const ir::Op& add = g.ops[2];
  ASSERT_EQ(add.type, ir::OpType::add);
  EXPECT_EQ(add.add().out_copies, 2);
  EXPECT_EQ(g.tensor(add.output).copies, 2);

  const Value x = random_value(rng, {1, kC, kH, kW}, 100, 255);  // sums mostly above 255
  const ir::TensorData input = to_hwc(x, g.tensor(g.input));
  const auto outputs = ir::run_reference(g, input);
  OnnxEval eval(b.model());
  eval.run("x", x);
  int wide = 0;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const ir::Tensor& t = g.tensor(g.ops[i].output);
    const ir::TensorData got = evaluation::sum_copies(outputs[i], t.copies);
    const Value& expected = eval.at(t.name);
    ASSERT_EQ(static_cast<long long>(expected.size()), got.elements()) << g.ops[i].name;
    const int H = got.shape.h, W = got.shape.w, C = got.shape.c;
    for (int c = 0; c < C; ++c)
      for (int yy = 0; yy < H; ++yy)
        for (int xx = 0; xx < W; ++xx) {
          const double e = expected.v[(static_cast<std::size_t>(c) * H + yy) * W + xx];
          const int32_t a = got.at((static_cast<std::size_t>(yy) * W + xx) * C + c);
          ASSERT_EQ(a, e) << g.ops[i].name << " (h,w,c)=(" << yy << "," << xx << "," << c << ")";
          wide += i == 2 && a > 255;
        }
  }
  EXPECT_GT(wide, 20);  // the sums do leave 8 bits

  for_every_run(g, {36700u, 2000u}, input, name, [&](const runtime::RunResult& r) {
    ASSERT_EQ(r.layers.size(), outputs.size());
    for (std::size_t i = 0; i < outputs.size(); ++i)
      EXPECT_TRUE(same_layer(r.layers[i], outputs[i]));
    EXPECT_EQ(r.layers[2].copies, 2);
  });
}

TEST(NemoWideAdd, UnclippedSumIsKeptExactlyThroughAConv) {
  std::mt19937 rng(2026);
  OnnxBuilder b;
  b.input("x", {1, kC, kH, kW});
  const std::string s = residual_of_input(b, kC);
  std::vector<float> w3(static_cast<std::size_t>(4) * kC * 9);
  for (float& v : w3) v = static_cast<float>(std::uniform_int_distribution<int>(-1, 3)(rng));
  b.output(conv_chain(b, s, kC, 4, 3, w3, 16));
  check_wide(b, "conv", 4, rng);
}

TEST(NemoWideAdd, UnclippedSumIsKeptExactlyThroughALinearLayer) {
  std::mt19937 rng(2027);
  OnnxBuilder b;
  b.input("x", {1, kC, kH, kW});
  const std::string s = residual_of_input(b, kC);
  auto& fl = b.node("Flatten", {s});
  std::vector<float> wl(static_cast<std::size_t>(kC) * kH * kW * 2);
  for (float& v : wl) v = static_cast<float>(std::uniform_int_distribution<int>(-5, 5)(rng));
  auto& mm = b.node("MatMul", {OnnxBuilder::out(fl), b.init_float({kC * kH * kW, 2}, wl)});
  b.output(OnnxBuilder::out(mm));
  check_wide(b, "linear", 4, rng);
}

TEST(NemoWideAdd, AReaderWithoutCopiesKeepsTheSaturatingSum) {
  OnnxBuilder b;
  b.input("x", {1, 2, 4, 4});
  const std::string s = residual_of_input(b, 2);
  auto& mp = b.node("MaxPool", {s});
  OnnxBuilder::attr(mp, "kernel_shape", Dims{2, 2});
  OnnxBuilder::attr(mp, "strides", Dims{2, 2});
  b.output(OnnxBuilder::out(mp));
  const fs::path path = temp_model("saturating");
  b.save(path);
  const ir::Graph g = frontend::import_onnx(path).graph;
  const frontend::CheckReport report = frontend::check_onnx(path);
  fs::remove(path);
  ASSERT_EQ(g.ops.size(), 4u) << ir::to_text(g);
  EXPECT_EQ(g.ops[2].add().out_copies, 1);
  EXPECT_EQ(g.tensor(g.ops[2].output).copies, 1);
  bool said = false;
  for (const auto& n : report.nodes)
    said = said || n.detail.find("saturating to [0, 255]") != std::string::npos;
  EXPECT_TRUE(said) << "check names the saturation";
}

}  // namespace
}  // namespace wren::exec_test
