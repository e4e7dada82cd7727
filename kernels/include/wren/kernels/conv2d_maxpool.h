// Convolution, requantization into `copies` 8-bit channels per accumulator,
// and max pooling, fused: the convolution's full-resolution map never exists
// in memory (the pooled map is a quarter of it), so a first layer can keep
// more than 8 bits per value without its 100x100 map in L2.
//
//   acc[y][x][c]       = the conv2d.h window sum (groups == 1, no acc_in)
//   v[y][x][c*k + j]   = rq(acc[y][x][c], channel c*k + j)      k = copies
//   out[py][px][q]     = max of v[.][.][q] over the pool window inside the map
//
// The copies are what make more than 8 bits possible in int8: the compiler
// gives copy j of channel c the requant of the fine value u plus j, divided
// by k (floor), so that sum_j copy_j = u exactly (Hermite's identity), and
// the reading conv repeats each weight over the k copies. Max pooling
// commutes with each copy because every copy is monotonic in the value.
//
// Preconditions (checked by the caller at bind time): p passes
// validate_conv2d_maxpool(), rq has conv.out_c * copies channels and passes
// validate_requant(), ctx.scratch holds conv2d_maxpool_scratch_bytes(p).
#pragma once

#include <cstddef>
#include <string>

#include "wren/kernels/conv2d.h"
#include "wren/kernels/pool.h"
#include "wren/kernels/requant.h"
#include "wren/kernels/types.h"

namespace wren::kernels {

inline constexpr int kMaxConv2dMaxpoolCopies = 64;

struct Conv2dMaxpoolParams {
  Conv2dParams conv;  // out_c: accumulators; out_type: the 8-bit storage type
  Pool2dParams pool;  // over the conv map: in_h x in_w = conv out_h x out_w, c = out_channels()
  int copies = 1;

  int out_channels() const { return conv.out_c * copies; }
  long long macs() const { return conv.macs(); }
};

struct Conv2dMaxpoolData {
  const void* in = nullptr;         // [conv.in_h][conv.in_w][conv.in_c] of conv.in_type
  const int8_t* weights = nullptr;  // [conv.out_c][k_h][k_w][conv.in_c]
  RequantView rq{};                 // per output channel (conv.out_c * copies)
  void* out = nullptr;              // [pool.out_h][pool.out_w][out_channels()] of conv.out_type
};

// Empty when the conv and the pool are each valid and chain (the pool reads
// the conv's map and all its channels, same 8-bit type, groups == 1, 1 to 64
// copies), else what is wrong.
std::string validate_conv2d_maxpool(const Conv2dMaxpoolParams& p);

// The oracle: conv2d_ref to int32, the requant of every copy, maxpool_ref.
void conv2d_maxpool_ref(const Conv2dMaxpoolParams& p, const Conv2dMaxpoolData& d);

// Split over accumulator channels (each core owns its channels' copies):
// the PULP-NN loop of conv2d_im2col_co (two im2col columns in the core's
// scratch, 4 channel x 2 pixel blocks), whose epilogue requantizes each
// accumulator into its copies and maxes them into the pooled outputs whose
// windows hold its pixel. No map buffer at all.
void conv2d_maxpool_co(const KernelCtx& ctx, const Conv2dMaxpoolParams& p,
                       const Conv2dMaxpoolData& d);

// The requant and pooling stages alone, from the conv's raw accumulators
// acc[conv.out_h][conv.out_w][conv.out_c] (the host's fast mode computes them
// with its SIMD convolution): the bits of conv2d_maxpool_ref. Split over
// pooled rows. A requant is monotonic, so it runs once per pooled value: on
// the window's largest accumulator (mul >= 0) or its smallest (mul < 0).
void conv2d_maxpool_from_acc_ho(const KernelCtx& ctx, const Conv2dMaxpoolParams& p,
                                const int32_t* acc, const RequantView& rq, void* out);

// Scratch bytes one core needs: conv2d_im2col_scratch_bytes(p.conv).
std::size_t conv2d_maxpool_scratch_bytes(const Conv2dMaxpoolParams& p);

}  // namespace wren::kernels
