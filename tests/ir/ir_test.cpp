// The IR's passes, text form and reference executor on small hand-built graphs.
#include <gtest/gtest.h>

#include "expect_error.h"
#include "wren/base/error.h"
#include "wren/ir/infer_shapes.h"
#include "wren/ir/pass.h"
#include "wren/ir/prune.h"
#include "wren/ir/reference_executor.h"
#include "wren/ir/text.h"

namespace wren::ir {
namespace {

using wren::test::expect_error;

// input [2, 2, 1] -> conv 1x1 (2 output channels) -> add(conv, conv) ; plus a dead maxpool.
Graph small_graph() {
  Graph g;
  g.name = "small";
  g.dialect = Dialect::quantlab;
  g.input = g.add_tensor({"x", {2, 2, 1}, DType::u8, 0.0});
  Op conv;
  conv.name = "conv";
  conv.type = OpType::conv2d;
  kernels::Conv2dParams p;
  p.in_h = p.in_w = 2;
  p.in_c = 1;
  p.out_h = p.out_w = 2;
  p.out_c = 2;
  conv.params = p;
  conv.weights = {3, -1};  // OHWI, 1x1: channel 0 x3, channel 1 x-1
  conv.rq = kernels::Requant::from_quantlab({1, 2}, {1, 600}, 1, 0, 255);  // (acc*m + a) >> 1
  conv.inputs = {g.input};
  conv.output = g.add_tensor({"c", {0, 0, 0}, DType::u8, 0.0});  // shape left to infer-shapes
  g.ops.push_back(conv);
  Op pool;
  pool.name = "dead_pool";
  pool.type = OpType::maxpool;
  kernels::Pool2dParams pp;
  pp.in_h = pp.in_w = 2;
  pp.c = 1;
  pp.out_h = pp.out_w = 1;
  pool.params = pp;
  pool.inputs = {g.input};
  pool.output = g.add_tensor({"dead", {1, 1, 1}, DType::u8, 0.0});
  g.ops.push_back(pool);
  Op add;
  add.name = "add";
  add.type = OpType::add;
  kernels::AddParams ap;
  ap.pixels = 4;
  ap.c = 2;
  ap.out = {true, 1, 0, 1};  // (x1 + x2) >> 1
  add.params = ap;
  add.inputs = {conv.output, conv.output};
  add.output = g.add_tensor({"y", {2, 2, 2}, DType::u8, 0.0});
  g.ops.push_back(add);
  g.outputs = {add.output};
  return g;
}

TEST(InferShapes, FillsUnsetShapesAndAcceptsConsistentGraphs) {
  Graph g = small_graph();
  infer_shapes(g);
  EXPECT_EQ(g.tensor(1).shape, (Shape{2, 2, 2}));
}

TEST(InferShapes, RejectsInconsistentOps) {
  Graph g = small_graph();
  g.ops[0].weights.push_back(1);
  expect_error([&] { infer_shapes(g); }, ErrorCode::invalid_model,
               "op 'conv' (conv2d): has 3 weights, expected 2");
  g = small_graph();
  g.tensors[3].shape = {2, 2, 3};
  expect_error([&] { infer_shapes(g); }, ErrorCode::invalid_model, "op 'add' (add)");
  g = small_graph();
  g.ops[0].rq.mul = {1, 2, 3};
  g.ops[0].rq.add = {0, 0, 0};
  expect_error([&] { infer_shapes(g); }, ErrorCode::invalid_model, "requant has 3 channels");
  g = small_graph();
  std::swap(g.ops[0], g.ops[2]);
  expect_error([&] { infer_shapes(g); }, ErrorCode::invalid_model, "used before it is defined");
}

TEST(Prune, RemovesDeadOpsAndRenumbersTensors) {
  Graph g = small_graph();
  infer_shapes(g);
  prune(g);
  ASSERT_EQ(g.ops.size(), 2u);
  EXPECT_EQ(g.ops[1].name, "add");
  ASSERT_EQ(g.tensors.size(), 3u);
  EXPECT_EQ(g.tensor(g.outputs[0]).name, "y");
  EXPECT_EQ(g.outputs[0], 2);
  EXPECT_EQ(g.ops[1].inputs, (std::vector<int>{1, 1}));
}

TEST(Text, IsStableAndReadable) {
  Graph g = small_graph();
  run_passes(g, standard_passes());
  const std::string text = to_text(g);
  Graph again = small_graph();
  run_passes(again, standard_passes());
  EXPECT_EQ(to_text(again), text);
  // Hand-written lines of the format (text.h).
  EXPECT_EQ(text.substr(0, text.find('\n')), "graph \"small\" dialect quantlab");
  EXPECT_NE(text.find("\ninput %0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\ntensor %0 \"x\" u8 [2, 2, 1]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\ntensor %1 \"c\" u8 [2, 2, 2]\n"), std::string::npos) << text;
  EXPECT_NE(
      text.find(
          "\nop 0 conv2d \"conv\" (%0) -> %1 k=1x1 s=1x1 pad=0,0,0,0 groups=1 u8->u8 weights=[2]#"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("{3,-1}"), std::string::npos) << text;
  EXPECT_NE(text.find("shift=1 clamp=0..255"), std::string::npos) << text;
  EXPECT_NE(text.find("\nop 1 add \"add\" (%1, %1) -> %2 in1=off in2=off out=(1*x+0)>>1 "
                      "clamp=0..255 u8,u8->u8\n"),
            std::string::npos)
      << text;
  // The text ends with the outputs: the heads are the model's, not the IR's.
  EXPECT_EQ(text.size() - text.rfind("\noutput %2\n"), std::string("\noutput %2\n").size()) << text;
  EXPECT_EQ(text.find("heads"), std::string::npos) << text;
  // The digest changes with any weight.
  Graph h = g;
  h.ops[0].weights[1] = -2;
  EXPECT_NE(to_text(h), text);
}

TEST(Passes, PrintAfterHooks) {
  expect_error(
      [] {
        print_after_hooks("nope", {"import", "prune"});
      },
      ErrorCode::usage, "unknown pass 'nope'");
  EXPECT_FALSE(print_after_hooks("", {"prune"}).after_pass);
  std::vector<std::string> seen;
  Graph g = small_graph();
  run_passes(g, standard_passes(),
             {.after_pass = [&](const std::string& n, const Graph&) { seen.push_back(n); }});
  EXPECT_EQ(seen, (std::vector<std::string>{"infer-shapes", "prune"}));
}

TEST(ReferenceExecutor, ComputesHandCheckedValues) {
  Graph g = small_graph();
  run_passes(g, standard_passes());
  const auto in = TensorData::from_values({2, 2, 1}, DType::u8, {0, 10, 100, 255});
  const auto out = run_reference(g, in);
  ASSERT_EQ(out.size(), 2u);
  // conv channel 0: (3x*1 + 1) >> 1; channel 1: (-x*2 + 600) >> 1, clamped to [0, 255].
  EXPECT_EQ(out[0].dtype, DType::u8);
  const std::vector<int32_t> conv{0, 255, 15, 255, 150, 200, 255, 45};
  for (std::size_t i = 0; i < conv.size(); ++i) EXPECT_EQ(out[0].at(i), conv[i]) << i;
  // add: (c + c) >> 1 = c
  for (std::size_t i = 0; i < conv.size(); ++i) EXPECT_EQ(out[1].at(i), conv[i]) << i;
  expect_error(
      [&] {
        run_reference(g, TensorData::zeros({2, 2, 1}, DType::i8));
      },
      ErrorCode::invalid_data, "the model expects u8");
  expect_error(
      [] {
        TensorData::from_values({1, 1, 2}, DType::u8, {1, 256});
      },
      ErrorCode::invalid_data, "does not fit u8");
}

}  // namespace
}  // namespace wren::ir

namespace wren::ir {
namespace {

TEST(ReferenceExecutor, RefusesAnInconsistentGraphInsteadOfReadingOutOfBounds) {
  Graph g = small_graph();
  run_passes(g, standard_passes());
  g.ops[0].weights.pop_back();
  test::expect_error(
      [&] {
        run_reference(g, TensorData::zeros({2, 2, 1}, DType::u8));
      },
      ErrorCode::invalid_model, "has 1 weights, expected 2");
}

}  // namespace
}  // namespace wren::ir
