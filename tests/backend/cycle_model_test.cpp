#include "wren/backend/cycle_model.h"

#include <gtest/gtest.h>

#include <vector>

#include "wren/kernels/select.h"

namespace wren::backend {
namespace {

using kernels::KernelId;

TEST(CycleModel, TransferCostIsSetupRowsAndBandwidth) {
  const DmaCost cost{8.0, 10.0, 2.0};
  Transfer flat;
  flat.inner_bytes = 800;
  EXPECT_DOUBLE_EQ(transfer_cycles(cost, flat), 10 + 800 / 8.0);
  Transfer rows;
  rows.inner_bytes = 100;
  rows.count_1 = 4;
  EXPECT_DOUBLE_EQ(transfer_cycles(cost, rows), 10 + 3 * 2 + 400 / 8.0);
  Transfer cube = rows;
  cube.count_2 = 3;
  EXPECT_DOUBLE_EQ(transfer_cycles(cost, cube), 10 + 11 * 2 + 1200 / 8.0);
}

// network.c's commands: one 2-D command per outer step when L1 is dense,
// one 1-D command per row when it is not or when the L2 stride exceeds the
// engine's 15-bit 2-D field.
TEST(CycleModel, TransferCommandsAreTheEmittedEngineCommands) {
  Transfer flat;
  flat.inner_bytes = 800;
  EXPECT_EQ(transfer_commands(flat), 1u);
  Transfer slices;  // 16 of 64 channels of 25 rows x 5 pixels into dense L1
  slices.src_level = MemLevel::l2, slices.dst_level = MemLevel::l1;
  slices.inner_bytes = 16;
  slices.count_1 = 5, slices.src_stride_1 = 64, slices.dst_stride_1 = 16;
  slices.count_2 = 25, slices.src_stride_2 = 1600, slices.dst_stride_2 = 80;
  EXPECT_EQ(transfer_commands(slices), 25u);
  Transfer wide = slices;
  wide.src_stride_1 = 0x8000;
  EXPECT_EQ(transfer_commands(wide), 125u);
  Transfer scattered = slices;  // out of L1 into rows L1 does not hold densely
  scattered.src_level = MemLevel::l1, scattered.dst_level = MemLevel::l2;
  scattered.src_stride_1 = 32, scattered.dst_stride_1 = 64;
  EXPECT_EQ(transfer_commands(scattered), 125u);
  Transfer empty = slices;
  empty.inner_bytes = 0;
  EXPECT_EQ(transfer_commands(empty), 0u);
  DmaCost cost{8.0, 10.0, 2.0};
  cost.command_cycles = 250;
  EXPECT_DOUBLE_EQ(transfer_issue_cycles(cost, slices), 25 * 250.0);
}

TEST(CycleModel, CommandIssueIsSerialWithCompute) {
  TileTime t{100, 30, 20};
  t.issue = 7;
  const std::vector<TileTime> tiles(3, t);
  EXPECT_DOUBLE_EQ(pipeline_cycles(tiles), 30 + 3 * (100 + 7) + 20);
  EXPECT_DOUBLE_EQ(serial_cycles(tiles), 3 * (100 + 30 + 20 + 7));
}

TEST(CycleModel, PipelineOverlapsTransfersWithCompute) {
  // Compute-bound: only the first load and the last store are exposed.
  const std::vector<TileTime> compute_bound(3, TileTime{100, 30, 20});
  EXPECT_DOUBLE_EQ(pipeline_cycles(compute_bound), 30 + 3 * 100 + 20);
  // DMA-bound: the engine serialises the next load and the previous store.
  const std::vector<TileTime> dma_bound(2, TileTime{10, 50, 40});
  EXPECT_DOUBLE_EQ(pipeline_cycles(dma_bound), 50 + 50 + 40 + 40);
  const std::vector<TileTime> single{{100, 30, 20}};
  EXPECT_DOUBLE_EQ(pipeline_cycles(single), 150);
  EXPECT_DOUBLE_EQ(pipeline_cycles({}), 0);
}

TEST(CycleModel, NetworkOverlapsL3PrefetchWithThePreviousNode) {
  const std::vector<double> nodes{100, 200};
  const std::vector<double> l3{50, 300};
  EXPECT_DOUBLE_EQ(network_cycles(nodes, l3), 50 + 300 + 200);
  const std::vector<double> none{0, 0};
  EXPECT_DOUBLE_EQ(network_cycles(nodes, none), 300);
}

Target test_target() {
  Target t = load_default_target();
  return t;
}

kernels::Conv2dParams conv(int out_h, int out_w, int in_c, int out_c, int k) {
  kernels::Conv2dParams p;
  p.out_h = out_h, p.out_w = out_w, p.out_c = out_c, p.in_c = in_c;
  p.k_h = p.k_w = k;
  p.pad_top = p.pad_bottom = p.pad_left = p.pad_right = k / 2;
  p.in_h = out_h, p.in_w = out_w;
  return p;
}

TEST(CycleModel, RowSplitImbalanceFollowsSplitRange) {
  const Target t = test_target();
  // 9 rows on 8 cores: chunks of 2, so the slowest core does as much as with 16 rows.
  const double nine = conv2d_cycles(t, KernelId::conv2d_im2col_ho, conv(9, 16, 32, 32, 3), false);
  const double sixteen =
      conv2d_cycles(t, KernelId::conv2d_im2col_ho, conv(16, 16, 32, 32, 3), false);
  const double eight = conv2d_cycles(t, KernelId::conv2d_im2col_ho, conv(8, 16, 32, 32, 3), false);
  EXPECT_DOUBLE_EQ(nine, sixteen);
  EXPECT_LT(eight, nine);
}

TEST(CycleModel, LeftoversCostMorePerMac) {
  const Target t = test_target();
  const auto mac_per_cycle = [&](const kernels::Conv2dParams& p) {
    return static_cast<double>(p.macs()) / conv2d_cycles(t, KernelId::conv2d_im2col_ho, p, false);
  };
  // Same work, channel counts a multiple of 4 vs not; K a multiple of 4 vs not.
  EXPECT_GT(mac_per_cycle(conv(16, 16, 32, 64, 3)), mac_per_cycle(conv(16, 16, 32, 66, 3)));
  EXPECT_GT(mac_per_cycle(conv(16, 16, 32, 64, 3)), mac_per_cycle(conv(16, 16, 31, 64, 3)));
  // Partial sums cost extra.
  const auto p = conv(16, 16, 32, 64, 3);
  EXPECT_GT(conv2d_cycles(t, KernelId::conv2d_im2col_ho, p, true),
            conv2d_cycles(t, KernelId::conv2d_im2col_ho, p, false));
}

TEST(CycleModel, NeverBeyondThePeakOf4MacPerCorePerCycle) {
  const Target t = test_target();
  for (int c : {8, 32, 64, 128}) {
    for (int k : {1, 3, 5}) {
      const auto p = conv(16, 16, c, c, k);
      for (KernelId id : kernels::conv2d_candidates(p, t.cores)) {
        const double mpc = static_cast<double>(p.macs()) / conv2d_cycles(t, id, p, false);
        EXPECT_LT(mpc, 4.0 * t.cores) << c << " " << k << " " << kernels::kernel_name(id);
        EXPECT_GT(mpc, 0.1);
      }
    }
  }
}

TEST(CycleModel, MoreCoresAreFasterButSublinear) {
  Target one = test_target();
  one.cores = 1;
  const Target eight = test_target();
  const auto p = conv(32, 32, 32, 32, 3);
  const double c1 = conv2d_cycles(one, KernelId::conv2d_im2col_ho, p, false);
  const double c8 = conv2d_cycles(eight, KernelId::conv2d_im2col_ho, p, false);
  EXPECT_LT(c8, c1 / 6);
  EXPECT_GT(c8, c1 / 8);
}

}  // namespace
}  // namespace wren::backend
