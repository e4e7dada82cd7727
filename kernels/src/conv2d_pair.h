// Private: SIMD inner loops of the cluster convolutions (conv2d_blocked.h).
// One call computes output channels [o_begin, o_end) of one or two output
// pixels whose columns are `a` and `b` (b == nullptr: one pixel), with the
// PULP-NN 4-channel x 2-pixel block, the dot products over the column
// vectorised and the requantization of a full block vectorised; blocks of
// fewer channels or one pixel use the scalar epilogue. Sums are exact in
// int32 (validate_conv2d bounds the window) and every product is formed
// exactly (u8 x s8 by vpdpbusd, or both widened to int16 and multiplied
// pairwise into int32: no saturating instruction), so every level gives
// conv2d_ref's bits. Reads only a[0, k_len), b[0, k_len) and weight rows
// o_begin..o_end-1; writes only the outputs of those channels and pixels.
#pragma once

#include <cstddef>
#include <cstdint>

#include "wren/kernels/isa.h"
#include "wren/kernels/requant.h"
#include "wren/kernels/types.h"

namespace wren::kernels::detail {

struct PairOutput {
  DType type = DType::u8;
  RequantView rq{};
  const int32_t* acc_in = nullptr;  // optional partial sums, same indexing as out
  void* out = nullptr;
};

// weights: [out_c][k_len] (weight row o at weights + o * k_len); out_a and
// out_b: element index of channel 0 of each pixel in out / acc_in.
template <class T>
using PairKernel = void (*)(const T* a, const T* b, const int8_t* weights, int k_len, int o_begin,
                            int o_end, std::size_t out_a, std::size_t out_b, const PairOutput& out);

// The kernel of level `isa` (avx2 or avx512_vnni) for input type T and the
// output type; nullptr for Isa::portable (the caller's own scalar loop).
template <class T>
PairKernel<T> pair_kernel(Isa isa, DType out_type);

}  // namespace wren::kernels::detail
