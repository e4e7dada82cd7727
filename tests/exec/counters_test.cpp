// The executor's per-layer counters (what the DMA engine moved, kernel calls,
// MACs) equal the compile-time report's figures exactly, including the
// L3 -> L2 weight streaming of a network that does not fit L2.
#include <gtest/gtest.h>

#include "exec_support.h"
#include "random_net.h"
#include "wren/backend/report.h"
#include "wren/base/data_path.h"
#include "wren/frontend/import.h"

namespace wren::exec_test {
namespace {

using runtime::ExecMode;
using runtime::ExecOptions;
using runtime::MemLevel;

struct PlanFigures {
  uint64_t l2_l1_transfers = 0, l1_l2_transfers = 0, l3_l2_transfers = 0;
};

// Transfer counts straight from the plan's tables (the report gives bytes).
PlanFigures plan_figures(const fb::Node& node) {
  PlanFigures f;
  for (const fb::Tile* t : *node.tiles()) {
    f.l2_l1_transfers += t->dma_in() ? t->dma_in()->size() : 0;
    f.l1_l2_transfers += t->dma_out() ? t->dma_out()->size() : 0;
  }
  f.l3_l2_transfers = node.l3_prefetch() ? node.l3_prefetch()->size() : 0;
  return f;
}

void expect_counters_match_report(const std::vector<uint8_t>& bytes, const ExecOptions& o) {
  SCOPED_TRACE(describe(o));
  const LoadedPlan plan = load_plan_bytes(bytes, "counters.wplan");
  const backend::Report report = backend::make_report(*plan.plan());
  runtime::Executor ex = make_executor(bytes, o);
  const auto& in = ex.input_tensor();
  std::vector<std::byte> input(in.bytes, std::byte{3});
  const runtime::RunResult& r = ex.run(input);
  ASSERT_EQ(r.counters.size(), report.layers.size());
  for (std::size_t i = 0; i < report.layers.size(); ++i) {
    const backend::LayerReport& l = report.layers[i];
    const runtime::LayerCounters& c = r.counters[i];
    const PlanFigures f = plan_figures(*plan->nodes()->Get(static_cast<flatbuffers::uoffset_t>(i)));
    SCOPED_TRACE("layer " + l.name);
    EXPECT_EQ(c.name, l.name);
    EXPECT_EQ(c.dma.bytes(MemLevel::l2, MemLevel::l1), l.dma_l2_to_l1_bytes);
    EXPECT_EQ(c.dma.bytes(MemLevel::l1, MemLevel::l2), l.dma_l1_to_l2_bytes);
    EXPECT_EQ(c.dma.bytes(MemLevel::l3, MemLevel::l2), l.dma_l3_to_l2_bytes);
    EXPECT_EQ(c.dma.transfers(MemLevel::l2, MemLevel::l1), f.l2_l1_transfers);
    EXPECT_EQ(c.dma.transfers(MemLevel::l1, MemLevel::l2), f.l1_l2_transfers);
    EXPECT_EQ(c.dma.transfers(MemLevel::l3, MemLevel::l2), f.l3_l2_transfers);
    EXPECT_EQ(c.dma.bytes(MemLevel::l2, MemLevel::l2) + c.dma.bytes(MemLevel::l1, MemLevel::l1),
              0u);
    EXPECT_EQ(c.kernel_calls, l.tiles);  // one fork per tile
    EXPECT_EQ(c.macs, l.macs);
  }
}

TEST(Counters, NemoDronetEqualsTheReport) {
  const ir::Graph g = frontend::import_onnx(find_data("models/nemo-dronet/model_int.onnx")).graph;
  for (uint32_t budget : {32000u, 16000u}) {
    expect_counters_match_report(compile(g, budget), ExecOptions{.cores = 8, .host_threads = 2});
  }
}

// Convolutions with large weights on a small map, compiled for an L2 too
// small for all of them: some segments stream from L3.
ir::Graph heavy_weights_graph() {
  ir::Graph g;
  g.name = "heavy";
  g.dialect = ir::Dialect::quantlab;
  int cur = g.add_tensor({"input", {8, 8, 64}, ir::DType::u8, 0});
  g.input = cur;
  std::mt19937 rng(5);
  for (int i = 0; i < 5; ++i) {
    kernels::Conv2dParams p;
    p.in_h = p.in_w = p.out_h = p.out_w = 8;
    p.in_c = p.out_c = 64;
    p.k_h = p.k_w = 3;
    p.pad_top = p.pad_bottom = p.pad_left = p.pad_right = 1;
    ir::Op op;
    op.name = "conv" + std::to_string(i);
    op.type = ir::OpType::conv2d;
    op.inputs = {cur};
    op.params = p;
    op.weights.resize(64 * 9 * 64);
    for (auto& w : op.weights) w = static_cast<int8_t>(rng() & 0xFF);
    op.rq.mul.assign(64, 3);
    op.rq.add.assign(64, 1 << 14);
    op.rq.shift = 15;
    op.rq.lo = 0, op.rq.hi = 255;
    cur = g.add_tensor({op.name + ".out", {8, 8, 64}, ir::DType::u8, 0});
    op.output = cur;
    g.ops.push_back(std::move(op));
  }
  g.outputs = {cur};
  return g;
}

TEST(Counters, L3StreamedWeightsEqualTheReport) {
  backend::Target t = target_with_budget(20000);
  t.l2_bytes = 160000;
  t.l2_reserved_bytes = 0;
  const std::vector<uint8_t> bytes = backend::compile_graph(heavy_weights_graph(), t).plan_bytes;
  const LoadedPlan plan = load_plan_bytes(bytes, "heavy");
  int streamed = 0;
  for (const fb::Node* n : *plan->nodes())
    streamed += n->l3_prefetch() && n->l3_prefetch()->size() > 0;
  ASSERT_GT(streamed, 0) << "the test needs weights in L3";
  expect_counters_match_report(bytes, ExecOptions{.cores = 2, .host_threads = 2, .checked = true});
  expect_counters_match_report(bytes, ExecOptions{.cores = 8, .host_threads = 1});
  expect_counters_match_report(
      bytes, ExecOptions{.cores = 8, .host_threads = 2, .dma_worker_min_bytes = 0});
}

TEST(Counters, L3StreamedWeightsGiveTheReferenceBits) {
  backend::Target t = target_with_budget(20000);
  t.l2_bytes = 160000;
  t.l2_reserved_bytes = 0;
  const ir::Graph g = heavy_weights_graph();
  const std::vector<uint8_t> bytes = backend::compile_graph(g, t).plan_bytes;
  const ir::TensorData input = random_input(g.tensor(g.input), 11);
  const std::vector<ir::TensorData> expected = ir::run_reference(g, input);
  for (ExecMode mode : {ExecMode::emulate, ExecMode::fast}) {
    runtime::Executor ex = make_executor(bytes, ExecOptions{.mode = mode,
                                                            .cores = 8,
                                                            .host_threads = 2,
                                                            .checked = true,
                                                            .keep_layer_outputs = true});
    const runtime::RunResult& r = ex.run(as_bytes(input));
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_TRUE(same_layer(r.layers[i], expected[i]));
  }
}

TEST(Counters, FastModeCountsOneKernelCallPerLayerAndNoDma) {
  const ir::Graph g = RandomNetBuilder(3).build();
  const std::vector<uint8_t> bytes = compile(g, 3000);
  runtime::Executor ex =
      make_executor(bytes, ExecOptions{.mode = ExecMode::fast, .host_threads = 2});
  std::vector<std::byte> input(ex.input_tensor().bytes, std::byte{1});
  const runtime::RunResult& r = ex.run(input);
  ASSERT_EQ(r.counters.size(), g.ops.size());
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    EXPECT_EQ(r.counters[i].kernel_calls, 1u);
    EXPECT_EQ(r.counters[i].dma.total_bytes(), 0u);
    EXPECT_EQ(r.counters[i].macs, static_cast<uint64_t>(g.ops[i].macs()));
  }
}

}  // namespace
}  // namespace wren::exec_test
