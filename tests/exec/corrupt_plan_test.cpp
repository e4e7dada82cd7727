// Damaged plans never crash the executor: truncation, bit flips, a wrong
// identifier or version, and offsets or ids pointing outside their arenas
// are each one Error(invalid_plan) (or, for bit flips the verifier cannot
// see, a plan that still binds and runs inside its arenas).
#include <gtest/gtest.h>

#include <cstring>

#include "damaged_plan.h"
#include "exec_support.h"
#include "expect_error.h"
#include "random_net.h"
#include "wren/base/error.h"

namespace wren::exec_test {
namespace {

using runtime::ExecMode;
using runtime::ExecOptions;

std::vector<uint8_t> small_plan() {
  const ir::Graph g = RandomNetBuilder(12345).build();
  return compile(g, 4000);
}

// One linear layer of over 1000 features at 600 B of L1: input-feature tiles.
std::vector<uint8_t> k_tiled_linear_plan() {
  for (uint32_t seed = 1;; ++seed) {
    const ir::Graph g = RandomNetBuilder(seed).build_linear_stack();
    if (g.ops.size() == 1 && g.ops[0].linear().in_features >= 1000) return compile(g, 600);
  }
}

TEST(CorruptPlans, TheUndamagedPlanRuns) {
  EXPECT_FALSE(try_run(small_plan(), ExecMode::emulate).has_value());
  EXPECT_FALSE(try_run(small_plan(), ExecMode::fast).has_value());
}

TEST(CorruptPlans, EveryTruncationIsInvalidPlan) {
  const std::vector<uint8_t> plan = small_plan();
  const std::size_t step = std::max<std::size_t>(1, plan.size() / 300);
  for (std::size_t n = 0; n < plan.size(); n += step) {
    const std::vector<uint8_t> cut(plan.begin(), plan.begin() + static_cast<std::ptrdiff_t>(n));
    const auto code = try_run(cut, ExecMode::emulate);
    ASSERT_TRUE(code.has_value()) << "truncated to " << n << " bytes ran";
    EXPECT_EQ(*code, ErrorCode::invalid_plan) << n;
  }
}

TEST(CorruptPlans, BitFlipsNeverCrash) {
  const std::vector<uint8_t> plan = small_plan();
  std::mt19937 rng(99);
  int rejected = 0;
  constexpr int kFlips = 300;
  for (int i = 0; i < kFlips; ++i) {
    std::vector<uint8_t> damaged = plan;
    const std::size_t at = rng() % damaged.size();
    damaged[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
    const ExecMode mode = i % 2 == 0 ? ExecMode::emulate : ExecMode::fast;
    std::string message;
    // Checked mode on a tenth of them: its guard zones cost time per tile.
    const auto code = try_run(damaged, mode, &message, i % 10 == 0);
    if (code) {
      // Values the verifier cannot judge (a weight, a requant constant) may
      // still produce a plan that runs; anything else is a plan error.
      EXPECT_TRUE(*code == ErrorCode::invalid_plan || *code == ErrorCode::invalid_config)
          << message;
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
}

TEST(CorruptPlans, WrongIdentifierIsInvalidPlan) {
  std::vector<uint8_t> plan = small_plan();
  // After the size prefix and the root offset.
  std::memcpy(plan.data() + 8, "XXXX", 4);
  expect_invalid_plan(plan, "file identifier");
}

TEST(CorruptPlans, WrongVersionIsInvalidPlan) {
  expect_invalid_plan(
      edited(small_plan(), [](fb::PlanT& p) { p.schema_version = kPlanSchemaVersion + 1; }),
      "schema version");
}

TEST(CorruptPlans, TensorOutsideL2) {
  expect_invalid_plan(
      edited(small_plan(), [](fb::PlanT& p) { p.tensors[0]->offset = p.target->l2_bytes - 4; }),
      "outside L2");
}

TEST(CorruptPlans, TileBufferOutsideL1) {
  expect_invalid_plan(
      edited(small_plan(),
             [](fb::PlanT& p) { p.nodes[0]->tiles[0]->buffers[0]->offset = p.target->l1_bytes; }),
      "outside L1");
}

TEST(CorruptPlans, TileBufferTooSmall) {
  expect_invalid_plan(
      edited(small_plan(), [](fb::PlanT& p) { p.nodes[0]->tiles[0]->buffers[0]->bytes = 1; }),
      "the params need");
}

TEST(CorruptPlans, DmaOutsideArena) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               auto& t = p.nodes[0]->tiles[0]->dma_in[0];
                               t = fb::DmaTransfer(t.src_level(), p.target->l2_bytes - 1,
                                                   t.dst_level(), t.dst_offset(), t.inner_bytes(),
                                                   t.count_1(), t.src_stride_1(), t.dst_stride_1(),
                                                   t.count_2(), t.src_stride_2(), t.dst_stride_2());
                             }),
                      "dma_in[0]");
}

TEST(CorruptPlans, DmaWrongDirection) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               auto& t = p.nodes[0]->tiles[0]->dma_out[0];
                               t = fb::DmaTransfer(t.dst_level(), t.dst_offset(), t.src_level(),
                                                   t.src_offset(), t.inner_bytes(), t.count_1(),
                                                   t.dst_stride_1(), t.src_stride_1(), t.count_2(),
                                                   t.dst_stride_2(), t.src_stride_2());
                             }),
                      "expected L1 -> L2");
}

TEST(CorruptPlans, UnknownKernelId) {
  expect_invalid_plan(edited(small_plan(), [](fb::PlanT& p) { p.nodes[0]->kernel = 200; }),
                      "kernel table");
}

TEST(CorruptPlans, KernelOfAnotherOp) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               p.nodes[0]->kernel =
                                   static_cast<uint8_t>(p.nodes[0]->op == fb::OpType::maxpool
                                                            ? kernels::KernelId::add_howo
                                                            : kernels::KernelId::maxpool_ho);
                             }),
                      "does not run this op");
}

TEST(CorruptPlans, SegmentOutsideWeightsBlob) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               for (auto& n : p.nodes) {
                                 if (n->segment) {
                                   n->segment->blob_offset =
                                       static_cast<uint32_t>(p.weights.size());
                                   return;
                                 }
                               }
                             }),
                      "weights blob");
}

TEST(CorruptPlans, TensorIdOutOfRange) {
  expect_invalid_plan(edited(small_plan(), [](fb::PlanT& p) { p.nodes[0]->output = 1000; }),
                      "out of range");
}

TEST(CorruptPlans, ChannelScalesMustMatchTheChannelsAndBePositive) {
  const auto set_scales = [](std::vector<double> scales) {
    return [scales](fb::PlanT& p) {
      p.tensors[static_cast<std::size_t>(p.outputs[0])]->channel_scales = scales;
    };
  };
  const auto channels = [](const std::vector<uint8_t>& bytes) {
    auto plan = load_plan_bytes(bytes, "p").unpack();
    return static_cast<std::size_t>(plan->tensors[static_cast<std::size_t>(plan->outputs[0])]->c);
  };
  const std::vector<uint8_t> plan = small_plan();
  const std::size_t c = channels(plan);
  ASSERT_GE(c, 2u);
  EXPECT_FALSE(try_run(edited(plan, set_scales(std::vector<double>(c, 0.5))), ExecMode::fast))
      << "one positive scale per channel binds";
  expect_invalid_plan(edited(plan, set_scales(std::vector<double>(c + 1, 0.5))),
                      "channel scales for");
  std::vector<double> zero(c, 0.5);
  zero[1] = 0.0;
  expect_invalid_plan(edited(plan, set_scales(zero)), "is not a positive number");
}

TEST(CorruptPlans, TensorCopiesMustDivideTheChannels) {
  const std::vector<uint8_t> plan = small_plan();
  for (int copies : {0, -1, 1000}) {
    expect_invalid_plan(edited(plan,
                               [copies](fb::PlanT& p) {
                                 p.tensors[static_cast<std::size_t>(p.outputs[0])]->copies = copies;
                               }),
                        "copies do not divide");
  }
}

TEST(CorruptPlans, FusedConvPoolTilesMustMatchTheirNode) {
  std::vector<uint8_t> plan;
  for (uint32_t seed = 1; plan.empty(); ++seed) {
    // A first layer with copies, tiled.
    const ir::Graph g = RandomNetBuilder(seed).build_first_layer();
    if (g.ops[0].type != ir::OpType::conv2d_maxpool || g.ops[0].conv_pool().copies < 2) continue;
    std::vector<uint8_t> bytes = compile(g, 3000);
    if (load_plan_bytes(bytes, "p").unpack()->nodes[0]->tiles.size() > 1) plan = std::move(bytes);
  }
  ASSERT_FALSE(try_run(plan, ExecMode::emulate).has_value());
  const auto tile_params = [](auto edit) {
    return [edit](fb::PlanT& p) { edit(*p.nodes[0]->tiles[1]->params.AsConv2dMaxpoolParams()); };
  };
  expect_invalid_plan(edited(plan, tile_params([](fb::Conv2dMaxpoolParamsT& f) { ++f.copies; })),
                      "conv2d_maxpool pool input");
  expect_invalid_plan(edited(plan, tile_params([](fb::Conv2dMaxpoolParamsT& f) {
                               ++f.copies;
                               f.pool->c = f.conv->out_c * f.copies;
                             })),
                      "copies differ from the node's");
  expect_invalid_plan(
      edited(plan, tile_params([](fb::Conv2dMaxpoolParamsT& f) { f.pool.reset(); })), "tile 1");
}

TEST(CorruptPlans, LinearInputFeatureTilesMustFitTheirNode) {
  const std::vector<uint8_t> plan = k_tiled_linear_plan();
  const auto unpacked = load_plan_bytes(plan, "p").unpack();
  ASSERT_FALSE(unpacked->nodes[0]->tiles[0]->in_ch_last);
  ASSERT_FALSE(try_run(plan, ExecMode::emulate).has_value());
  const auto first_tile = [](auto edit) {
    return [edit](fb::PlanT& p) { edit(*p.nodes[0]->tiles[0]); };
  };
  expect_invalid_plan(edited(plan, first_tile([](fb::TileT& t) {
                               t.params.AsLinearParams()->in_features = 100000;
                             })),
                      "features outside the node's");
  expect_invalid_plan(edited(plan, first_tile([](fb::TileT& t) {
                               t.params.AsLinearParams()->out_type = fb::DType::u8;
                             })),
                      "i32 for partial sums");
  expect_invalid_plan(edited(plan, first_tile([](fb::TileT& t) {
                               std::erase_if(t.buffers, [](const auto& b) {
                                 return b->kind == fb::BufferKind::psum;
                               });
                             })),
                      "no psum buffer");
}

TEST(CorruptPlans, InputFeatureChainsMustBeConsecutiveInOrderAndComplete) {
  const std::vector<uint8_t> plan = k_tiled_linear_plan();
  const auto unpacked = load_plan_bytes(plan, "p").unpack();
  ASSERT_GE(unpacked->nodes[0]->tiles.size(), 3u);
  ASSERT_FALSE(unpacked->nodes[0]->tiles[1]->in_ch_first);
  ASSERT_FALSE(unpacked->nodes[0]->tiles[1]->in_ch_last);
  const auto tiles = [](auto edit) { return [edit](fb::PlanT& p) { edit(p.nodes[0]->tiles); }; };
  expect_invalid_plan(edited(plan, tiles([](auto& t) { t.erase(t.begin() + 1); })),
                      "expected to start at");
  expect_invalid_plan(edited(plan, tiles([](auto& t) { t.erase(t.begin()); })),
                      "continues an input-channel chain that no tile started");
  expect_invalid_plan(edited(plan, tiles([](auto& t) { t[1]->in_ch_first = true; })),
                      "starts an input-channel chain before the last one ended");
  expect_invalid_plan(edited(plan, tiles([](auto& t) { t[1]->out_ch_begin += 1; })),
                      "output region differs from its input-channel chain's");
  expect_invalid_plan(edited(plan, tiles([](auto& t) { t[1]->in_chs += 4; })), "input channels");
}

TEST(CorruptPlans, HugeTargetArenaIsRefused) {
  expect_invalid_plan(edited(small_plan(), [](fb::PlanT& p) { p.target->l3_bytes = 0xFFFFFFFFu; }),
                      "l3_bytes");
}

// The plan's own contract (plan.fbs), not only the arenas: tiles inside its
// L1 budget, data outside L2's reserved part, the cores it was sized for.
TEST(CorruptPlans, TilesBeyondThePlansL1Budget) {
  // The case: a plan claiming a 1000-byte budget with larger tiles.
  expect_invalid_plan(edited(small_plan(), [](fb::PlanT& p) { p.target->l1_budget_bytes = 1000; }),
                      "outside L1's tile budget (1000 of 64000 bytes)");
}

TEST(CorruptPlans, L1BudgetMustBeInsideL1) {
  for (uint32_t budget : {0u, 64001u}) {
    expect_invalid_plan(
        edited(small_plan(), [budget](fb::PlanT& p) { p.target->l1_budget_bytes = budget; }),
        fmt::format("target.l1_budget_bytes is {}, expected 1..target.l1_bytes (64000)", budget));
  }
}

// The end of the highest tensor in L2.
uint32_t tensors_end(const fb::PlanT& p) {
  uint32_t end = 0;
  for (const auto& t : p.tensors) end = std::max(end, t->offset + t->bytes);
  return end;
}

TEST(CorruptPlans, TensorInL2sReservedPart) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               p.target->l2_reserved_bytes =
                                   p.target->l2_bytes - tensors_end(p) + 4;
                             }),
                      "outside L2's data area");
}

TEST(CorruptPlans, SegmentInL2sReservedPart) {
  expect_invalid_plan(
      edited(small_plan(),
             [](fb::PlanT& p) {
               const uint32_t data = p.target->l2_bytes - p.target->l2_reserved_bytes;
               for (auto& n : p.nodes) {
                 if (n->segment && n->segment->level == fb::MemLevel::l2 && n->segment->bytes > 8) {
                   n->segment->exec_l2_offset = data - 8;
                   n->segment->level_offset = data - 8;
                   return;
                 }
               }
             }),
      "bytes outside L2's data area");
}

TEST(CorruptPlans, DmaIntoL2sReservedPart) {
  const std::vector<uint8_t> plan = small_plan();
  ASSERT_GT(load_plan_bytes(plan, "p").plan()->target()->l2_reserved_bytes(), 64u);
  expect_invalid_plan(edited(plan,
                             [](fb::PlanT& p) {
                               const uint32_t data =
                                   p.target->l2_bytes - p.target->l2_reserved_bytes;
                               auto& t = p.nodes[0]->tiles[0]->dma_out[0];
                               t = fb::DmaTransfer(t.src_level(), t.src_offset(), t.dst_level(),
                                                   data, 1, 1, t.src_stride_1(), t.dst_stride_1(),
                                                   1, t.src_stride_2(), t.dst_stride_2());
                             }),
                      "dma_out[0]: L2 bytes [");
}

TEST(CorruptPlans, L2ReservedMustLeaveADataArea) {
  expect_invalid_plan(
      edited(small_plan(), [](fb::PlanT& p) { p.target->l2_reserved_bytes = p.target->l2_bytes; }),
      "target.l2_reserved_bytes is 524288, expected less than target.l2_bytes (524288)");
}

TEST(CorruptPlans, TargetCoresMustBeOneToEight) {
  for (int cores : {0, -1, 9}) {
    expect_invalid_plan(edited(small_plan(), [cores](fb::PlanT& p) { p.target->cores = cores; }),
                        fmt::format("target.cores is {}, expected 1..8", cores));
  }
}

TEST(CorruptPlans, Im2colMustHoldEveryTargetCore) {
  // A first layer that is a convolution with im2col scratch.
  std::vector<uint8_t> plan;
  for (uint32_t seed = 1; plan.empty() && seed < 200; ++seed) {
    const ir::Graph g = RandomNetBuilder(seed).build();
    std::vector<uint8_t> bytes = compile(g, 4000);
    const auto unpacked = load_plan_bytes(bytes, "p").unpack();
    for (const auto& b : unpacked->nodes[0]->tiles[0]->buffers)
      if (b->kind == fb::BufferKind::im2col && b->bytes_per_core > 0) plan = bytes;
  }
  ASSERT_FALSE(plan.empty());
  // Room for the 2 cores try_run() emulates, not for the plan's 8.
  expect_invalid_plan(edited(plan,
                             [](fb::PlanT& p) {
                               for (auto& b : p.nodes[0]->tiles[0]->buffers)
                                 if (b->kind == fb::BufferKind::im2col)
                                   b->bytes = 2 * b->bytes_per_core;
                             }),
                      "holds fewer than the target's 8 cores");
}

TEST(CorruptPlans, MoreCoresThanThePlansAreAConfigError) {
  const std::vector<uint8_t> plan = edited(small_plan(), [](fb::PlanT& p) { p.target->cores = 1; });
  EXPECT_FALSE(try_run(plan, ExecMode::fast).has_value()) << "fast mode forks no cluster";
  test::expect_error(
      [&] {
        runtime::Executor ex(load_plan_bytes(plan, "p"),
                             ExecOptions{.mode = ExecMode::emulate, .cores = 2});
      },
      ErrorCode::invalid_config, "2 cores requested, the plan was compiled for 1..1");
}

TEST(CorruptPlans, InvalidTileParams) {
  expect_invalid_plan(edited(small_plan(),
                             [](fb::PlanT& p) {
                               auto& tp = p.nodes[0]->tiles[0]->params;
                               if (auto* c = tp.AsConv2dParams()) c->out_h = 100000;
                               if (auto* q = tp.AsPool2dParams()) q->out_h = 100000;
                               if (auto* a = tp.AsAddParams()) a->c = -1;
                               if (auto* l = tp.AsLinearParams()) l->in_features = -1;
                             }),
                      "tile 0");
}

}  // namespace
}  // namespace wren::exec_test
