#include "wren/backend/cycle_model.h"

#include <algorithm>

#include "wren/base/error.h"
#include "wren/kernels/parallel_split.h"

namespace wren::backend {
namespace {

using kernels::KernelId;

// One core's im2col-style convolution over `pixels` output pixels and
// `channels` output channels of groups of `per_group` channels each, inner
// dimension `k` bytes per group. The 4x2 blocks stay inside a group, and the
// im2col builds one column per group the core touches.
double conv_core_cycles(const KernelCost& c, long long pixels, long long channels,
                        long long per_group, long long k, bool im2col, bool with_acc_in) {
  if (pixels <= 0 || channels <= 0) return 0;
  const long long groups_touched = (channels + per_group - 1) / per_group;
  const long long in_group = std::min(channels, per_group);
  const long long steps = k / 4;
  const long long tail = k % 4;
  const long long pairs = pixels / 2;
  const long long odd = pixels % 2;
  const long long blocks = groups_touched * (in_group / 4);
  const long long left_ch = groups_touched * (in_group % 4);
  double cycles = 0;
  if (im2col) {
    cycles += static_cast<double>(pixels) *
              (static_cast<double>(k * groups_touched) * c.im2col_cycles_per_byte +
               c.im2col_pixel_cycles);
  } else {
    cycles += static_cast<double>(pixels) * c.pointwise_pixel_cycles;
  }
  const double s = static_cast<double>(steps);
  const double t = static_cast<double>(tail);
  // 4x2 blocks: 8 accumulators, the K tail is 8 scalar MACs per byte.
  cycles += static_cast<double>(pairs * blocks) *
            (s * c.block_step_cycles + t * 8 * c.k_tail_cycles_per_mac + c.block_epilogue_cycles);
  // Leftover channels: 1 channel x 2 pixels.
  cycles += static_cast<double>(pairs * left_ch) *
            (s * c.leftover_channel_step_cycles + t * 2 * c.k_tail_cycles_per_mac +
             c.leftover_channel_epilogue_cycles);
  // Leftover pixel: 4 channels x 1 pixel, then single channels.
  cycles += static_cast<double>(odd * blocks) *
            (s * c.leftover_pixel_step_cycles + t * 4 * c.k_tail_cycles_per_mac +
             c.leftover_pixel_epilogue_cycles);
  cycles += static_cast<double>(odd * left_ch) *
            (s * c.leftover_channel_step_cycles + t * c.k_tail_cycles_per_mac +
             c.leftover_channel_epilogue_cycles);
  if (with_acc_in) cycles += static_cast<double>(pixels * channels) * c.psum_cycles_per_output;
  return cycles;
}

double team_overhead(const KernelCost& c) {
  return c.fork_cycles + c.barrier_cycles;
}

}  // namespace

double transfer_cycles(const DmaCost& cost, const Transfer& t) {
  if (transfer_bytes(t) == 0) return 0;
  return cost.setup_cycles + static_cast<double>(transfer_rows(t) - 1) * cost.row_cycles +
         static_cast<double>(transfer_bytes(t)) / cost.bytes_per_cycle;
}

double conv2d_cycles(const Target& target, KernelId kernel, const kernels::Conv2dParams& p,
                     bool with_acc_in) {
  const KernelCost& c = target.cost;
  const int cores = target.cores;
  const long long k = static_cast<long long>(p.k_h) * p.k_w * p.in_c_per_group();
  const long long per_group = std::max(1, p.out_c_per_group());
  double slowest = 0;
  switch (kernel) {
    case KernelId::conv2d_im2col_ho:
      for (int core = 0; core < cores; ++core) {
        const kernels::Range rows = kernels::split_range(p.out_h, core, cores);
        slowest =
            std::max(slowest, conv_core_cycles(c, static_cast<long long>(rows.size()) * p.out_w,
                                               p.out_c, per_group, k, true, with_acc_in));
      }
      break;
    case KernelId::conv2d_im2col_co:
      for (int core = 0; core < cores; ++core) {
        const kernels::Range ch = kernels::split_range(p.out_c, core, cores);
        slowest = std::max(slowest, conv_core_cycles(c, static_cast<long long>(p.out_h) * p.out_w,
                                                     ch.size(), per_group, k, true, with_acc_in));
      }
      break;
    case KernelId::conv2d_pointwise_howo:
      for (int core = 0; core < cores; ++core) {
        const kernels::Range px = kernels::split_range(p.out_h * p.out_w, core, cores);
        slowest = std::max(
            slowest, conv_core_cycles(c, px.size(), p.out_c, per_group, k, false, with_acc_in));
      }
      break;
    case KernelId::conv2d_depthwise_co:
      for (int core = 0; core < cores; ++core) {
        const kernels::Range ch = kernels::split_range(p.out_c, core, cores);
        const double outputs = static_cast<double>(p.out_h) * p.out_w * ch.size();
        slowest = std::max(
            slowest,
            outputs * (static_cast<double>(p.k_h) * p.k_w * c.depthwise_cycles_per_mac +
                       c.depthwise_output_cycles + (with_acc_in ? c.psum_cycles_per_output : 0)));
      }
      break;
    default:
      fail(ErrorCode::internal, "conv2d_cycles: kernel {} is not a convolution",
           kernels::kernel_name(kernel));
  }
  return slowest + team_overhead(c);
}

double pool_cycles(const Target& target, const kernels::Pool2dParams& p) {
  const KernelCost& c = target.cost;
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range rows = kernels::split_range(p.out_h, core, target.cores);
    const double outputs = static_cast<double>(rows.size()) * p.out_w * p.c;
    slowest = std::max(
        slowest, outputs * (static_cast<double>(p.k_h) * p.k_w * c.pool_cycles_per_window_element +
                            c.pool_output_cycles));
  }
  return slowest + team_overhead(c);
}

double conv2d_maxpool_cycles(const Target& target, const kernels::Conv2dMaxpoolParams& p) {
  const KernelCost& c = target.cost;
  const double conv = conv2d_cycles(target, KernelId::conv2d_im2col_co, p.conv, false);
  double extra = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range ch = kernels::split_range(p.conv.out_c, core, target.cores);
    const double maps = static_cast<double>(p.conv.out_h) * p.conv.out_w * ch.size();
    const double pooled = static_cast<double>(p.pool.out_h) * p.pool.out_w * ch.size() * p.copies;
    extra = std::max(extra, maps * (p.copies - 1) * c.block_epilogue_cycles / 8 +
                                pooled * (static_cast<double>(p.pool.k_h) * p.pool.k_w *
                                              c.pool_cycles_per_window_element +
                                          c.pool_output_cycles));
  }
  return conv + extra;
}

double add_cycles(const Target& target, const kernels::AddParams& p) {
  const KernelCost& c = target.cost;
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range px = kernels::split_range(p.pixels, core, target.cores);
    slowest = std::max(slowest, static_cast<double>(px.size()) * p.c * c.add_cycles_per_element);
  }
  return slowest + team_overhead(c);
}

double linear_cycles(const Target& target, const kernels::LinearParams& p) {
  const KernelCost& c = target.cost;
  const double steps = static_cast<double>((p.in_features + 3) / 4);
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range outs = kernels::split_range(p.out_features, core, target.cores);
    slowest =
        std::max(slowest, outs.size() * (steps * c.linear_step_cycles + c.linear_output_cycles));
  }
  return slowest + team_overhead(c);
}

double pipeline_cycles(std::span<const TileTime> tiles) {
  if (tiles.empty()) return 0;
  double total = tiles.front().dma_in;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const double next_in = i + 1 < tiles.size() ? tiles[i + 1].dma_in : 0;
    const double prev_out = i > 0 ? tiles[i - 1].dma_out : 0;
    total += std::max(tiles[i].compute, next_in + prev_out);
  }
  return total + tiles.back().dma_out;
}

double serial_cycles(std::span<const TileTime> tiles) {
  double total = 0;
  for (const TileTime& t : tiles) total += t.dma_in + t.compute + t.dma_out;
  return total;
}

double network_cycles(std::span<const double> node_cycles,
                      std::span<const double> l3_prefetch_cycles) {
  WREN_ASSERT(node_cycles.size() == l3_prefetch_cycles.size());
  if (node_cycles.empty()) return 0;
  double total = l3_prefetch_cycles[0];
  for (std::size_t i = 0; i < node_cycles.size(); ++i) {
    const double next = i + 1 < node_cycles.size() ? l3_prefetch_cycles[i + 1] : 0;
    total += std::max(node_cycles[i], next);
  }
  return total;
}

}  // namespace wren::backend
