// The cycle model (docs/cycle-model.md): cluster cycles of one kernel call on one tile,
// of one DMA transfer, of a double-buffered tile pipeline and of a network.
// All coefficients come from the Target (models/targets/gap8.toml); the
// structure follows PULP-NN: each core takes its split_range() share of the
// split dimension, the slowest core sets the time, plus fork and barrier.
//
// Convolution (im2col variants), per core with P pixels and C channels:
//   im2col   per pixel: k_h row copies inside the image, k_h * k_w element
//            copies where the window meets the padding (words + bytes each)
//   blocks   (P/2) * (C/4) * (S * block_step + tailK * 8 * k_tail
//                             + block_overhead + 8 * requant(param_bits))
//   + leftover channels (C % 4) and the odd pixel (P % 2) at their own rates,
// with K = k_h * k_w * in_c_per_group, S = K / 4 sdotp steps, tailK = K % 4.
// Depthwise follows PULP-NN's CHW kernel, its layout change included.
#pragma once

#include <cstdint>
#include <span>

#include "wren/backend/target.h"
#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/conv2d_maxpool.h"
#include "wren/kernels/kernel_id.h"
#include "wren/kernels/linear.h"
#include "wren/kernels/pool.h"
#include "wren/schema/plan_types.h"

namespace wren::backend {

using plan::MemLevel;
using plan::Transfer;

// setup + (rows - 1) * row_cycles + bytes / bandwidth (a 1-D copy has one row).
double transfer_cycles(const DmaCost& cost, const Transfer& t);

// The L2 <-> L1 engine commands a transfer takes as the emitted network.c
// issues them: per outer step one 2-D command when the L1 side is dense
// (one 1-D command per row when the L2 stride or the row exceeds the
// engine's 15-bit 2-D fields), else one 1-D command per row.
uint64_t transfer_commands(const Transfer& t);

// Core 0's time programming a transfer's commands (command_cycles each).
double transfer_issue_cycles(const DmaCost& cost, const Transfer& t);

// Compute cycles of one kernel call; `with_acc_in` adds reading partial sums;
// `param_bits` (32 or 64) is the width of the requantization parameters
// (ir::Op::requant_param_bits), which sets the cost of every 8-bit output.
double conv2d_cycles(const Target& target, kernels::KernelId kernel, const kernels::Conv2dParams& p,
                     bool with_acc_in, int param_bits = 64);
// `average`: PULP-NN's average pool sums bytes one by one (max pooling uses
// 4-byte SIMD max).
double pool_cycles(const Target& target, const kernels::Pool2dParams& p, bool average = false);
// The fused kernel as its parts on the same cores: the channel-split im2col
// convolution over the tile's conv map, one more requant per extra copy, and
// the pooling of its copies (each value maxed into its windows).
double conv2d_maxpool_cycles(const Target& target, const kernels::Conv2dMaxpoolParams& p,
                             int param_bits = 64);

// ---- Cost of the ops added for DORY's suite (cycle_model_ops.cpp), kept
// apart from the coefficients above: it adds to them.
// Extra cycles of a dilated im2col convolution over conv2d_cycles(): its
// columns are copied one tap (in_c_per_group bytes) at a time, not one
// kernel row at a time. 0 for an undilated conv or a non-im2col kernel.
double dilated_im2col_extra_cycles(const Target& target, kernels::KernelId kernel,
                                   const kernels::Conv2dParams& p);
double add_cycles(const Target& target, const kernels::AddParams& p);
// `with_acc_in`: an input-feature tile continuing partial sums (reads one
// int32 per output; a p.out_type of i32 stores them unrequantized).
double linear_cycles(const Target& target, const kernels::LinearParams& p, int param_bits = 64,
                     bool with_acc_in = false);

struct TileTime {
  double compute = 0;
  double dma_in = 0;  // transfers issued for this tile (0 when its data is resident)
  double dma_out = 0;
  double issue = 0;  // core 0 programming its transfers: serial with every compute
};

// Double-buffered pipeline over tiles in execution order, one DMA engine:
//   dma_in[0] + sum_i max(compute[i], dma_in[i+1] + dma_out[i-1]) + dma_out[last]
//   + sum_i issue[i].
// A single tile is dma_in + compute + dma_out + issue.
double pipeline_cycles(std::span<const TileTime> tiles);

// Single-buffered tiles: every transfer waits for the previous compute.
double serial_cycles(std::span<const TileTime> tiles);

// A layer: cost.layer_cycles (prologue, parameter copies) plus its tiles,
// pipelined when double-buffered, else in sequence.
double layer_cycles(const Target& target, std::span<const TileTime> tiles, bool double_buffered);

// Network time with L3 -> L2 weight prefetch overlapped with the previous node:
//   l3[0] + sum_i max(node[i], l3[i+1]).
double network_cycles(std::span<const double> node_cycles,
                      std::span<const double> l3_prefetch_cycles);

}  // namespace wren::backend
