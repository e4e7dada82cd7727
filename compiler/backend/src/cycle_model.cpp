#include "wren/backend/cycle_model.h"

#include <algorithm>

#include "wren/base/error.h"
#include "wren/kernels/parallel_split.h"

namespace wren::backend {
namespace {

using kernels::KernelId;

double requant_cycles(const KernelCost& c, int param_bits) {
  return param_bits <= 32 ? c.requant32_cycles : c.requant64_cycles;
}

// Copying `bytes` bytes in one call: 4-byte words, then the leftover bytes.
double copy_cycles(const KernelCost& c, long long bytes) {
  return c.im2col_copy_cycles + static_cast<double>(bytes / 4) * c.im2col_word_cycles +
         static_cast<double>(bytes % 4) * c.im2col_byte_cycles;
}

// How a kernel builds each output pixel's column.
enum class Gather : uint8_t { im2col_2d, im2col_1d, none };

// What one core's share of a convolution computes.
struct CoreShare {
  long long pixels = 0;         // output pixels
  long long border_pixels = 0;  // of which gathered element by element (padding)
  long long channels = 0;       // output channels
  Gather gather = Gather::im2col_2d;
};

// PULP-NN's im2col of one pixel: kernel rows copied whole inside the image,
// element by element (zeros or copies) where the window meets the padding.
double im2col_cycles(const KernelCost& c, const kernels::Conv2dParams& p, const CoreShare& s,
                     long long groups_touched) {
  const long long row_bytes = static_cast<long long>(p.k_w) * p.in_c_per_group() * groups_touched;
  const long long elem_bytes = static_cast<long long>(p.in_c_per_group()) * groups_touched;
  const double inside = c.im2col_pixel_cycles + p.k_h * copy_cycles(c, row_bytes);
  const double border =
      c.im2col_pixel_cycles + static_cast<double>(p.k_h) * p.k_w * copy_cycles(c, elem_bytes);
  return static_cast<double>(s.pixels - s.border_pixels) * inside +
         static_cast<double>(s.border_pixels) * border;
}

// DORY's 1-D im2col of one pixel (pulp_nn_convolution_1D_uint8): the
// dilated window is k_w separate taps, each one call copying (or, in the
// causal padding, zeroing) the group's C_in bytes.
double im2col_1d_cycles(const KernelCost& c, const kernels::Conv2dParams& p, const CoreShare& s,
                        long long groups_touched) {
  const long long tap_bytes = static_cast<long long>(p.in_c_per_group()) * groups_touched;
  return static_cast<double>(s.pixels) *
         (c.conv1d_pixel_cycles + p.k_w * copy_cycles(c, tap_bytes));
}

double gather_cycles(const KernelCost& c, const kernels::Conv2dParams& p, const CoreShare& s,
                     long long groups_touched) {
  switch (s.gather) {
    case Gather::im2col_2d: return im2col_cycles(c, p, s, groups_touched);
    case Gather::im2col_1d: return im2col_1d_cycles(c, p, s, groups_touched);
    case Gather::none: break;
  }
  return static_cast<double>(s.pixels) * c.pointwise_pixel_cycles;
}

// One core's convolution: im2col (or the pointwise pixel set-up), then
// pulp_nn_matmul's 4-channel x 2-pixel blocks over pixel pairs, the C % 4
// leftover channels (1 x 2) and the odd pixel (channel by channel), each
// output requantized unless partial sums stay int32. Blocks stay inside a
// group of `per_group` channels.
double conv_core_cycles(const KernelCost& c, const kernels::Conv2dParams& p, const CoreShare& s,
                        bool with_acc_in, int param_bits) {
  if (s.pixels <= 0 || s.channels <= 0) return 0;
  const long long per_group = std::max(1, p.out_c_per_group());
  const long long k = static_cast<long long>(p.k_h) * p.k_w * p.in_c_per_group();
  const long long groups_touched = (s.channels + per_group - 1) / per_group;
  const long long in_group = std::min(s.channels, per_group);
  const double steps = static_cast<double>(k / 4);
  const double tail = static_cast<double>(k % 4);
  const double pairs = static_cast<double>(s.pixels / 2);
  const double odd = static_cast<double>(s.pixels % 2);
  const double blocks = static_cast<double>(groups_touched * (in_group / 4));
  const double left_ch = static_cast<double>(groups_touched * (in_group % 4));
  const double rq = p.out_type == kernels::DType::i32 ? 0 : requant_cycles(c, param_bits);
  double cycles = gather_cycles(c, p, s, groups_touched);
  cycles += pairs * blocks *
            (steps * c.block_step_cycles + tail * 8 * c.k_tail_cycles_per_mac +
             c.block_overhead_cycles + 8 * rq);
  cycles += pairs * left_ch *
            (steps * c.leftover_channel_step_cycles + tail * 2 * c.k_tail_cycles_per_mac +
             c.leftover_channel_overhead_cycles + 2 * rq);
  cycles += odd * static_cast<double>(s.channels) *
            (steps * c.leftover_pixel_step_cycles + tail * c.k_tail_cycles_per_mac +
             c.leftover_pixel_overhead_cycles + rq);
  if (with_acc_in) cycles += static_cast<double>(s.pixels * s.channels) * c.psum_cycles_per_output;
  return cycles;
}

// Output rows [begin, end) whose windows reach the top or bottom padding.
long long border_rows(const kernels::Conv2dParams& p, long long begin, long long end) {
  const long long lo = std::min<long long>(p.pad_top, p.out_h);
  const long long hi = std::max<long long>(0, p.out_h - p.pad_bottom);
  const long long top = std::max(0LL, std::min(end, lo) - begin);
  const long long bottom = std::max(0LL, end - std::max(begin, hi));
  return std::min(end - begin, top + bottom);
}

long long border_cols(const kernels::Conv2dParams& p) {
  return std::min<long long>(p.out_w, static_cast<long long>(p.pad_left) + p.pad_right);
}

CoreShare rows_share(const kernels::Conv2dParams& p, kernels::Range rows) {
  const long long n = rows.size();
  const long long edge = border_rows(p, rows.begin, rows.begin + n);
  CoreShare s;
  s.pixels = n * p.out_w;
  s.border_pixels = edge * p.out_w + (n - edge) * border_cols(p);
  s.channels = p.out_c;
  return s;
}

// PULP-NN's depthwise kernel on one core's channels: per channel and output
// column a column buffer of the padded input height (k_w rounded up to
// words), per output the dot product over k_h x k_w (4 MACs an sdotp).
double depthwise_core_cycles(const KernelCost& c, const kernels::Conv2dParams& p, long long chs,
                             bool with_acc_in, int param_bits) {
  const long long kk = static_cast<long long>(p.k_h) * p.k_w;
  const double column_words =
      static_cast<double>(p.in_h + p.pad_top + p.pad_bottom) * static_cast<double>((p.k_w + 3) / 4);
  const double outputs = static_cast<double>(p.out_h) * p.out_w;
  const double rq = p.out_type == kernels::DType::i32 ? 0 : requant_cycles(c, param_bits);
  const double per_output = static_cast<double>(kk / 4) * c.depthwise_step_cycles +
                            static_cast<double>(kk % 4) * c.k_tail_cycles_per_mac +
                            c.depthwise_output_cycles + rq +
                            (with_acc_in ? c.psum_cycles_per_output : 0);
  return static_cast<double>(chs) *
         (p.out_w * column_words * c.depthwise_column_word_cycles + outputs * per_output);
}

// The tile-wide part of a depthwise call that the cores cannot share: the
// HWC -> CHW rearrangement of the input (one byte-wise 2-D DMA per channel,
// waited for) and the pixel-wise write-back of the CHW result.
double depthwise_layout_cycles(const KernelCost& c, const kernels::Conv2dParams& p) {
  const double in_bytes = static_cast<double>(p.in_h) * p.in_w * p.in_c;
  const double out_bytes = static_cast<double>(p.out_h) * p.out_w * p.out_c;
  return in_bytes * c.depthwise_transpose_cycles_per_byte +
         static_cast<double>(p.in_c) * c.depthwise_channel_cycles +
         out_bytes * c.depthwise_output_store_cycles;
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

uint64_t transfer_commands(const Transfer& t) {
  // The engine's 2-D stride and row length fields (15 bits; GAP8's mchan).
  constexpr uint64_t k2dMax = 0x7FFF;
  if (transfer_bytes(t) == 0) return 0;
  const bool to_l1 = t.dst_level == MemLevel::l1;
  const uint32_t l1_stride = to_l1 ? t.dst_stride_1 : t.src_stride_1;
  const uint32_t l2_stride = to_l1 ? t.src_stride_1 : t.dst_stride_1;
  const bool l1_dense = t.count_1 == 1 || l1_stride == t.inner_bytes;
  const bool l2_dense = t.count_1 == 1 || l2_stride == t.inner_bytes;
  const bool one_2d = l2_stride <= k2dMax && t.inner_bytes <= k2dMax;
  const uint64_t per_step = l1_dense && (l2_dense || one_2d) ? 1 : t.count_1;
  return per_step * t.count_2;
}

double transfer_issue_cycles(const DmaCost& cost, const Transfer& t) {
  return static_cast<double>(transfer_commands(t)) * cost.command_cycles;
}

double conv2d_cycles(const Target& target, KernelId kernel, const kernels::Conv2dParams& p,
                     bool with_acc_in, int param_bits) {
  const KernelCost& c = target.cost;
  const int cores = target.cores;
  double slowest = 0;
  switch (kernel) {
    case KernelId::conv2d_im2col_ho:
      for (int core = 0; core < cores; ++core) {
        const CoreShare s = rows_share(p, kernels::split_range(p.out_h, core, cores));
        slowest = std::max(slowest, conv_core_cycles(c, p, s, with_acc_in, param_bits));
      }
      break;
    case KernelId::conv2d_im2col_co:
      for (int core = 0; core < cores; ++core) {
        CoreShare s = rows_share(p, kernels::Range{0, p.out_h});
        s.channels = kernels::split_range(p.out_c, core, cores).size();
        slowest = std::max(slowest, conv_core_cycles(c, p, s, with_acc_in, param_bits));
      }
      break;
    case KernelId::conv2d_pointwise_howo:
      for (int core = 0; core < cores; ++core) {
        CoreShare s;
        s.pixels = kernels::split_range(p.out_h * p.out_w, core, cores).size();
        s.channels = p.out_c;
        s.gather = Gather::none;
        slowest = std::max(slowest, conv_core_cycles(c, p, s, with_acc_in, param_bits));
      }
      break;
    case KernelId::conv1d_im2col_wo:
      for (int core = 0; core < cores; ++core) {
        CoreShare s;
        s.pixels = kernels::split_range(p.out_h * p.out_w, core, cores).size();
        s.channels = p.out_c;
        s.gather = Gather::im2col_1d;
        slowest = std::max(slowest, conv_core_cycles(c, p, s, with_acc_in, param_bits));
      }
      break;
    case KernelId::conv2d_depthwise_co:
      for (int core = 0; core < cores; ++core) {
        const long long chs = kernels::split_range(p.out_c, core, cores).size();
        slowest = std::max(slowest, depthwise_core_cycles(c, p, chs, with_acc_in, param_bits));
      }
      slowest += depthwise_layout_cycles(c, p);
      break;
    default:
      fail(ErrorCode::internal, "conv2d_cycles: kernel {} is not a convolution",
           kernels::kernel_name(kernel));
  }
  return slowest + team_overhead(c);
}

double pool_cycles(const Target& target, const kernels::Pool2dParams& p, bool average) {
  const KernelCost& c = target.cost;
  const double per_element =
      average ? c.avgpool_cycles_per_window_element : c.pool_cycles_per_window_element;
  const double per_output = average ? c.avgpool_output_cycles : c.pool_output_cycles;
  // A max pool's output pixel: its window set-up, then 4 channels at a time
  // and the C % 4 left one by one.
  const double per_pixel =
      average ? 0
              : c.pool_pixel_cycles + static_cast<double>(p.c % 4) * c.pool_leftover_channel_cycles;
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range rows = kernels::split_range(p.out_h, core, target.cores);
    const double pixels = static_cast<double>(rows.size()) * p.out_w;
    slowest = std::max(
        slowest, pixels * (per_pixel +
                           p.c * (static_cast<double>(p.k_h) * p.k_w * per_element + per_output)));
  }
  return slowest + team_overhead(c);
}

double conv2d_maxpool_cycles(const Target& target, const kernels::Conv2dMaxpoolParams& p,
                             int param_bits) {
  const KernelCost& c = target.cost;
  const double conv = conv2d_cycles(target, KernelId::conv2d_im2col_co, p.conv, false, param_bits);
  const double rq = requant_cycles(c, param_bits);
  double extra = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range ch = kernels::split_range(p.conv.out_c, core, target.cores);
    const double maps = static_cast<double>(p.conv.out_h) * p.conv.out_w * ch.size();
    const double pooled = static_cast<double>(p.pool.out_h) * p.pool.out_w * ch.size() * p.copies;
    extra = std::max(
        extra, maps * (p.copies - 1) * rq + pooled * (static_cast<double>(p.pool.k_h) * p.pool.k_w *
                                                          c.pool_cycles_per_window_element +
                                                      c.pool_output_cycles));
  }
  return conv + extra;
}

double add_cycles(const Target& target, const kernels::AddParams& p) {
  const KernelCost& c = target.cost;
  const double per_element_cycles =
      c.add_cycles_per_element + c.add_copy_cycles_per_element * (p.out_copies - 1);
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range px = kernels::split_range(p.pixels, core, target.cores);
    slowest = std::max(slowest, static_cast<double>(px.size()) * p.c * per_element_cycles);
  }
  return slowest + team_overhead(c);
}

double linear_cycles(const Target& target, const kernels::LinearParams& p, int param_bits,
                     bool with_acc_in) {
  const KernelCost& c = target.cost;
  const double steps = static_cast<double>((p.in_features + 3) / 4);
  const double rq = (p.out_type == kernels::DType::i32 ? 0 : requant_cycles(c, param_bits)) +
                    (with_acc_in ? c.psum_cycles_per_output : 0);
  double slowest = 0;
  for (int core = 0; core < target.cores; ++core) {
    const kernels::Range outs = kernels::split_range(p.out_features, core, target.cores);
    slowest = std::max(slowest,
                       outs.size() * (steps * c.linear_step_cycles + c.linear_output_cycles + rq));
  }
  return slowest + team_overhead(c);
}

double pipeline_cycles(std::span<const TileTime> tiles) {
  if (tiles.empty()) return 0;
  double total = tiles.front().dma_in;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const double next_in = i + 1 < tiles.size() ? tiles[i + 1].dma_in : 0;
    const double prev_out = i > 0 ? tiles[i - 1].dma_out : 0;
    total += std::max(tiles[i].compute, next_in + prev_out) + tiles[i].issue;
  }
  return total + tiles.back().dma_out;
}

double serial_cycles(std::span<const TileTime> tiles) {
  double total = 0;
  for (const TileTime& t : tiles) total += t.dma_in + t.compute + t.dma_out + t.issue;
  return total;
}

double layer_cycles(const Target& target, std::span<const TileTime> tiles, bool double_buffered) {
  if (tiles.empty()) return 0;
  return target.cost.layer_cycles +
         (double_buffered ? pipeline_cycles(tiles) : serial_cycles(tiles));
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
