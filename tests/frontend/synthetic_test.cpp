// Networks built in the test as ONNX, imported by the front end and run on
// the reference executor, compared layer by layer with a direct evaluation of
// the ONNX graph's semantics (onnx_eval.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>

#include "expect_error.h"
#include "onnx_eval.h"
#include "synthetic_net.h"
#include "wren/base/error.h"
#include "wren/frontend/import.h"
#include "wren/ir/reference_executor.h"
#include "wren/ir/text.h"

namespace wren::test {
namespace {

namespace fs = std::filesystem;

frontend::ImportOptions with_dialect(ir::Dialect d) {
  frontend::ImportOptions o;
  o.dialect = d;
  return o;
}

fs::path temp_model(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "wren-frontend-tests";
  fs::create_directories(dir);
  return dir / (name + "-" + std::to_string(::getpid()) + ".onnx");
}

struct Case {
  NetSpec spec;
  std::string name;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

class SyntheticNetTest : public ::testing::TestWithParam<Case> {};

TEST_P(SyntheticNetTest, ReferenceExecutorMatchesOnnxSemanticsLayerByLayer) {
  const NetSpec& spec = GetParam().spec;
  SyntheticNet net(spec);
  const fs::path path = temp_model(GetParam().name);
  net.builder().save(path);

  const frontend::ImportedModel imported = frontend::import_onnx(path);
  const ir::Graph& g = imported.graph;
  EXPECT_EQ(g.dialect,
            spec.dialect == TestDialect::nemo ? ir::Dialect::nemo : ir::Dialect::quantlab);
  // conv0, pool, 2 + 1 convs, add, 2 + 1 convs, add, grouped conv [, linear]
  ASSERT_EQ(g.ops.size(), spec.heads ? 12u : 11u) << ir::to_text(g);
  EXPECT_EQ(g.ops[1].type, ir::OpType::maxpool);
  EXPECT_EQ(g.ops[5].type, ir::OpType::add);
  EXPECT_EQ(g.ops[9].type, ir::OpType::add);
  EXPECT_EQ(g.ops[2].conv().groups, 8);
  EXPECT_EQ(g.ops[3].conv().groups, 4);
  if (spec.heads) {
    EXPECT_EQ(g.ops.back().type, ir::OpType::linear);
    EXPECT_EQ(imported.heads.steering_index, 0);
    EXPECT_EQ(imported.heads.collision_index, 1);
    EXPECT_TRUE(imported.heads.collision_sigmoid);
  }

  // The same random input, NCHW for the evaluator and HWC for wren.
  std::mt19937 rng(spec.seed * 7919u);
  std::uniform_int_distribution<int> pixel(0, 255);
  Value x;
  x.dims = {1, spec.c, spec.h, spec.w};
  x.v.resize(static_cast<std::size_t>(spec.c) * spec.h * spec.w);
  for (double& v : x.v) v = pixel(rng);
  std::vector<int32_t> hwc(x.v.size());
  for (int c = 0; c < spec.c; ++c)
    for (int y = 0; y < spec.h; ++y)
      for (int w = 0; w < spec.w; ++w)
        hwc[(static_cast<std::size_t>(y) * spec.w + w) * spec.c + c] =
            static_cast<int32_t>(x.v[(static_cast<std::size_t>(c) * spec.h + y) * spec.w + w]);
  const auto outputs = ir::run_reference(
      g, ir::TensorData::from_values(g.tensor(g.input).shape, ir::DType::u8, hwc));
  OnnxEval eval(net.builder().model());
  eval.run(net.input_name(), x);

  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const ir::Tensor& t = g.tensor(g.ops[i].output);
    const Value& expected = eval.at(t.name);  // the ONNX value at the end of the op's pattern
    ASSERT_EQ(static_cast<long long>(expected.size()), t.shape.elements()) << g.ops[i].name;
    long long mismatches = 0;
    std::set<int32_t> distinct;
    const int H = t.shape.h, W = t.shape.w, C = t.shape.c;
    for (int c = 0; c < C; ++c)
      for (int y = 0; y < H; ++y)
        for (int w = 0; w < W; ++w) {
          const double e = expected.v[(static_cast<std::size_t>(c) * H + y) * W + w];
          const int32_t a = outputs[i].at((static_cast<std::size_t>(y) * W + w) * C + c);
          distinct.insert(a);
          if (static_cast<double>(a) != e) {
            if (mismatches++ == 0) {
              ADD_FAILURE() << "op " << i << " '" << g.ops[i].name
                            << "' first mismatch at (h,w,c)=(" << y << "," << w << "," << c
                            << "): expected " << e << ", wren " << a;
            }
          }
        }
    EXPECT_EQ(mismatches, 0) << "op " << i << " '" << g.ops[i].name << "'";
    // A layer saturated to a constant would make the comparison vacuous.
    if (t.dtype != ir::DType::i32) {
      EXPECT_GE(distinct.size(), 8u) << "op " << i << " '" << g.ops[i].name << "' is degenerate";
    }
  }
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(
    BothDialects, SyntheticNetTest,
    ::testing::Values(Case{{TestDialect::nemo, 3, 37, 41, 1, true}, "nemo_3x37x41"},
                      Case{{TestDialect::nemo, 1, 32, 32, 2, true}, "nemo_1x32x32"},
                      Case{{TestDialect::nemo, 2, 29, 35, 5, false}, "nemo_2x29x35_no_fc"},
                      Case{{TestDialect::quantlab, 3, 37, 41, 3, true}, "quantlab_3x37x41"},
                      Case{{TestDialect::quantlab, 1, 40, 24, 4, true}, "quantlab_1x40x24"},
                      Case{{TestDialect::quantlab, 4, 33, 30, 6, false}, "quantlab_4x33x30_no_fc"}),
    [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

TEST(SyntheticNet, ForcedDialectMatchesDetection) {
  SyntheticNet net({TestDialect::quantlab, 1, 32, 32, 9, true});
  const fs::path path = temp_model("forced");
  net.builder().save(path);
  const ir::Graph detected = frontend::import_onnx(path).graph;
  const ir::Graph forced = frontend::import_onnx(path, with_dialect(ir::Dialect::quantlab)).graph;
  EXPECT_EQ(ir::to_text(detected), ir::to_text(forced));
  // The other dialect's pattern does not fit: an error naming the node where it broke.
  expect_error([&] { frontend::import_onnx(path, with_dialect(ir::Dialect::nemo)); },
               ErrorCode::invalid_model, {"(Div)", "nemo pattern"});
  fs::remove(path);
}

TEST(SyntheticNet, CheckReportsEveryNode) {
  SyntheticNet net({TestDialect::nemo, 1, 32, 32, 11, true});
  const fs::path path = temp_model("check");
  net.builder().save(path);
  const frontend::CheckReport r = frontend::check_onnx(path);
  EXPECT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.nodes.size(), static_cast<std::size_t>(net.builder().graph().node_size()));
  for (const auto& s : r.nodes) {
    EXPECT_NE(s.kind, frontend::NodeStatus::Kind::unsupported) << s.node;
    EXPECT_NE(s.kind, frontend::NodeStatus::Kind::not_reached) << s.node;
    if (s.op_type == "Conv") {
      EXPECT_EQ(s.wren_op, s.node + " conv2d");
    }
    if (s.op_type == "Sigmoid") {
      EXPECT_EQ(s.kind, frontend::NodeStatus::Kind::head);
    }
  }
  fs::remove(path);
}

}  // namespace
}  // namespace wren::test

namespace wren::test {
namespace {

// Opset 11: Clip bounds as inputs, a Conv bias folded into the requant, int64
// typed constants, and a graph whose output is the activation itself.
TEST(SyntheticNet, Opset11ClipInputsAndConvBias) {
  for (TestDialect dialect : {TestDialect::nemo, TestDialect::quantlab}) {
    OnnxBuilder b(11);
    b.input("x", {1, 3, 9, 7});
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> wd(-30, 30);
    std::vector<float> w(5 * 3 * 3 * 3), bias(5);
    for (float& v : w) v = static_cast<float>(wd(rng));
    for (float& v : bias) v = static_cast<float>(wd(rng) * 50);
    auto& conv =
        b.node("Conv", {"x", b.init_float({5, 3, 3, 3}, w), b.init_float({5}, bias, false)});
    OnnxBuilder::attr(conv, "strides", std::vector<int64_t>{2, 1});
    OnnxBuilder::attr(conv, "pads", std::vector<int64_t>{1, 0, 0, 2});
    std::string v = OnnxBuilder::out(conv);
    if (dialect == TestDialect::nemo) {
      auto& mk = b.node("Mul", {v, b.init_float({1, 5, 1, 1}, {7, 9, 11, 13, 15})});
      auto& al = b.node(
          "Add", {OnnxBuilder::out(mk), b.init_float({1, 5, 1, 1}, {9000, -3000, 0, 51234, 100})});
      auto& c1 = b.node("Cast", {OnnxBuilder::out(al)});
      OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
      auto& dv = b.node("Div", {OnnxBuilder::out(c1), b.const_int64({}, {1024})});
      auto& c2 = b.node("Cast", {OnnxBuilder::out(dv)});
      OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::FLOAT});
      v = OnnxBuilder::out(c2);
    } else {
      auto& m = b.node("Mul", {v, b.init_float({5, 1, 1}, {7, 9, 11, 13, 15})});
      auto& a = b.node(
          "Add", {OnnxBuilder::out(m), b.init_float({5, 1, 1}, {9000, -3000, 0, 51234, 100})});
      auto& dv = b.node("Div", {OnnxBuilder::out(a), b.const_float({}, {1024.0f})});
      v = OnnxBuilder::out(b.node("Floor", {OnnxBuilder::out(dv)}));
    }
    auto& clip = b.node("Clip", {v, b.const_float({}, {3.0f}), b.const_float({}, {200.0f})});
    b.output(OnnxBuilder::out(clip));
    const fs::path path = temp_model("opset11");
    b.save(path);
    const ir::Graph g = frontend::import_onnx(path).graph;
    ASSERT_EQ(g.ops.size(), 1u);
    EXPECT_EQ(g.ops[0].rq.lo, 3);
    EXPECT_EQ(g.ops[0].rq.hi, 200);
    Value x;
    x.dims = {1, 3, 9, 7};
    std::uniform_int_distribution<int> px(0, 255);
    for (int i = 0; i < 3 * 9 * 7; ++i) x.v.push_back(px(rng));
    std::vector<int32_t> hwc(x.v.size());
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 63; ++i)
        hwc[static_cast<std::size_t>(i) * 3 + c] = static_cast<int32_t>(x.v[c * 63 + i]);
    const auto out =
        ir::run_reference(g, ir::TensorData::from_values({9, 7, 3}, ir::DType::u8, hwc));
    OnnxEval eval(b.model());
    eval.run("x", x);
    const Value& e = eval.at(OnnxBuilder::out(clip));
    const ir::Shape s = g.tensor(g.ops[0].output).shape;
    ASSERT_EQ(e.dims, (std::vector<int64_t>{1, s.c, s.h, s.w}));
    std::set<int32_t> distinct;
    for (int c = 0; c < s.c; ++c)
      for (int i = 0; i < s.h * s.w; ++i) {
        const int32_t a = out[0].at(static_cast<std::size_t>(i) * s.c + c);
        distinct.insert(a);
        ASSERT_EQ(a, e.v[static_cast<std::size_t>(c * s.h * s.w + i)])
            << "channel " << c << " pixel " << i;
      }
    EXPECT_GE(distinct.size(), 8u);
    fs::remove(path);
  }
}

}  // namespace
}  // namespace wren::test
