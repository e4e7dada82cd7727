// Private: the PULP-NN inner loop shared by the im2col and pointwise
// convolutions. Output pixels are taken two at a time, output channels four
// at a time: 8 int32 accumulators over one column length K, with scalar
// tails for an odd last pixel and for the last out_c % 4 channels of a
// group; requantization (or the raw int32 store) is fused in the epilogue.
//
// At the AVX2 and AVX-512 levels the 4x2 block of a pixel pair is one call
// of a conv2d_pair.h kernel (same block, SIMD dot products and epilogue).
//
// A Columns source provides, for output pixel `pixel`, group `g` and slot
// 0 or 1, a pointer to the K inputs that meet weight row o (laid out as
// [k_h][k_w][in_c / groups]): an im2col copy, or the input pixel itself.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "conv2d_pair.h"
#include "kernel_common.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels::detail {

// Products of an 8-bit input and an int8 weight fit in int16 (|x*w| <= 32640):
// the narrow type lets the compiler use 16-bit multiply-add instructions.
template <class T>
inline int32_t product(T x, int8_t w) {
  return static_cast<int16_t>(static_cast<int16_t>(x) * static_cast<int16_t>(w));
}

template <class T>
inline void dot_4x2(const T* a, const T* b, const int8_t* w, int k_len, int32_t acc[8]) {
  const int8_t* w0 = w;
  const int8_t* w1 = w0 + k_len;
  const int8_t* w2 = w1 + k_len;
  const int8_t* w3 = w2 + k_len;
  int32_t s0a = 0, s1a = 0, s2a = 0, s3a = 0, s0b = 0, s1b = 0, s2b = 0, s3b = 0;
  for (int k = 0; k < k_len; ++k) {
    const T xa = a[k], xb = b[k];
    s0a += product(xa, w0[k]);
    s1a += product(xa, w1[k]);
    s2a += product(xa, w2[k]);
    s3a += product(xa, w3[k]);
    s0b += product(xb, w0[k]);
    s1b += product(xb, w1[k]);
    s2b += product(xb, w2[k]);
    s3b += product(xb, w3[k]);
  }
  acc[0] = s0a, acc[1] = s1a, acc[2] = s2a, acc[3] = s3a;
  acc[4] = s0b, acc[5] = s1b, acc[6] = s2b, acc[7] = s3b;
}

template <class T>
inline void dot_1x2(const T* a, const T* b, const int8_t* w, int k_len, int32_t acc[2]) {
  int32_t sa = 0, sb = 0;
  for (int k = 0; k < k_len; ++k) {
    sa += product(a[k], w[k]);
    sb += product(b[k], w[k]);
  }
  acc[0] = sa, acc[1] = sb;
}

template <class T>
inline void dot_4x1(const T* a, const int8_t* w, int k_len, int32_t acc[4]) {
  const int8_t* w0 = w;
  const int8_t* w1 = w0 + k_len;
  const int8_t* w2 = w1 + k_len;
  const int8_t* w3 = w2 + k_len;
  int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (int k = 0; k < k_len; ++k) {
    const T x = a[k];
    s0 += product(x, w0[k]);
    s1 += product(x, w1[k]);
    s2 += product(x, w2[k]);
    s3 += product(x, w3[k]);
  }
  acc[0] = s0, acc[1] = s1, acc[2] = s2, acc[3] = s3;
}

template <class T>
inline int32_t dot_1x1(const T* a, const int8_t* w, int k_len) {
  int32_t s = 0;
  for (int k = 0; k < k_len; ++k) s += product(a[k], w[k]);
  return s;
}

template <class Store>
struct Epilogue {
  Store store;
  const int32_t* acc_in;

  void operator()(std::size_t index, int32_t sum, int channel) const {
    store(index, acc_in ? wrap_add(acc_in[index], sum) : sum, channel);
  }
};

// Output pixels [pixels.begin, pixels.end) (row-major over out_h x out_w)
// and output channels [channels.begin, channels.end).
template <class T, class Columns, class Epi>
void conv2d_blocked_typed(const Conv2dParams& p, const Conv2dData& d, Range pixels, Range channels,
                          Columns& columns, const Epi& epi) {
  const int k_len = p.k_h * p.k_w * p.in_c_per_group();
  const int out_cg = p.out_c_per_group();
  if (pixels.empty() || channels.empty()) return;
  const int g_first = channels.begin / out_cg;
  const int g_last = (channels.end - 1) / out_cg;
  int32_t acc[8];
  int px = pixels.begin;
  for (; px + 1 < pixels.end; px += 2) {
    const std::size_t out_a = static_cast<std::size_t>(px) * p.out_c;
    const std::size_t out_b = out_a + p.out_c;
    for (int g = g_first; g <= g_last; ++g) {
      const T* a = columns(px, g, 0);
      const T* b = columns(px + 1, g, 1);
      const int o_end = std::min(channels.end, (g + 1) * out_cg);
      int o = std::max(channels.begin, g * out_cg);
      for (; o + 3 < o_end; o += 4) {
        dot_4x2(a, b, d.weights + static_cast<std::size_t>(o) * k_len, k_len, acc);
        for (int j = 0; j < 4; ++j) {
          epi(out_a + o + j, acc[j], o + j);
          epi(out_b + o + j, acc[4 + j], o + j);
        }
      }
      for (; o < o_end; ++o) {
        dot_1x2(a, b, d.weights + static_cast<std::size_t>(o) * k_len, k_len, acc);
        epi(out_a + o, acc[0], o);
        epi(out_b + o, acc[1], o);
      }
    }
  }
  if (px < pixels.end) {
    const std::size_t out_a = static_cast<std::size_t>(px) * p.out_c;
    for (int g = g_first; g <= g_last; ++g) {
      const T* a = columns(px, g, 0);
      const int o_end = std::min(channels.end, (g + 1) * out_cg);
      int o = std::max(channels.begin, g * out_cg);
      for (; o + 3 < o_end; o += 4) {
        dot_4x1(a, d.weights + static_cast<std::size_t>(o) * k_len, k_len, acc);
        for (int j = 0; j < 4; ++j) epi(out_a + o + j, acc[j], o + j);
      }
      for (; o < o_end; ++o) {
        epi(out_a + o, dot_1x1(a, d.weights + static_cast<std::size_t>(o) * k_len, k_len), o);
      }
    }
  }
}

// The same traversal with a SIMD kernel per pixel pair and group.
template <class T, class Columns>
void conv2d_blocked_pairs(const Conv2dParams& p, const Conv2dData& d, Range pixels, Range channels,
                          Columns& columns, PairKernel<T> pair) {
  const int k_len = p.k_h * p.k_w * p.in_c_per_group();
  const int out_cg = p.out_c_per_group();
  if (pixels.empty() || channels.empty()) return;
  const int g_first = channels.begin / out_cg;
  const int g_last = (channels.end - 1) / out_cg;
  const PairOutput po{p.out_type, d.rq, d.acc_in, d.out};
  for (int px = pixels.begin; px < pixels.end; px += 2) {
    const bool two = px + 1 < pixels.end;
    const std::size_t out_a = static_cast<std::size_t>(px) * p.out_c;
    const std::size_t out_b = two ? out_a + p.out_c : out_a;
    for (int g = g_first; g <= g_last; ++g) {
      const T* a = columns(px, g, 0);
      const T* b = two ? columns(px + 1, g, 1) : nullptr;
      const int o_begin = std::max(channels.begin, g * out_cg);
      const int o_end = std::min(channels.end, (g + 1) * out_cg);
      pair(a, b, d.weights, k_len, o_begin, o_end, out_a, out_b, po);
    }
  }
}

// The output type is fixed at compile time so the epilogue does not branch on it.
template <class T, class Columns>
void conv2d_blocked(const Conv2dParams& p, const Conv2dData& d, Range pixels, Range channels,
                    Columns& columns, Isa isa) {
  if (const PairKernel<T> pair = pair_kernel<T>(isa, p.out_type)) {
    conv2d_blocked_pairs<T>(p, d, pixels, channels, columns, pair);
    return;
  }
  with_output_store(p.out_type, d.rq, d.out, [&](auto store) {
    conv2d_blocked_typed<T>(p, d, pixels, channels, columns,
                            Epilogue<decltype(store)>{store, d.acc_in});
  });
}

}  // namespace wren::kernels::detail
