// The kernel call table both executors run: one entry per tile (emulate) or
// per layer (fast; two for a fused conv + pool on the host convolution),
// each naming its kernel, its params and operands that stay inside the
// plan's buffers. That the entries compute the reference's bits is what the
// golden and random-network suites check in both modes.
#include "wren/runtime/kernel_table.h"

#include <gtest/gtest.h>

#include "exec_support.h"
#include "random_net.h"
#include "wren/base/error.h"

namespace wren::exec_test {
namespace {

using runtime::KernelCall;
using runtime::Operand;
using runtime::OperandRef;
using runtime::Space;

// At `budget`, raised until every layer fits.
std::vector<uint8_t> compile_fitting(const ir::Graph& g, uint32_t budget) {
  for (;;) {
    try {
      return compile(g, budget);
    } catch (const Error& e) {
      if (e.code() != ErrorCode::does_not_fit || budget >= 64000) throw;
      budget = std::min<uint32_t>(64000, budget * 2);
    }
  }
}

bool inside(const OperandRef& r, uint64_t begin, uint64_t bytes) {
  return r.offset >= begin && uint64_t{r.offset} + r.bytes <= begin + bytes;
}

TEST(KernelTable, EmulateHasOneEntryPerTileInsideItsBuffers) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE(seed);
    runtime::Executor ex = make_executor(compile_fitting(RandomNetBuilder(seed).build(), 3000),
                                         runtime::ExecOptions{.cores = 2});
    const runtime::BoundPlan& plan = ex.plan();
    const runtime::KernelTable t = runtime::tile_kernel_table(plan);
    ASSERT_EQ(t.node_begin.size(), plan.nodes.size() + 1);
    for (std::size_t ni = 0; ni < plan.nodes.size(); ++ni) {
      const runtime::BoundNode& node = plan.nodes[ni];
      ASSERT_EQ(t.node(ni).size(), node.tiles.size());
      for (std::size_t ti = 0; ti < node.tiles.size(); ++ti) {
        const KernelCall& c = t.node(ni)[ti];
        EXPECT_EQ(c.id, node.kernel);
        EXPECT_EQ(c.name, kernels::kernel_name(node.kernel));
        EXPECT_EQ(c.fn, kernels::kernel_fn(node.kernel));
        EXPECT_EQ(c.params, &node.tiles[ti].params);
        EXPECT_EQ(c.work_ops, runtime::kernel_work_ops(node.tiles[ti].params));
        EXPECT_TRUE(c.operand(Operand::in).present());
        EXPECT_TRUE(c.operand(Operand::out).present());
        for (int o = 0; o < runtime::kNumOperands; ++o) {
          const OperandRef& r = c.operands[static_cast<std::size_t>(o)];
          if (!r.present()) continue;
          EXPECT_EQ(r.space, Space::l1);
          EXPECT_TRUE(inside(r, 0, plan.l1_budget_bytes))
              << runtime::operand_name(static_cast<Operand>(o));
        }
        const OperandRef& scratch = c.operand(Operand::scratch);
        if (scratch.present()) {
          EXPECT_LE(uint64_t{c.scratch_per_core} * plan.target_cores, scratch.bytes);
        }
      }
    }
  }
}

TEST(KernelTable, FastHasOneEntryPerLayerOnL2AndTheBlob) {
  int fused_on_host = 0;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE(seed);
    for (const ir::Graph& g :
         {RandomNetBuilder(seed).build(), RandomNetBuilder(seed).build_first_layer()}) {
      runtime::Executor ex = make_executor(compile_fitting(g, 3000), runtime::ExecOptions{});
      const runtime::BoundPlan& plan = ex.plan();
      const runtime::LayerKernels k = runtime::layer_kernel_table(plan, kernels::Isa::portable, 3);
      ASSERT_EQ(k.table.node_begin.size(), plan.nodes.size() + 1);
      for (std::size_t ni = 0; ni < plan.nodes.size(); ++ni) {
        const runtime::BoundNode& node = plan.nodes[ni];
        const auto calls = k.table.node(ni);
        ASSERT_GE(calls.size(), 1u);
        ASSERT_LE(calls.size(), node.op == kernels::OpKind::conv2d_maxpool ? 2u : 1u);
        if (calls.size() == 2) {
          ++fused_on_host;
          EXPECT_EQ(calls[0].name, "host_conv2d");
          EXPECT_EQ(calls[1].name, "conv2d_maxpool_from_acc_ho");
          // The int32 map: written by the first, read by the second.
          EXPECT_EQ(calls[0].operand(Operand::out).space, Space::host);
          EXPECT_EQ(calls[0].operand(Operand::out).offset, calls[1].operand(Operand::in).offset);
        }
        for (const KernelCall& c : calls) {
          EXPECT_EQ(c.id, node.kernel);
          EXPECT_EQ(c.params, &node.params);
          EXPECT_NE(c.fn, nullptr);
          EXPECT_EQ(c.prepared != nullptr, c.name == "host_conv2d");
          for (int o = 0; o < runtime::kNumOperands; ++o) {
            const OperandRef& r = c.operands[static_cast<std::size_t>(o)];
            const auto op = static_cast<Operand>(o);
            if (!r.present()) continue;
            if (r.space == Space::l2) {
              EXPECT_TRUE(inside(r, 0, plan.l2_data_bytes));
            }
            if (r.space == Space::weights) {
              EXPECT_FALSE(runtime::operand_is_written(op)) << runtime::operand_name(op);
              EXPECT_TRUE(inside(r, 0, plan.weights.size()));
            }
            if (r.space == Space::host) {
              EXPECT_TRUE(inside(r, 0, k.host_bytes));
            }
          }
        }
      }
    }
  }
  EXPECT_GT(fused_on_host, 0) << "fused first layers on the host convolution";
}

}  // namespace
}  // namespace wren::exec_test
