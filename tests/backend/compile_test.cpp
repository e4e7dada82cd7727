#include "wren/backend/compile.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "plan_validator.h"
#include "test_graphs.h"
#include "wren/backend/report.h"
#include "wren/base/error.h"
#include "wren/kernels/select.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

LoadedPlan compile(const ir::Graph& g, const Target& t) {
  return load_plan_bytes(compile_graph(g, t).plan_bytes, g.name);
}

Target target_with_budget(uint32_t budget) {
  Target t = load_default_target();
  if (budget > t.l1_bytes - t.l1_stack_core0_bytes - (t.cores - 1) * t.l1_stack_other_bytes) {
    // A whole-L1 budget (as in Deeploy's budget sweeps): no stacks reserved.
    t.l1_stack_core0_bytes = t.l1_stack_other_bytes = 0;
    t.l1_budget_bytes = budget;
  } else {
    set_l1_budget(t, budget);
  }
  return t;
}

void expect_report_consistent(const fb::Plan& plan) {
  const Report r = make_report(plan);
  uint64_t cycles = 0, macs = 0, in = 0, out = 0, l3 = 0, tiles = 0;
  for (const LayerReport& l : r.layers) {
    cycles += l.cycles, macs += l.macs, in += l.dma_l2_to_l1_bytes, out += l.dma_l1_to_l2_bytes;
    l3 += l.dma_l3_to_l2_bytes, tiles += l.tiles;
    EXPECT_LE(l.l1_bytes, plan.target()->l1_budget_bytes()) << l.name;
  }
  EXPECT_EQ(r.total.cycles, cycles);
  EXPECT_EQ(r.total.cycles, plan.total_cycles());
  EXPECT_EQ(r.total.macs, macs);
  EXPECT_EQ(r.total.dma_l2_to_l1_bytes, in);
  EXPECT_EQ(r.total.dma_l1_to_l2_bytes, out);
  EXPECT_EQ(r.total.dma_l3_to_l2_bytes, l3);
  EXPECT_EQ(r.total.tiles, tiles);
  EXPECT_DOUBLE_EQ(r.total.latency_ms,
                   static_cast<double>(cycles) / plan.target()->cluster_hz() * 1e3);
}

class DronetAtBudget : public ::testing::TestWithParam<uint32_t> {};

TEST_P(DronetAtBudget, PlanIsValid) {
  const ir::Graph g = testing::make_dronet_graph();
  const Target t = target_with_budget(GetParam());
  const LoadedPlan plan = compile(g, t);
  EXPECT_EQ(plan->nodes()->size(), g.ops.size());
  EXPECT_EQ(plan->target()->l1_budget_bytes(), GetParam());
  EXPECT_LE(plan->l1_peak_bytes(), GetParam());
  const auto problems = testing::validate_plan(*plan.plan());
  EXPECT_TRUE(problems.empty()) << join(problems);
  expect_report_consistent(*plan.plan());
  EXPECT_EQ(make_report(*plan.plan()).total.macs, static_cast<uint64_t>(g.macs()));
}

INSTANTIATE_TEST_SUITE_P(Budgets, DronetAtBudget,
                         ::testing::Values(64000u, 36700u, 32000u, 16000u));

// PULP-Dronet without its classifier, down to budgets where every layer is
// cut into many edge tiles.
ir::Graph dronet_body() {
  ir::Graph g = testing::make_dronet_graph();
  g.ops.pop_back();
  g.outputs = {g.ops.back().output};
  return g;
}

class DronetBodyAtBudget : public ::testing::TestWithParam<uint32_t> {};

TEST_P(DronetBodyAtBudget, PlanIsValid) {
  const LoadedPlan plan = compile(dronet_body(), target_with_budget(GetParam()));
  const auto problems = testing::validate_plan(*plan.plan());
  EXPECT_TRUE(problems.empty()) << join(problems);
  expect_report_consistent(*plan.plan());
}

INSTANTIATE_TEST_SUITE_P(Budgets, DronetBodyAtBudget, ::testing::Values(8000u, 6000u, 4000u));

// The tiles of the plan's node named `name`.
const flatbuffers::Vector<flatbuffers::Offset<fb::Tile>>& node_tiles(const fb::Plan& plan,
                                                                     const std::string& name) {
  for (const fb::Node* n : *plan.nodes())
    if (n->name()->str() == name) return *n->tiles();
  throw std::runtime_error("no node " + name);
}

TEST(Compile, LinearTilesItsInputFeaturesOnlyWhenTheyDoNotFit) {
  // At the default budget the 6272 inputs of the classifier fit whole: no
  // partial sums. At 8000 B they do not (6272 B of input alone with one
  // output's 6272 B of weights): input-feature tiles accumulate int32
  // partial sums in L1, the last requantizes and writes the output.
  const ir::Graph g = testing::make_dronet_graph();
  const LoadedPlan whole = compile(g, load_default_target());
  for (const fb::Tile* t : node_tiles(*whole.plan(), "fc"))
    EXPECT_TRUE(t->in_ch_first() && t->in_ch_last());

  const LoadedPlan split = compile(g, target_with_budget(8000));
  int firsts = 0, lasts = 0, k_tiles = 0;
  for (const fb::Tile* t : node_tiles(*split.plan(), "fc")) {
    ++k_tiles;
    firsts += t->in_ch_first(), lasts += t->in_ch_last();
    EXPECT_EQ(t->dma_out() ? t->dma_out()->size() : 0u, t->in_ch_last() ? 1u : 0u);
    EXPECT_LT(t->in_chs(), 6272);
  }
  EXPECT_GT(k_tiles, firsts);
  EXPECT_EQ(firsts, lasts);  // one chain per output tile
  const auto problems = testing::validate_plan(*split.plan());
  EXPECT_TRUE(problems.empty()) << join(problems);
  expect_report_consistent(*split.plan());
}

TEST(Compile, SmallerBudgetsNeedMoreTilesAndNoLessTime) {
  const ir::Graph g = dronet_body();
  const Report big = make_report(*compile(g, target_with_budget(32000)).plan());
  const Report small = make_report(*compile(g, target_with_budget(8000)).plan());
  EXPECT_GT(small.total.tiles, big.total.tiles);
  EXPECT_GE(small.total.cycles, big.total.cycles);
}

TEST(Compile, DronetKeepsResidualBranchesAliveAndStreamsWeights) {
  const ir::Graph g = testing::make_dronet_graph();
  const LoadedPlan plan = compile(g, load_default_target());
  // pool1's output feeds block1.conv1 and block1.bypass (node 4): it must live until then.
  const fb::Tensor* pool1 =
      plan->tensors()->Get(static_cast<flatbuffers::uoffset_t>(g.ops[1].output));
  EXPECT_EQ(pool1->last_use(), 4);
  // 320 kB of weights + 360 kB peak activations exceed 448 kB of usable L2: some go to L3.
  EXPECT_GT(plan->l3_bytes(), 0u);
  EXPECT_LE(plan->l2_peak_bytes(), 512u * 1024 - plan->target()->l2_reserved_bytes());
}

TEST(Compile, InputChannelTilingWithPartialSums) {
  // 4 output channels of 3x3x256 weights are 9216 B: more than the budget allows.
  const ir::Graph g = testing::make_conv_graph(8, 8, 256, 64, 3, 1, 1);
  const LoadedPlan plan = compile(g, target_with_budget(8000));
  bool partial = false;
  for (const fb::Tile* tile : *plan->nodes()->Get(0)->tiles()) partial |= !tile->in_ch_first();
  EXPECT_TRUE(partial);
  const auto problems = testing::validate_plan(*plan.plan());
  EXPECT_TRUE(problems.empty()) << join(problems);
}

TEST(Compile, DepthwisePointwiseAvgpool) {
  ir::Graph g = testing::make_mobilenet_v1_graph(32);
  // Keep it small: conv0, dw1, pw1, dw2, pw2, then the classifier is cut.
  g.ops.resize(5);
  g.outputs = {g.ops.back().output};
  for (uint32_t budget : {36700u, 8000u}) {
    const LoadedPlan plan = compile(g, target_with_budget(budget));
    const auto problems = testing::validate_plan(*plan.plan());
    EXPECT_TRUE(problems.empty()) << budget << "\n" << join(problems);
    // The recorded variant is one the predicates allow for the layer.
    for (int n : {1, 2}) {
      const auto allowed = kernels::conv2d_candidates(g.ops[static_cast<std::size_t>(n)].conv(), 8);
      const auto chosen = static_cast<kernels::KernelId>(
          plan->nodes()->Get(static_cast<flatbuffers::uoffset_t>(n))->kernel());
      EXPECT_NE(std::find(allowed.begin(), allowed.end(), chosen), allowed.end()) << n;
    }
  }
}

TEST(Compile, AvgpoolAndLinearClassifier) {
  const ir::Graph g = testing::make_classifier_graph(4, 64, 10);
  for (uint32_t budget : {36700u, 600u}) {
    const LoadedPlan plan = compile(g, target_with_budget(budget));
    const auto problems = testing::validate_plan(*plan.plan());
    EXPECT_TRUE(problems.empty()) << budget << "\n" << join(problems);
    EXPECT_EQ(plan->nodes()->Get(0)->kernel(), static_cast<uint8_t>(kernels::KernelId::avgpool_ho));
    EXPECT_EQ(plan->nodes()->Get(1)->kernel(), static_cast<uint8_t>(kernels::KernelId::linear_co));
    expect_report_consistent(*plan.plan());
  }
}

TEST(Compile, LayerThatFitsNoTilingNamesLayerAndBytes) {
  const ir::Graph g = testing::make_dronet_graph();
  try {
    compile_graph(g, target_with_budget(300));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::does_not_fit);
    const std::string m = e.what();
    EXPECT_NE(m.find("layer 'conv1'"), std::string::npos) << m;
    EXPECT_NE(m.find("budget is 300 bytes"), std::string::npos) << m;
    EXPECT_NE(m.find("needs at least"), std::string::npos) << m;
  }
}

TEST(Compile, ActivationsTooLargeForL2LiveInL3InRowBands) {
  // 400x400x3 input and a 400x400x8 output: 1.76 MB alive at once.
  const ir::Graph g = testing::make_conv_graph(400, 400, 3, 8, 3, 1, 1);
  const std::vector<uint8_t> bytes = compile_graph(g, load_default_target()).plan_bytes;
  const LoadedPlan plan = load_plan_bytes(bytes, "l3.wplan");
  int l3_tensors = 0;
  for (const fb::Tensor* t : *plan.plan()->tensors()) l3_tensors += t->level() == fb::MemLevel::l3;
  EXPECT_GE(l3_tensors, 1);
  const fb::Node* conv = plan.plan()->nodes()->Get(0);
  ASSERT_NE(conv->l3_bands(), nullptr);
  EXPECT_GT(conv->l3_bands()->size(), 1u);
  EXPECT_LE(plan.plan()->l2_peak_bytes(), load_default_target().l2_usable_bytes());
}

TEST(Compile, NetworkTooLargeForL2SaysByHowMuch) {
  // One row of 200000 pixels: a band cannot be smaller than the whole map.
  const ir::Graph g = testing::make_conv_graph(1, 200000, 3, 8, 1, 1, 0);
  try {
    compile_graph(g, load_default_target());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::does_not_fit);
    const std::string m = e.what();
    EXPECT_NE(m.find("fits neither L2 nor L2+L3"), std::string::npos) << m;
    EXPECT_NE(m.find("bytes too many"), std::string::npos) << m;
  }
}

TEST(Compile, AbsurdTargetCostsAreAnInvalidConfigNotAnOverflow) {
  Target t = load_default_target();
  t.l2_l1.bytes_per_cycle = 1e-300;  // parse_target accepts any positive number
  try {
    compile_graph(testing::make_dronet_graph(), t);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_config);
    EXPECT_NE(std::string(e.what()).find("cycle estimate"), std::string::npos) << e.what();
  }
}

TEST(Compile, InconsistentGraphIsAnInvalidModel) {
  ir::Graph g = testing::make_dronet_graph();
  g.ops[2].weights.pop_back();
  try {
    compile_graph(g, load_default_target());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_model);
    EXPECT_NE(std::string(e.what()).find(g.ops[2].name), std::string::npos);
  }
}

TEST(Report, FormatsAndPlot) {
  const LoadedPlan plan = compile(testing::make_dronet_graph(), load_default_target());
  const Report r = make_report(*plan.plan());
  const auto j = nlohmann::json::parse(format_report_json(r));
  ASSERT_EQ(j["layers"].size(), plan->nodes()->size());
  for (const char* key : {"cycles", "macs", "mac_per_cycle", "latency_ms", "fps", "l1_peak_bytes",
                          "l2_peak_bytes", "l3_bytes"}) {
    EXPECT_TRUE(j["total"].contains(key)) << key;
  }
  EXPECT_EQ(j["total"]["cycles"].get<uint64_t>(), plan->total_cycles());
  const std::string csv = format_report_csv(r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(r.layers.size()) + 2);
  EXPECT_NE(format_report_table(r).find("conv2d_im2col"), std::string::npos);
  const auto png = std::filesystem::temp_directory_path() / "wren_backend_report_test.png";
  write_report_plot(*plan.plan(), r, png);
  const cv::Mat img = cv::imread(png.string());
  EXPECT_GT(img.cols, 800);
  EXPECT_GT(img.rows, 600);
  std::filesystem::remove(png);
}

}  // namespace
}  // namespace wren::backend

namespace wren::backend {
namespace {

// Deeploy-style sweep: random layer shapes at random budgets, every plan
// checked by the independent validator (edge tiles, halos, odd channels).
TEST(Compile, RandomLayersAtRandomBudgetsStayValid) {
  std::mt19937 rng(2024);
  int compiled = 0;
  for (int round = 0; round < 40; ++round) {
    const int k = std::array{1, 3, 5}[rng() % 3];
    const int stride = 1 + static_cast<int>(rng() % 2);
    const int pad = static_cast<int>(rng() % (k / 2 + 1));
    const int h = k + static_cast<int>(rng() % 30), w = k + static_cast<int>(rng() % 30);
    const int in_c = 1 + static_cast<int>(rng() % 40), out_c = 1 + static_cast<int>(rng() % 40);
    const uint32_t budget = 1500 + static_cast<uint32_t>(rng() % 30000);
    const ir::Graph g = testing::make_conv_graph(h, w, in_c, out_c, k, stride, pad);
    SCOPED_TRACE(fmt::format("{}x{}x{} -> {} k{} s{} p{} budget {}", h, w, in_c, out_c, k, stride,
                             pad, budget));
    try {
      const LoadedPlan plan = compile(g, target_with_budget(budget));
      const auto problems = testing::validate_plan(*plan.plan());
      EXPECT_TRUE(problems.empty()) << join(problems);
      expect_report_consistent(*plan.plan());
      ++compiled;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::does_not_fit) << e.what();
    }
  }
  EXPECT_GT(compiled, 30);
}

}  // namespace
}  // namespace wren::backend

namespace wren::backend {
namespace {

// The validator must catch broken plans: each mutation of a valid plan is reported.
TEST(Validator, CatchesBrokenPlans) {
  const std::vector<uint8_t> good =
      compile_graph(testing::make_dronet_graph(), load_default_target()).plan_bytes;
  ASSERT_TRUE(testing::validate_plan(*load_plan_bytes(good, "good").plan()).empty());
  const auto problems_after = [&](const std::function<void(fb::PlanT&)>& mutate) {
    std::unique_ptr<fb::PlanT> p = load_plan_bytes(good, "good").unpack();
    mutate(*p);
    const LoadedPlan bad = load_plan_bytes(pack_plan(*p), "bad");
    return testing::validate_plan(*bad.plan());
  };
  // A tile dropped: part of the output is never written.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) { p.nodes[0]->tiles.pop_back(); }).empty());
  // A tile duplicated: output written twice.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 auto copy = std::make_unique<fb::TileT>(*p.nodes[2]->tiles[0]);
                 p.nodes[2]->tiles.push_back(std::move(copy));
               }).empty());
  // An input transfer reading one byte off.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 auto& t = p.nodes[3]->tiles[1]->dma_in[0];
                 t = fb::DmaTransfer(t.src_level(), t.src_offset() + 1, t.dst_level(),
                                     t.dst_offset(), t.inner_bytes(), t.count_1(), t.src_stride_1(),
                                     t.dst_stride_1(), t.count_2(), t.src_stride_2(),
                                     t.dst_stride_2());
               }).empty());
  // An output buffer moved onto the input buffer.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 auto& tile = *p.nodes[0]->tiles[3];
                 uint32_t input_offset = 0;
                 for (auto& b : tile.buffers)
                   if (b->kind == fb::BufferKind::input) input_offset = b->offset;
                 for (auto& b : tile.buffers)
                   if (b->kind == fb::BufferKind::output) b->offset = input_offset;
               }).empty());
  // A buffer beyond the L1 budget.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 p.nodes[1]->tiles[0]->buffers[0]->offset = p.target->l1_budget_bytes;
               }).empty());
  // A halo row missing from a tile's input.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 auto& tile = *p.nodes[2]->tiles[1];
                 tile.in_rows -= 1;
               }).empty());
  // Two live activations placed on top of each other.
  EXPECT_FALSE(problems_after([](fb::PlanT& p) {
                 for (auto& r : p.memory_map)
                   if (r->kind == fb::RegionKind::weights && r->level == fb::MemLevel::l2)
                     r->offset = 0;
               }).empty());
}

}  // namespace
}  // namespace wren::backend
