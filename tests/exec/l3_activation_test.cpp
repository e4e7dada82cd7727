// Activations that do not fit L2 (docs/l3-activations.md): random networks
// compiled for a target whose L2 holds only part of their activations, so
// that tensors live in L3 and their layers run in row bands; tiled emulation
// (1 to 8 cores, checked) and fast mode equal the reference executor, every
// layer, bit for bit. Band geometry alone: every band of a random layer,
// computed on its own input rows, equals those rows of the whole layer.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "damaged_plan.h"
#include "exec_support.h"
#include "random_net.h"
#include "wren/backend/l3_bands.h"
#include "wren/backend/memory_placement.h"
#include "wren/backend/report.h"
#include "wren/base/error.h"
#include "wren/emitter/emit.h"

namespace wren::exec_test {
namespace {

using runtime::ExecMode;
using runtime::ExecOptions;

backend::Target target_with_l2(uint32_t l2_bytes, uint32_t l1_budget_bytes) {
  backend::Target t = target_with_budget(l1_budget_bytes);
  t.l2_bytes = l2_bytes;
  t.l2_reserved_bytes = 0;
  return t;
}

// The largest sum of activation bytes alive at one node.
uint64_t activation_peak(const ir::Graph& g) {
  const std::vector<backend::Lifetime> life = backend::tensor_lifetimes(g);
  uint64_t peak = 0;
  for (int n = 0; n < static_cast<int>(g.ops.size()); ++n) {
    uint64_t live = 0;
    for (std::size_t t = 0; t < g.tensors.size(); ++t)
      if (life[t].first <= n && n <= life[t].last) live += backend::tensor_bytes(g.tensors[t]);
    peak = std::max(peak, live);
  }
  return peak;
}

std::vector<uint8_t> compile_with(const ir::Graph& g, backend::Target target, bool dory) {
  backend::Compilation c;
  c.graph = &g;
  c.tiler = dory ? backend::TilerPolicy::dory : backend::TilerPolicy::wren;
  backend::apply_policy_settings(c.tiler, target);
  c.target = &target;
  backend::run_backend_passes(c);
  return std::move(c.plan_bytes);
}

ir::Graph random_big_net(uint32_t seed) {
  // Larger maps than RandomNetBuilder's default so that bands have rows to split.
  return RandomNetBuilder(seed).build();
}

TEST(L3Activations, BandsOfRandomNetsEqualReference) {
  std::mt19937 rng(1717);
  std::map<ir::OpType, int> banded;  // op type -> layers run in bands
  int l3_nets = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    const ir::Graph g = random_big_net(seed);
    const uint64_t peak = activation_peak(g);
    // A random share of the activation peak: some tensors must go to L3.
    double share = std::uniform_real_distribution<double>(0.35, 0.8)(rng);
    const uint32_t budget = std::uniform_int_distribution<uint32_t>(2000, 16000)(rng);
    // Every third net with DORY's policy (its L2 -> L1 rules inside each band).
    const bool dory = seed % 3 == 0;
    std::vector<uint8_t> plan;
    for (; share < 1.5 && plan.empty(); share *= 1.15) {
      const uint32_t l2 = static_cast<uint32_t>(static_cast<double>(peak) * share) / 8 * 8 + 64;
      try {
        plan = compile_with(g, target_with_l2(l2, budget), dory);
      } catch (const Error& e) {
        if (e.code() != ErrorCode::does_not_fit) throw;
      }
    }
    if (plan.empty()) continue;
    const LoadedPlan loaded = load_plan_bytes(plan, "l3.wplan");
    bool any_l3 = false;
    for (const fb::Tensor* t : *loaded.plan()->tensors())
      any_l3 = any_l3 || t->level() == fb::MemLevel::l3;
    for (const fb::Node* n : *loaded.plan()->nodes())
      if (n->l3_bands() && n->l3_bands()->size() > 0) ++banded[static_cast<ir::OpType>(n->op())];
    if (!any_l3) continue;
    ++l3_nets;
    const ir::TensorData input = random_input(g.tensor(g.input), seed);
    const std::vector<ir::TensorData> expected = ir::run_reference(g, input);
    const int cores_choice[] = {2, 3, 5, 7};
    const int cores = cores_choice[rng() % 4];
    SCOPED_TRACE(fmt::format("seed {} share {:.2f} budget {} cores {} tiler {}", seed, share,
                             budget, cores, dory ? "dory" : "wren"));
    // Emulate on 1 and 8 cores, on a random core count, and fast mode.
    std::vector<ExecOptions> modes = every_mode();
    modes.push_back(ExecOptions{.mode = ExecMode::emulate, .cores = cores, .host_threads = 2});
    for (ExecOptions o : modes) {
      o.checked = o.mode == ExecMode::emulate;
      o.keep_layer_outputs = true;
      o.dma_worker_min_bytes = seed % 2 == 0 ? 0 : runtime::DmaOptions::kWaitersOnly;
      runtime::Executor ex = make_executor(plan, o);
      const runtime::RunResult& r = ex.run(as_bytes(input));
      ASSERT_EQ(r.layers.size(), expected.size());
      for (std::size_t i = 0; i < expected.size(); ++i)
        EXPECT_TRUE(same_layer(r.layers[i], expected[i])) << describe(o) << " layer " << i;
      if (o.mode != ExecMode::emulate) continue;
      // The emulated DMA moved what the report says, layer by layer.
      const backend::Report report = backend::make_report(*loaded.plan());
      for (std::size_t i = 0; i < report.layers.size(); ++i) {
        const runtime::DmaCounters& c = r.counters[i].dma;
        EXPECT_EQ(c.bytes(runtime::MemLevel::l3, runtime::MemLevel::l2),
                  report.layers[i].dma_l3_to_l2_bytes)
            << "layer " << i;
        EXPECT_EQ(c.bytes(runtime::MemLevel::l2, runtime::MemLevel::l3),
                  report.layers[i].dma_l2_to_l3_bytes)
            << "layer " << i;
        EXPECT_EQ(c.bytes(runtime::MemLevel::l2, runtime::MemLevel::l1),
                  report.layers[i].dma_l2_to_l1_bytes)
            << "layer " << i;
      }
    }
  }
  EXPECT_GE(l3_nets, 10);
  for (ir::OpType op :
       {ir::OpType::conv2d, ir::OpType::maxpool, ir::OpType::avgpool, ir::OpType::add})
    EXPECT_GT(banded[op], 0) << ir::op_type_name(op) << " never ran in bands";
}

// One op over the rows of one band: a graph of its band tensors.
ir::Graph band_graph(const ir::Graph& g, const ir::Op& op, const backend::BandRows& b) {
  ir::Graph sub;
  sub.name = "band";
  sub.dialect = g.dialect;
  ir::Op o = op;
  o.inputs.clear();
  for (int id : op.inputs) {
    ir::Tensor t = g.tensor(id);
    t.shape.h = op.type == ir::OpType::add ? b.out_rows : b.in_rows;
    o.inputs.push_back(sub.add_tensor(t));
  }
  ir::Tensor out = g.tensor(op.output);
  out.shape.h = b.out_rows;
  o.output = sub.add_tensor(out);
  o.params = backend::band_params(g, op, b);
  sub.input = o.inputs.front();
  sub.outputs = {o.output};
  sub.ops.push_back(o);
  return sub;
}

ir::TensorData rows_of(const ir::TensorData& t, const ir::Tensor& shape, int first, int rows) {
  ir::TensorData r = t;
  const std::size_t row = backend::tensor_row_bytes(shape);
  r.shape.h = rows;
  r.bytes.assign(t.bytes.begin() + static_cast<std::ptrdiff_t>(row * first),
                 t.bytes.begin() + static_cast<std::ptrdiff_t>(row * (first + rows)));
  return r;
}

TEST(L3Activations, EveryBandEqualsItsRowsOfTheWholeLayer) {
  std::mt19937 rng(4242);
  int checked = 0;
  for (uint32_t seed = 100; seed < 160; ++seed) {
    const ir::Graph g = RandomNetBuilder(seed).build();
    const ir::TensorData input = random_input(g.tensor(g.input), seed);
    const std::vector<ir::TensorData> values = ir::run_reference(g, input);
    for (std::size_t i = 0; i < g.ops.size(); ++i) {
      const ir::Op& op = g.ops[i];
      if (!backend::bandable(op) || op.inputs.size() != 1) continue;
      // The op's input value: the network input or an earlier op's output.
      const int in_id = op.inputs[0];
      const ir::TensorData* in = &input;
      for (std::size_t j = 0; j < i; ++j)
        if (g.ops[j].output == in_id) in = &values[j];
      const int out_h = g.tensor(op.output).shape.h;
      const int rows = std::uniform_int_distribution<int>(1, out_h)(rng);
      for (const backend::BandRows& b : backend::layer_bands(g, op, rows)) {
        const ir::Graph sub = band_graph(g, op, b);
        const ir::TensorData band_in = rows_of(*in, g.tensor(in_id), b.in_begin, b.in_rows);
        const std::vector<ir::TensorData> got = ir::run_reference(sub, band_in);
        const ir::TensorData want =
            rows_of(values[i], g.tensor(op.output), b.out_begin, b.out_rows);
        EXPECT_EQ(got.back().bytes, want.bytes)
            << "seed " << seed << " op " << op.name << " band rows " << b.out_begin << "+"
            << b.out_rows << " of " << out_h;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// A conv over 64x64x8 -> 64x64x8 with L2 for a third of it: input and
// output in L3, the conv in bands.
std::vector<uint8_t> banded_plan() {
  ir::Graph g;
  g.name = "banded";
  g.dialect = ir::Dialect::quantlab;
  g.input = g.add_tensor({"input", {64, 64, 8}, ir::DType::u8, 0});
  ir::Op op;
  op.name = "conv";
  op.type = ir::OpType::conv2d;
  kernels::Conv2dParams p;
  p.in_h = p.in_w = p.out_h = p.out_w = 64;
  p.in_c = p.out_c = 8;
  p.k_h = p.k_w = 3;
  p.pad_top = p.pad_bottom = p.pad_left = p.pad_right = 1;
  op.params = p;
  op.inputs = {g.input};
  op.weights.assign(8 * 9 * 8, 3);
  op.rq.mul.assign(8, 1);
  op.rq.add.assign(8, 0);
  op.rq.shift = 6;
  op.output = g.add_tensor({"conv.out", {64, 64, 8}, ir::DType::u8, 0});
  g.ops.push_back(op);
  g.outputs = {op.output};
  return backend::compile_graph(g, target_with_l2(16384, 8000)).plan_bytes;
}

TEST(L3Activations, CorruptBandsAreOneLineErrors) {
  const std::vector<uint8_t> good = banded_plan();
  {
    const LoadedPlan p = load_plan_bytes(good, "good");
    ASSERT_NE(p.plan()->nodes()->Get(0)->l3_bands(), nullptr);
    ASSERT_GT(p.plan()->nodes()->Get(0)->l3_bands()->size(), 1u);
    const ir::TensorData input =
        random_input(ir::Tensor{"input", {64, 64, 8}, ir::DType::u8, 0}, 3);
    runtime::Executor ex(load_plan_bytes(good, "good"), ExecOptions{.checked = true});
    ex.run(as_bytes(input));
  }
  const auto band = [](fb::PlanT& p) -> fb::L3BandT& { return *p.nodes[0]->l3_bands[0]; };
  // Rewrites one transfer of the plan (flatbuffers structs are immutable).
  const auto moved = [](fb::DmaTransfer& x, auto change) {
    plan::Transfer t = plan::from_fb(x);
    change(t);
    x = plan::to_fb(t);
  };
  expect_invalid_plan(edited(good,
                             [&](fb::PlanT& p) {
                               moved(band(p).load[0],
                                     [](plan::Transfer& t) { t.src_offset = 1u << 30; });
                             }),
                      "l3_bands[0].load[0]");
  expect_invalid_plan(edited(good,
                             [&](fb::PlanT& p) {
                               moved(band(p).load[0],
                                     [](plan::Transfer& t) { t.src_offset += 64 * 64 * 8; });
                             }),
                      "outside the node's L3 inputs");
  expect_invalid_plan(edited(good,
                             [&](fb::PlanT& p) {
                               moved(band(p).store[0], [](plan::Transfer& t) { t.dst_offset = 0; });
                             }),
                      "outside the node's L3 output");
  expect_invalid_plan(edited(good, [&](fb::PlanT& p) { band(p).tiles += 1; }), "do not continue");
  expect_invalid_plan(edited(good, [&](fb::PlanT& p) { p.nodes[0]->l3_bands.pop_back(); }),
                      "l3_bands cover");
  expect_invalid_plan(edited(good, [&](fb::PlanT& p) { p.nodes[0]->l3_bands.clear(); }),
                      "has no l3_bands");
  expect_invalid_plan(edited(good, [&](fb::PlanT& p) { p.tensors[0]->offset = 1u << 30; }),
                      "outside L3");
}

// The emitted application runs bands (EmitApp.*residual1_l2_40000* runs one);
// its GVSoC build refuses them, naming the node: that HyperRAM driver
// serves no cluster writes.
TEST(L3Activations, EmitWritesBandsAndTheGvsocRefusalNamingTheNode) {
  const std::vector<uint8_t> bytes = banded_plan();
  const LoadedPlan plan = load_plan_bytes(bytes, "banded.wplan");
  const runtime::Memories memories(runtime::plan_arena_sizes(plan));
  const runtime::BoundPlan bound = runtime::bind_plan(plan, {}, memories);
  const emitter::Project project = emitter::emit_project(bound, {});
  std::string data, config;
  for (const emitter::ProjectFile& f : project.files) {
    if (f.path == "network_data.c") data = f.bytes;
    if (f.path == "net_config.h") config = f.bytes;
  }
  std::size_t bands = 0;
  for (const runtime::BoundNode& n : bound.nodes) bands += n.bands.size();
  ASSERT_GT(bands, 0u);
  EXPECT_NE(config.find(fmt::format("#define WREN_NUM_BANDS {} ", bands)), std::string::npos)
      << config;
  EXPECT_NE(data.find("#ifdef WREN_GVSOC\n#error \"node 'conv'"), std::string::npos) << data;
  EXPECT_NE(data.find("band 0 L3 -> L2 load 0"), std::string::npos) << data;
}

}  // namespace
}  // namespace wren::exec_test
