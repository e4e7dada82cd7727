// DORY's tiling policy (docs/dory-tiler.md): its rules on single layers
// (DORY's heuristics hold where they can), and whole plans under it (L1 fits,
// tiles cover the outputs exactly: the independent validator; every weight in
// L3; DORY's schedule; the policy named in the plan and the report).
#include "wren/backend/dory_policy.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "plan_validator.h"
#include "random_net.h"
#include "test_graphs.h"
#include "tiling/dory_rules.h"
#include "tiling/layer_facts.h"
#include "wren/backend/compile.h"
#include "wren/backend/report.h"
#include "wren/backend/target.h"
#include "wren/backend/tile_pass.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/frontend/import.h"
#include "wren/schema/plan_reader.h"

namespace wren::backend::tiling {
namespace {

LayerFacts conv_facts(int size, int in_c, int out_c, int k, int stride, int pad, uint32_t l1) {
  const ir::Graph g = testing::make_conv_graph(size, size, in_c, out_c, k, stride, pad);
  Target target = load_default_target();
  target.l1_budget_bytes = l1;
  return layer_facts(g, g.ops.front(), target);
}

TEST(DoryRules, ALayerThatFitsIsOneTile) {
  const auto r = dory_rank(conv_facts(8, 8, 8, 3, 1, 1, 38000), 64, 8);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->whole);
}

// Dense: output rows a multiple of 8, columns even, channels a multiple of
// 4 outrank occupancy, and every admissible tile fits DORY's budget.
TEST(DoryRules, DenseConvPrefersRowsOf8EvenColumnsChannelsOf4) {
  const LayerFacts f = conv_facts(64, 32, 64, 3, 1, 1, 38000);
  const auto r = dory_rank(f, 64, 4);
  ASSERT_TRUE(r);
  ASSERT_FALSE(r->whole);
  ASSERT_FALSE(r->tiles.empty());
  const DoryTile& t = r->tiles.front();
  EXPECT_TRUE(t.out_rows % 8 == 0 || t.out_rows == f.out_h) << t.out_rows;
  EXPECT_EQ(t.out_cols % 2, 0) << t.out_cols;
  EXPECT_EQ(t.out_chs % 4, 0) << t.out_chs;
  // DORY's L1 formula with double buffers: input rows of the tile's halo.
  const long long in_rows = std::min<long long>((t.out_rows - 1) + 3, f.in_h);
  const long long in_cols = std::min<long long>((t.out_cols - 1) + 3, f.in_w);
  const long long bytes = 2 * (32 * in_rows * in_cols + 1LL * t.out_chs * t.out_rows * t.out_cols +
                               32LL * t.out_chs * 9 + 16LL * t.out_chs) +
                          16 * 9 * 32;
  EXPECT_LE(bytes, 38000);
}

TEST(DoryRules, DepthwiseTilesOnlyChannelsUpTo32x32AndNeverColumns) {
  const auto depthwise = [](int size, int c, uint32_t l1) {
    ir::Graph g = testing::make_conv_graph(size, size, c, c, 3, 1, 1);
    kernels::Conv2dParams& p = std::get<kernels::Conv2dParams>(g.ops[0].params);
    p.groups = c;
    g.ops[0].weights.resize(static_cast<std::size_t>(c) * 9);
    Target target = load_default_target();
    target.l1_budget_bytes = l1;
    return layer_facts(g, g.ops.front(), target);
  };
  const LayerFacts small = depthwise(32, 256, 38000);
  ASSERT_EQ(small.family, LayerFamily::depthwise);
  const auto rs = dory_rank(small, 64, 4);
  ASSERT_TRUE(rs && !rs->whole && !rs->tiles.empty());
  EXPECT_EQ(rs->tiles.front().out_rows, 32);
  EXPECT_EQ(rs->tiles.front().out_cols, 32);
  EXPECT_LT(rs->tiles.front().out_chs, 256);
  const LayerFacts large = depthwise(64, 64, 38000);
  const auto rl = dory_rank(large, 64, 64);
  ASSERT_TRUE(rl && !rl->whole && !rl->tiles.empty());
  for (const DoryTile& t : rl->tiles) EXPECT_EQ(t.out_cols, 64);
}

TEST(DoryRules, NoRuleForFusedConvPoolOrGroupedConv) {
  LayerFacts f = conv_facts(16, 8, 8, 3, 1, 1, 38000);
  f.family = LayerFamily::conv_maxpool;
  EXPECT_FALSE(dory_rank(f, 64, 4));
  f.family = LayerFamily::grouped;
  EXPECT_FALSE(dory_rank(f, 64, 4));
}

// Ties go to the solver's first solution: the smallest tile in search order.
TEST(DoryRules, TiesGoToTheFirstInSearchOrder) {
  LayerFacts f;
  f.family = LayerFamily::add;
  f.in_h = f.out_h = 4, f.in_w = f.out_w = 4, f.in_c = f.out_c = 1000;
  f.l1_budget_bytes = 6000;  // 6 x 1000 x h x w bytes: one pixel per tile
  const auto r = dory_rank(f, 64, 16);
  ASSERT_TRUE(r && !r->whole);
  ASSERT_EQ(r->tiles.size(), 1u);
  EXPECT_EQ(r->tiles.front().out_rows, 1);
  EXPECT_EQ(r->tiles.front().out_cols, 1);
}

// A 1-D convolution of TCN_T's kind: 11 taps, dilation d, causal padding.
LayerFacts conv1d_facts(int length, int in_c, int out_c, int d, uint32_t l1) {
  LayerFacts f;
  f.conv1d = true;
  f.in_h = f.out_h = 1, f.in_w = f.out_w = length, f.in_c = in_c, f.out_c = out_c;
  f.k_w = 11, f.dilation_w = d, f.pad_left = 10 * d;
  f.requant = true;
  f.l1_budget_bytes = l1;
  return f;
}

TEST(DoryRules, OneDimensionalConvFitsWholeOrTilesTimeAndChannels) {
  const auto small = dory_rank(conv1d_facts(140, 11, 11, 2, 38000), 64, 4);
  ASSERT_TRUE(small);
  EXPECT_TRUE(small->whole);
  const LayerFacts f = conv1d_facts(1024, 64, 64, 2, 38000);
  const auto r = dory_rank(f, 64, 4);
  ASSERT_TRUE(r);
  ASSERT_FALSE(r->whole);
  ASSERT_FALSE(r->tiles.empty());
  const DoryTile& t = r->tiles.front();
  EXPECT_EQ(t.out_rows, 1);
  EXPECT_TRUE(t.out_cols % 16 == 0 || t.out_cols == f.out_w) << t.out_cols;
  EXPECT_EQ(t.out_chs % 4, 0) << t.out_chs;
  // DORY's budget (bits): double-buffered input window, output, weights;
  // im2col and BN once.
  const long long in_cols = std::min<long long>(t.out_cols + 10 * 2, f.in_w);
  const long long bits =
      2 * 8 * (64 * in_cols + 1LL * t.out_chs * t.out_cols + 64LL * t.out_chs * 11) +
      2 * 8 * 8 * 11 * 64 + 64 * 64 * 2 + 640;
  EXPECT_LE(bits, 38000 * 8);
}

// `policy`'s plan of `g`; `l1_budget_bytes`, when given, replaces the
// policy's budget (as --l1-budget does).
Compilation compiled(const ir::Graph& g, Target target, TilerPolicy policy,
                     std::optional<uint32_t> l1_budget_bytes = std::nullopt) {
  apply_policy_settings(policy, target);
  if (l1_budget_bytes) set_l1_budget(target, *l1_budget_bytes);
  Compilation c;
  c.graph = &g;
  c.target = &target;
  c.tiler = policy;
  run_backend_passes(c);
  c.target = nullptr;  // `target` is gone
  return c;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// A plan of DORY's policy: valid, every weight segment in L3, depthwise
// layers single-buffered and the others double-buffered, dense convolutions
// with all input channels in every tile.
void expect_dory_plan(const ir::Graph& g, const Compilation& c, TilerPolicy policy,
                      uint32_t budget) {
  const std::vector<uint8_t>& bytes = c.plan_bytes;
  const LoadedPlan plan = load_plan_bytes(bytes, g.name);
  const auto problems = testing::validate_plan(*plan.plan());
  EXPECT_TRUE(problems.empty()) << g.name << " budget " << budget << "\n" << join(problems);
  ASSERT_TRUE(plan->tiler());
  EXPECT_EQ(plan->tiler()->str(), tiler_policy_name(policy));
  EXPECT_LE(plan->l1_peak_bytes(), budget);
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const ir::Op& op = g.ops[i];
    const fb::Node* node = plan->nodes()->Get(static_cast<flatbuffers::uoffset_t>(i));
    if (node->segment()) {
      EXPECT_EQ(node->segment()->level(), fb::MemLevel::l3) << op.name;
    }
    if (op.type != ir::OpType::conv2d) continue;
    const kernels::Conv2dParams& p = op.conv();
    if (c.tilings[i].policy_fallback) continue;  // wren's largest-occupancy candidate
    const bool depthwise = p.groups > 1 && p.groups == p.in_c && p.out_c == p.in_c;
    const bool overlapped = policy == TilerPolicy::dory && !depthwise;
    EXPECT_EQ(node->double_buffered(), overlapped) << op.name;
    if (p.groups == 1) {
      for (const fb::Tile* t : *node->tiles()) EXPECT_EQ(t->in_chs(), p.in_c) << op.name;
    }
  }
}

// TCN_T under DORY's policy: its dilated convolutions on the 1-D kernel, a
// valid plan, also when a small L1 forces tiles of the time axis.
TEST(DoryPolicy, OneDimensionalNetworkRunsTheColumnSplitKernel) {
  const ir::Graph g = frontend::import_onnx(find_data("models/dory-suite/TCN_T/TCN.onnx")).graph;
  for (const uint32_t budget : {38000u, 4000u}) {
    const Compilation c = compiled(g, load_default_target(), TilerPolicy::dory, budget);
    expect_dory_plan(g, c, TilerPolicy::dory, budget);
    int conv1d = 0, tiled = 0;
    for (std::size_t i = 0; i < g.ops.size(); ++i) {
      if (g.ops[i].type != ir::OpType::conv2d || g.ops[i].conv().k_w == 1) continue;
      EXPECT_EQ(c.tilings[i].kernel, kernels::KernelId::conv1d_im2col_wo) << g.ops[i].name;
      ++conv1d;
      tiled += c.tilings[i].tiles.size() > 1 ? 1 : 0;
    }
    EXPECT_EQ(conv1d, 7);
    if (budget < 38000) {
      EXPECT_GT(tiled, 0);
    }
  }
}

// DORY's layer template runs its layer 0 on pulp_nn_conv_Ho_parallel even
// when it is 1x1 (the eegnets of dory_examples); later 1x1 layers run the
// pointwise kernel.
TEST(DoryPolicy, FirstLayerRunsTheIm2colKernelEvenWhenPointwise) {
  const ir::Graph first = testing::make_conv_graph(1, 64, 16, 8, 1, 1, 0);
  Target dory_target = load_default_target();
  apply_policy_settings(TilerPolicy::dory, dory_target);
  const Compilation c1 = compiled(first, dory_target, TilerPolicy::dory);
  expect_dory_plan(first, c1, TilerPolicy::dory, dory_target.l1_budget_bytes);
  EXPECT_EQ(c1.tilings.front().kernel, kernels::KernelId::conv2d_im2col_ho);
  const ir::Graph g = testing::make_depthwise_separable_graph(16);
  const Compilation c2 = compiled(g, load_default_target(), TilerPolicy::dory);
  int pointwise = 0;
  for (std::size_t i = 1; i < g.ops.size(); ++i) {
    if (g.ops[i].type != ir::OpType::conv2d || g.ops[i].conv().k_h != 1) continue;
    EXPECT_EQ(c2.tilings[i].kernel, kernels::KernelId::conv2d_pointwise_howo) << g.ops[i].name;
    ++pointwise;
  }
  EXPECT_EQ(pointwise, 2);
}

TEST(DoryPolicy, DronetAndSeparablePlansAreValidAtEveryBudget) {
  int fallbacks = 0, layers = 0;
  for (const ir::Graph& g :
       {testing::make_dronet_graph(), testing::make_depthwise_separable_graph(64),
        testing::make_depthwise_separable_graph(24)}) {
    for (const uint32_t budget : {38000u, 20000u, 13000u}) {
      const Compilation c = compiled(g, load_default_target(), TilerPolicy::dory, budget);
      expect_dory_plan(g, c, TilerPolicy::dory, budget);
      for (const LayerTiling& t : c.tilings) fallbacks += t.policy_fallback ? 1 : 0;
      layers += static_cast<int>(c.tilings.size());
    }
  }
  // DORY's own rules tile nearly every layer; the fallback is the exception.
  EXPECT_LT(fallbacks * 10, layers) << fallbacks << " of " << layers;
}

TEST(DoryPolicy, BlockingVariantOnlyChangesTheSchedule) {
  const ir::Graph g = testing::make_depthwise_separable_graph(64);
  const Compilation a = compiled(g, load_default_target(), TilerPolicy::dory);
  const Compilation b = compiled(g, load_default_target(), TilerPolicy::dory_blocking);
  expect_dory_plan(g, b, TilerPolicy::dory_blocking, 38000);
  ASSERT_EQ(a.tilings.size(), b.tilings.size());
  for (std::size_t i = 0; i < a.tilings.size(); ++i) {
    EXPECT_EQ(a.tilings[i].shape.out_rows, b.tilings[i].shape.out_rows);
    EXPECT_EQ(a.tilings[i].shape.out_chs, b.tilings[i].shape.out_chs);
    EXPECT_GE(b.tilings[i].total_cycles, a.tilings[i].total_cycles);
  }
}

// DORY's settings: 38000 B of L1 for tiles with DORY's stacks; L2 unchanged.
TEST(DoryPolicy, SettingsAreDorysAndAnExplicitBudgetWins) {
  Target t = load_default_target();
  apply_policy_settings(TilerPolicy::dory, t);
  EXPECT_EQ(t.l1_budget_bytes, 38000u);
  EXPECT_EQ(t.l1_stack_core0_bytes, 4096u);
  EXPECT_EQ(t.l1_stack_other_bytes, 3072u);
  EXPECT_EQ(t.l2_reserved_bytes, load_default_target().l2_reserved_bytes);
  set_l1_budget(t, 12000);
  EXPECT_EQ(t.l1_budget_bytes, 12000u);
  Target w = load_default_target();
  const Target before = w;
  apply_policy_settings(TilerPolicy::wren, w);
  EXPECT_EQ(w.l1_budget_bytes, before.l1_budget_bytes);
  EXPECT_EQ(w.l2_reserved_bytes, before.l2_reserved_bytes);
}

TEST(DoryPolicy, RandomNetsAreValidOrDoNotFit) {
  int valid = 0;
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    for (const ir::Graph& g : {exec_test::RandomNetBuilder(seed).build(),
                               exec_test::RandomNetBuilder(seed).build_first_layer()}) {
      for (const uint32_t budget : {38000u, 3000u}) {
        Target target = load_default_target();
        apply_policy_settings(TilerPolicy::dory, target);
        set_l1_budget(target, budget);
        Compilation c;
        c.graph = &g;
        c.target = &target;
        c.tiler = TilerPolicy::dory;
        try {
          run_backend_passes(c);
        } catch (const Error& e) {
          EXPECT_EQ(e.code(), ErrorCode::does_not_fit) << g.name << " seed " << seed << e.what();
          continue;
        }
        expect_dory_plan(g, c, TilerPolicy::dory, budget);
        ++valid;
      }
    }
  }
  EXPECT_GT(valid, 16);
}

TEST(DoryPolicy, NamesRoundTripAndTheReportSaysWhichPolicy) {
  for (const std::string_view name : tiler_policy_names()) {
    const auto p = tiler_policy_from_name(name);
    ASSERT_TRUE(p) << name;
    EXPECT_EQ(tiler_policy_name(*p), name);
  }
  EXPECT_FALSE(tiler_policy_from_name("DORY"));
  const std::unique_ptr<TilingPolicy> dory = make_tiling_policy(TilerPolicy::dory);
  EXPECT_NE(dynamic_cast<const DoryPolicy*>(dory.get()), nullptr);
  const ir::Graph g = testing::make_dronet_graph();
  for (const TilerPolicy policy : {TilerPolicy::wren, TilerPolicy::dory}) {
    const Compilation c = compiled(g, load_default_target(), policy);
    const LoadedPlan plan = load_plan_bytes(c.plan_bytes, g.name);
    const Report r = make_report(*plan.plan());
    EXPECT_EQ(r.tiler, tiler_policy_name(policy));
    const auto j = nlohmann::json::parse(format_report_json(r));
    EXPECT_EQ(j["tiler"], std::string(tiler_policy_name(policy)));
    EXPECT_EQ(j["total"]["cycles"].get<uint64_t>(), plan->total_cycles());
    EXPECT_NE(format_report_table(r).find(fmt::format("tiler '{}'", tiler_policy_name(policy))),
              std::string::npos);
  }
}

}  // namespace
}  // namespace wren::backend::tiling
