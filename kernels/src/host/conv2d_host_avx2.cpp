// Isa::avx2 host convolution (no vpdpbusd): conv2d_ref's bits.
//
// Products. Inputs are unfolded straight into int16 columns (u8 zero-,
// i8 sign-extended: no +128 offset and no correction), weights are int16
// pairs [oc_pad / 16][k4 / 2][16][2], and vpmaddwd multiplies a broadcast
// input pair with the pairs of 8 channels, adding the two products into
// int32. Exact: |x * w| <= 255 * 128, a pair's sum <= 65280 fits int32, and
// no step saturates (vpmaddubsw would: its int16 pair sum of u8 x s8 reaches
// 2 * 255 * 128 = 65280 > 32767; on Zen 3 both multiplies issue on the same
// two pipes, so the int16 form costs no multiply throughput). Sums wrap
// modulo 2^32 like the reference's (validate_conv2d bounds them anyway).
//
// Blocking. 6 pixels x 16 channels: 12 accumulators, 2 weight vectors and
// one broadcast fill 15 of the 16 ymm registers; a step of two inputs
// issues 12 multiplies for 8 loads. Pixels run across output rows, so
// narrow maps (7 wide) fill the blocks, and the cores split output pixels,
// not rows (7 rows do not split evenly over 2 threads); block i + 1 is unfolded before
// block i is multiplied.
//
// Epilogue, fused on the accumulators (requant.h: clamp((acc * mul + add)
// >> s, lo, hi), then the store's saturation to the type, which equals
// clamping to lo, hi saturated to the type, [L, H]): per 8 channels, the
// even and odd int32 lanes are multiplied by vpmuldq (signed 32 x 32 -> 64,
// exact as |mul| < 2^31); y = acc * mul + add is exact in int64 (|y| <
// 2^62 + 2^61). For s >= 1 the table's add carries +2^63: the unsigned
// u = y + 2^63 lies in (0, 2^64) and the logical u >> s equals
// floor(y / 2^s) + 2^(63 - s), in [0, 2^63): signed compares clamp it to
// [L + 2^(63 - s), H + 2^(63 - s)], and the low 32 bits minus those of
// 2^(63 - s) are the clamped value. For s == 0 there is no bias. The
// clamped values lie in [L, H], so the saturating packs to 8 bits are exact.
#include "conv2d_host_avx2.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "../kernel_common.h"

#define WREN_AVX2 __attribute__((target("avx2")))
#define WREN_AVX2_INLINE __attribute__((target("avx2"), always_inline)) inline

namespace wren::kernels::host::avx2 {
namespace {

constexpr int kPixels = 6;  // pixels per block
constexpr int kLanes = 16;  // channels per packed weight block: two ymm of int32
constexpr int kTail = 16;   // int16 a vector write may pass a segment's end by (at most 15)
// Kernel rows of at most this many taps (in_c * k_w) use the row layout:
// unfolding their short rows into columns cost more than the products.
constexpr int kMaxRowLayoutTaps = 16;

// int16 elements per pixel column: k4, then room for the vector tail.
std::size_t column_elems(const PackedConv2d& pk) {
  return static_cast<std::size_t>(pk.k4 + kTail + 15) / 16 * 16;
}

std::size_t block_bytes(const PackedConv2d& pk) {
  return kPixels * column_elems(pk) * 2;
}

// Requant table: per 8 channels, mul and add of the even and of the odd ones
// (int64); and, when `narrow`, mul and add of all 8 as int32: every window
// sum of the group times its mul plus its add fits int32, so the 32-bit
// form computes the same (acc * mul + add) >> s.
// And, when `high`, mul * 2^l and add * 2^l (l = max(0, 32 - s)) of the
// even and odd ones: every acc * mul + add is below 2^(31 + s) in
// magnitude, so (acc * mul + add) * 2^l is exact in int64 and its high
// 32 bits, shifted right by max(0, s - 32), are the int32 result.
struct RequantGroup {
  int64_t mul_even[4], mul_odd[4], add_even[4], add_odd[4];
  int64_t hmul_even[4], hmul_odd[4], hadd_even[4], hadd_odd[4];
  int32_t mul32[8], add32[8];
  int32_t narrow, high;
};

std::size_t table_bytes(const PackedConv2d& pk) {
  return static_cast<std::size_t>(pk.oc_pad / 8) * sizeof(RequantGroup);
}

// Row layout: elements of one unfolded input row. The last pixel of a block
// (up to kPixels - 1 past the row's last output) reads row_taps elements
// from ((out_w - 1 + kPixels - 1) * stride_w) * in_c; the fill writes
// pad_left + in_w columns. Rounded to 16 for the vector stores.
std::size_t unfolded_row_elems(const PackedConv2d& pk) {
  const Conv2dParams p = logical_params(pk);
  const auto c = static_cast<std::size_t>(p.in_c);
  const std::size_t read =
      static_cast<std::size_t>(p.out_w - 1 + kPixels - 1) * p.stride_w * c + pk.row_taps;
  const std::size_t filled = static_cast<std::size_t>(p.pad_left + p.in_w) * c;
  return (std::max(read, filled) + 15) / 16 * 16;
}

// k_h unfolded rows and room for the last one's vector overrun (kTail),
// then row_pairs interleaved pairs of them (twice as long).
std::size_t rows_bytes(const PackedConv2d& pk) {
  const std::size_t elems =
      static_cast<std::size_t>(pk.params.k_h + 2 * pk.row_pairs) * unfolded_row_elems(pk) + kTail;
  return (elems * sizeof(int16_t) + 63) / 64 * 64;
}

template <class T>
WREN_AVX2_INLINE __m256i widen16(const T* p) {
  const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  if constexpr (std::is_signed_v<T>) {
    return _mm256_cvtepi8_epi16(v);
  } else {
    return _mm256_cvtepu8_epi16(v);
  }
}

// Zeros [dst, dst + n) and possibly up to 15 elements after (rewritten by
// the segments that follow, or the column's tail and slack).
WREN_AVX2_INLINE void zero16(int16_t* dst, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 16)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i), _mm256_setzero_si256());
}

// The sums of 16 adjacent pairs, in order: vpmaddubsw with 1s (unsigned
// by signed bytes; |pair sum| <= 510, no saturation).
template <class T>
WREN_AVX2_INLINE __m256i pair_sums16(const T* p) {
  const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  const __m256i ones = _mm256_set1_epi8(1);
  if constexpr (std::is_signed_v<T>) {
    return _mm256_maddubs_epi16(ones, v);
  } else {
    return _mm256_maddubs_epi16(v, ones);
  }
}

// dst[i] = src[i * copies] + ... + src[i * copies + copies - 1] for i < n
// (same overrun as zero16); vector reads only where they stay inside the
// input.
template <class T>
WREN_AVX2_INLINE void widen_run(const T* src, std::size_t n, int16_t* dst, const T* in_end,
                                int copies) {
  const auto readable = static_cast<std::size_t>(in_end - src);
  std::size_t i = 0;
  if (copies == 1) {
    for (; i < n && i + 16 <= readable; i += 16)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i), widen16(src + i));
    for (; i < n; ++i) dst[i] = src[i];
    return;
  }
  if (copies == 2) {
    for (; i < n && 2 * i + 32 <= readable; i += 16)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i), pair_sums16(src + 2 * i));
  }
  const auto k = static_cast<std::size_t>(copies);
  for (; i < n; ++i) {
    int sum = 0;
    for (std::size_t j = 0; j < k; ++j) sum += src[i * k + j];
    dst[i] = static_cast<int16_t>(sum);
  }
}

// Unfolds output pixel (oy, ox) into k int16 (padding 0); the k..k4 tail
// holds anything finite (its weights are 0). `p` is the logical convolution:
// the input has p.in_c * copies channels.
template <class T>
WREN_AVX2_INLINE void unfold_pixel(const Conv2dParams& p, const T* in, const T* in_end, int copies,
                                   int oy, int ox, int16_t* dst) {
  const std::size_t run = static_cast<std::size_t>(p.in_c);
  const std::size_t row = run * static_cast<std::size_t>(p.k_w);
  const int ix0 = ox * p.stride_w - p.pad_left;
  const int kx_begin = std::max(0, -ix0);
  const int kx_end = std::min(p.k_w, p.in_w - ix0);
  const std::size_t lead = run * static_cast<std::size_t>(std::max(0, kx_begin));
  const std::size_t body =
      kx_end > kx_begin ? run * static_cast<std::size_t>(kx_end - kx_begin) : 0;
  for (int ky = 0; ky < p.k_h; ++ky, dst += row) {
    const int iy = oy * p.stride_h + ky - p.pad_top;
    if (iy < 0 || iy >= p.in_h || body == 0) {
      zero16(dst, row);
      continue;
    }
    if (lead > 0) zero16(dst, lead);
    const T* src = in + (static_cast<std::size_t>(iy) * p.in_w + ix0 + kx_begin) * run * copies;
    widen_run(src, body, dst + lead, in_end, copies);
    if (lead + body < row) zero16(dst + lead + body, row - lead - body);
  }
}

// Pixels pix .. pix + n - 1 (row-major over the output map) into columns.
template <class T>
WREN_AVX2_INLINE void unfold_block(const Conv2dParams& p, const T* in, const T* in_end, int copies,
                                   int pix, int n, std::size_t col_elems, int16_t* dst) {
  int oy = pix / p.out_w, ox = pix % p.out_w;
  for (int q = 0; q < n; ++q, dst += col_elems) {
    unfold_pixel(p, in, in_end, copies, oy, ox, dst);
    if (++ox == p.out_w) ox = 0, ++oy;
  }
}

struct Epilogue {
  int out_c = 0;
  const int32_t* acc_in = nullptr;
  void* out = nullptr;
  const RequantGroup* table = nullptr;
  __m128i shift;
  __m256i lo, hi;      // [L, H] plus the bias 2^(63 - s), int64
  __m256i bias;        // the low 32 bits of that bias, int32
  __m256i lo32, hi32;  // [L, H], int32
  __m128i shift_high;  // max(0, s - 32): the high form's arithmetic shift
  // s <= 32 and [L, H] is the whole type: the high form needs neither the
  // shift nor the clamp (the saturating packs of the store clamp to the type).
  bool bare = false;
};

// How a group of 8 channels requantizes (one branch per 16 channels).
enum class RequantForm { int32, high, high_bare, int64 };

WREN_AVX2_INLINE __m256i ld(const int64_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// (acc * mul + add) >> s clamped to [L, H], 8 channels of group g. Narrow
// groups: in int32 (an arithmetic shift by s >= 31 leaves the sign, which is
// the floor of a value in (-2^31, 2^31)).
template <RequantForm kForm>
WREN_AVX2_INLINE __m256i requant8(__m256i v, const RequantGroup& g, const Epilogue& e) {
  if constexpr (kForm == RequantForm::int32) {
    const __m256i mul = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g.mul32));
    const __m256i add = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g.add32));
    const __m256i y = _mm256_sra_epi32(_mm256_add_epi32(_mm256_mullo_epi32(v, mul), add), e.shift);
    return _mm256_min_epi32(_mm256_max_epi32(y, e.lo32), e.hi32);
  }
  if constexpr (kForm == RequantForm::high || kForm == RequantForm::high_bare) {
    // The high dwords of the even lanes' products, moved down, between
    // those of the odd lanes: floor(y / 2^min(s, 32)), then the rest of s.
    const __m256i ev = _mm256_add_epi64(_mm256_mul_epi32(v, ld(g.hmul_even)), ld(g.hadd_even));
    const __m256i od = _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(v, 32), ld(g.hmul_odd)),
                                        ld(g.hadd_odd));
    const __m256i y = _mm256_blend_epi32(_mm256_srli_epi64(ev, 32), od, 0xAA);
    if constexpr (kForm == RequantForm::high_bare) return y;
    return _mm256_min_epi32(_mm256_max_epi32(_mm256_sra_epi32(y, e.shift_high), e.lo32), e.hi32);
  }
  __m256i ev = _mm256_add_epi64(_mm256_mul_epi32(v, ld(g.mul_even)), ld(g.add_even));
  __m256i od =
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(v, 32), ld(g.mul_odd)), ld(g.add_odd));
  ev = _mm256_srl_epi64(ev, e.shift);
  od = _mm256_srl_epi64(od, e.shift);
  ev = _mm256_blendv_epi8(ev, e.lo, _mm256_cmpgt_epi64(e.lo, ev));
  od = _mm256_blendv_epi8(od, e.lo, _mm256_cmpgt_epi64(e.lo, od));
  ev = _mm256_blendv_epi8(ev, e.hi, _mm256_cmpgt_epi64(ev, e.hi));
  od = _mm256_blendv_epi8(od, e.hi, _mm256_cmpgt_epi64(od, e.hi));
  return _mm256_sub_epi32(_mm256_blend_epi32(ev, _mm256_slli_epi64(od, 32), 0xAA), e.bias);
}

// Lanes [0, n) of two 8-lane halves (n <= 16), for partial channel blocks.
WREN_AVX2_INLINE __m256i lane_mask(int n, int half) {
  const __m256i idx = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(n - 8 * half), idx);
}

template <DType Out>
WREN_AVX2_INLINE void store_pair(__m256i a0, __m256i a1, __m256i b0, __m256i b1, bool has_b,
                                 std::size_t ia, std::size_t ib, int n_ch, const Epilogue& e) {
  // packs: [a0-3 a8-11 | a4-7 a12-15]; bytes: dwords a0-3 a8-11 b0-3 b8-11 | a4-7 ...
  const __m256i wa = _mm256_packs_epi32(a0, a1), wb = _mm256_packs_epi32(b0, b1);
  __m256i bytes = Out == DType::u8 ? _mm256_packus_epi16(wa, wb) : _mm256_packs_epi16(wa, wb);
  bytes = _mm256_permutevar8x32_epi32(bytes, _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
  const __m128i ba = _mm256_castsi256_si128(bytes), bb = _mm256_extracti128_si256(bytes, 1);
  auto* out = static_cast<uint8_t*>(e.out);
  if (n_ch == kLanes) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + ia), ba);
    if (has_b) _mm_storeu_si128(reinterpret_cast<__m128i*>(out + ib), bb);
    return;
  }
  alignas(16) uint8_t tmp[2][16];
  _mm_store_si128(reinterpret_cast<__m128i*>(tmp[0]), ba);
  _mm_store_si128(reinterpret_cast<__m128i*>(tmp[1]), bb);
  std::memcpy(out + ia, tmp[0], static_cast<std::size_t>(n_ch));
  if (has_b) std::memcpy(out + ib, tmp[1], static_cast<std::size_t>(n_ch));
}

// Where a block's int16 pairs lie: per group, `runs` runs of `steps`
// pairs, run r at start + r * run_elems, pixel q's q * pixel_stride_bytes
// further. Columns: one run of k4 / 2 pairs per column. Row layout: first
// one run of in_c * k_w pairs per interleaved row pair (row_pairs), then
// one run of row_taps / 2 pairs per remaining kernel row.
struct DotRuns {
  const int16_t* start = nullptr;
  int runs = 0;
  int steps = 0;
  std::size_t run_elems = 0;
  std::size_t pixel_stride_bytes = 0;
};
struct DotShape {
  DotRuns group[2];
};

// a[q][h] = the int32 sums of pixel q's column times channels 8h..8h+7 of
// weight block w. One step in assembly: GCC hoists the six broadcasts of a
// step and spills accumulators; here 12 accumulators, the two weight
// vectors (ymm12, ymm13), the broadcast (ymm14) and a product (ymm15) use
// exactly the 16 ymm registers. Pixel q's pair is at x + q * stride bytes
// (x3 = x + 3 * stride).
#define WREN_PIXEL(q, base)                \
  "vpbroadcastd " base                     \
  ", %%ymm14\n\t"                          \
  "vpmaddwd %%ymm12, %%ymm14, %%ymm15\n\t" \
  "vpaddd %%ymm15, %[a" #q "0], %[a" #q    \
  "0]\n\t"                                 \
  "vpmaddwd %%ymm13, %%ymm14, %%ymm14\n\t" \
  "vpaddd %%ymm14, %[a" #q "1], %[a" #q "1]\n\t"
WREN_AVX2_INLINE void dot6x16(const DotShape& shape, const int16_t* w, __m256i (&a)[kPixels][2]) {
  __m256i a00 = _mm256_setzero_si256(), a01 = a00, a10 = a00, a11 = a00, a20 = a00, a21 = a00;
  __m256i a30 = a00, a31 = a00, a40 = a00, a41 = a00, a50 = a00, a51 = a00;
  for (const DotRuns& g : shape.group) {
    const std::size_t stride = g.pixel_stride_bytes;
    for (int r = 0; r < g.runs; ++r) {
      const int16_t* x = g.start + static_cast<std::size_t>(r) * g.run_elems;
      const int16_t* x3 =
          reinterpret_cast<const int16_t*>(reinterpret_cast<const char*>(x) + 3 * stride);
      for (int s = 0; s < g.steps; ++s, x += 2, x3 += 2, w += 32) {
        __asm__(
            "vmovdqu (%[w]), %%ymm12\n\t"
            "vmovdqu 32(%[w]), %%ymm13\n\t" WREN_PIXEL(0, "(%[x])") WREN_PIXEL(1, "(%[x],%[st],1)")
                WREN_PIXEL(2, "(%[x],%[st],2)") WREN_PIXEL(3, "(%[x3])")
                    WREN_PIXEL(4, "(%[x3],%[st],1)") WREN_PIXEL(5, "(%[x3],%[st],2)")
            : [a00] "+x"(a00), [a01] "+x"(a01), [a10] "+x"(a10), [a11] "+x"(a11), [a20] "+x"(a20),
              [a21] "+x"(a21), [a30] "+x"(a30), [a31] "+x"(a31), [a40] "+x"(a40), [a41] "+x"(a41),
              [a50] "+x"(a50), [a51] "+x"(a51)
            : [w] "r"(w), [x] "r"(x), [x3] "r"(x3), [st] "r"(stride)
            : "xmm12", "xmm13", "xmm14", "xmm15", "memory");
      }
    }
  }
  a[0][0] = a00, a[0][1] = a01, a[1][0] = a10, a[1][1] = a11, a[2][0] = a20, a[2][1] = a21;
  a[3][0] = a30, a[3][1] = a31, a[4][0] = a40, a[4][1] = a41, a[5][0] = a50, a[5][1] = a51;
}
#undef WREN_PIXEL

// Requantizes and stores pixels [0, n_pix) of a block's 16 channels.
template <DType Out, RequantForm kForm>
WREN_AVX2_INLINE void store_block(const __m256i (&a)[kPixels][2], int n_pix, const RequantGroup& g0,
                                  const RequantGroup& g1, std::size_t index0, int n_ch,
                                  const Epilogue& e) {
  const auto out_c = static_cast<std::size_t>(e.out_c);
  for (int q = 0; q < n_pix; q += 2) {
    const bool has_b = q + 1 < n_pix;
    const int qb = has_b ? q + 1 : q;
    store_pair<Out>(requant8<kForm>(a[q][0], g0, e), requant8<kForm>(a[q][1], g1, e),
                    requant8<kForm>(a[qb][0], g0, e), requant8<kForm>(a[qb][1], g1, e), has_b,
                    index0 + q * out_c, index0 + qb * out_c, n_ch, e);
  }
}

// One block: pixels [0, n_pix) of the columns times channels [o0, o0 + n_ch)
// (n_ch <= 16) of weight block w, stored from element `index0` on (pixel
// q's channel o0 at index0 + q * out_c).
template <DType Out, bool kAccIn>
WREN_AVX2_INLINE void block(const DotShape& shape, const int16_t* w, int n_pix, int o0, int n_ch,
                            std::size_t index0, const Epilogue& e) {
  __m256i a[kPixels][2];
  dot6x16(shape, w, a);
  const __m256i m0 = lane_mask(n_ch, 0), m1 = lane_mask(n_ch, 1);
  const auto out_c = static_cast<std::size_t>(e.out_c);
  if constexpr (kAccIn) {
    for (int q = 0; q < n_pix; ++q) {
      const int32_t* src = e.acc_in + index0 + q * out_c;
      a[q][0] = _mm256_add_epi32(a[q][0], _mm256_maskload_epi32(src, m0));
      a[q][1] = _mm256_add_epi32(a[q][1], _mm256_maskload_epi32(src + 8, m1));
    }
  }
  if constexpr (Out == DType::i32) {
    for (int q = 0; q < n_pix; ++q) {
      int32_t* dst = static_cast<int32_t*>(e.out) + index0 + q * out_c;
      _mm256_maskstore_epi32(dst, m0, a[q][0]);
      _mm256_maskstore_epi32(dst + 8, m1, a[q][1]);
    }
  } else {
    const RequantGroup& g0 = e.table[o0 / 8];
    const RequantGroup& g1 = e.table[o0 / 8 + 1];
    // One branch per 16 channels: the cheapest form both groups allow.
    if (g0.narrow && g1.narrow) {
      store_block<Out, RequantForm::int32>(a, n_pix, g0, g1, index0, n_ch, e);
    } else if (g0.high && g1.high && e.bare) {
      store_block<Out, RequantForm::high_bare>(a, n_pix, g0, g1, index0, n_ch, e);
    } else if (g0.high && g1.high) {
      store_block<Out, RequantForm::high>(a, n_pix, g0, g1, index0, n_ch, e);
    } else {
      store_block<Out, RequantForm::int64>(a, n_pix, g0, g1, index0, n_ch, e);
    }
  }
}

// Partial sums (acc_in) are bounded by int32 only: no narrow groups then,
// and the high form takes |acc| <= 2^31.
void fill_table(const PackedConv2d& pk, const RequantView& rq, bool acc_in, RequantGroup* table) {
  const int out_c = pk.params.out_c;
  const int64_t bias = rq.shift == 0 ? 0 : INT64_MIN;  // + 2^63 modulo 2^64
  constexpr int64_t kInt32Max = INT32_MAX;
  // The high form: y * 2^l with l = max(0, 32 - s) must stay below 2^63.
  const int l = std::max(0, 32 - rq.shift);
  const int64_t high_limit = INT64_MAX >> l;  // |y| must not exceed it
  for (int g = 0; g < pk.oc_pad / 8; ++g) {
    bool narrow = !acc_in, high = true;
    for (int j = 0; j < 8; ++j) {
      const int c = g * 8 + j;
      const int at = rq.per_channel ? c : 0;
      const int64_t mul = c < out_c ? rq.mul[at] : 0;
      const int64_t add = c < out_c ? rq.add[at] : 0;
      const int64_t bound = c >= out_c ? 0
                            : acc_in   ? int64_t{1} << 31
                                       : pk.acc_bound[static_cast<std::size_t>(c)];
      // |mul| < 2^31, |add| < 2^61 and bound <= 2^31 (validate_requant,
      // validate_conv2d): no int64 step overflows.
      const int64_t mag_mul = mul < 0 ? -mul : mul, mag_add = add < 0 ? -add : add;
      narrow = narrow && mag_add <= kInt32Max && mag_mul <= kInt32Max &&
               bound * mag_mul <= kInt32Max - mag_add;
      // |y| <= bound * |mul| + |add| <= high_limit, and mul * 2^l an int32.
      high = high && bound * mag_mul <= high_limit - mag_add && (mag_mul << l) <= kInt32Max;
      table[g].mul32[j] = static_cast<int32_t>(mul);
      table[g].add32[j] = static_cast<int32_t>(add);
    }
    table[g].narrow = narrow ? 1 : 0;
    table[g].high = high ? 1 : 0;
    for (int i = 0; i < 4; ++i) {
      for (int odd = 0; odd < 2; ++odd) {
        const int c = g * 8 + 2 * i + odd;
        const int at = rq.per_channel ? c : 0;
        const int64_t mul = c < out_c ? rq.mul[at] : 0;
        const int64_t add = c < out_c ? rq.add[at] : 0;
        (odd ? table[g].mul_odd : table[g].mul_even)[i] = mul;
        (odd ? table[g].add_odd : table[g].add_even)[i] =
            static_cast<int64_t>(static_cast<uint64_t>(add) ^ static_cast<uint64_t>(bias));
        // Exact products when `high` (mul * 2^l < 2^31, |add| * 2^l < 2^63).
        (odd ? table[g].hmul_odd : table[g].hmul_even)[i] = high ? mul * (int64_t{1} << l) : 0;
        (odd ? table[g].hadd_odd : table[g].hadd_even)[i] = high ? add * (int64_t{1} << l) : 0;
      }
    }
  }
}

// Whether pk.requant_table was built for this call's requantization.
bool prepared_for(const PackedConv2d& pk, const Conv2dData& d) {
  const RequantView &a = pk.requant, &b = d.rq;
  return !pk.requant_table.empty() && pk.requant_acc_in == (d.acc_in != nullptr) &&
         a.mul == b.mul && a.add == b.add && a.shift == b.shift && a.lo == b.lo && a.hi == b.hi &&
         a.per_channel == b.per_channel && a.minus_one == b.minus_one;
}

template <DType Out>
WREN_AVX2_INLINE Epilogue make_epilogue(const PackedConv2d& pk, const Conv2dData& d,
                                        RequantGroup* table) {
  Epilogue e{};
  e.out_c = pk.params.out_c;
  e.acc_in = d.acc_in;
  e.out = d.out;
  if constexpr (Out != DType::i32) {
    if (prepared_for(pk, d)) {
      e.table = reinterpret_cast<const RequantGroup*>(pk.requant_table.data());
    } else {
      fill_table(pk, d.rq, d.acc_in != nullptr, table);
      e.table = table;
    }
    constexpr int32_t tmin = Out == DType::i8 ? -128 : 0, tmax = Out == DType::i8 ? 127 : 255;
    const int64_t lo = std::clamp(d.rq.lo, tmin, tmax), hi = std::clamp(d.rq.hi, tmin, tmax);
    const int64_t bias = d.rq.shift == 0 ? 0 : int64_t{1} << (63 - d.rq.shift);
    e.shift = _mm_cvtsi32_si128(d.rq.shift);
    e.lo = _mm256_set1_epi64x(lo + bias);
    e.hi = _mm256_set1_epi64x(hi + bias);
    e.bias = _mm256_set1_epi32(static_cast<int32_t>(static_cast<uint32_t>(bias)));
    e.lo32 = _mm256_set1_epi32(static_cast<int32_t>(lo));
    e.hi32 = _mm256_set1_epi32(static_cast<int32_t>(hi));
    e.shift_high = _mm_cvtsi32_si128(std::max(0, d.rq.shift - 32));
    e.bare = d.rq.shift <= 32 && lo == tmin && hi == tmax;
  }
  return e;
}

// Column layout: pixels run across output rows, each unfolded into its column.
template <class T, DType Out, bool kAccIn>
WREN_AVX2 void run_columns(const KernelCtx& ctx, const PackedConv2d& pk, const Conv2dData& d,
                           Range pixels) {
  const Conv2dParams p = logical_params(pk);
  const int copies = pk.in_copies;
  const T* in = static_cast<const T*>(d.in);
  const T* in_end = in + static_cast<std::size_t>(p.in_h) * p.in_w * pk.params.in_c;
  std::byte* scratch = ctx.scratch.data();
  int16_t* cols[2] = {reinterpret_cast<int16_t*>(scratch),
                      reinterpret_cast<int16_t*>(scratch + block_bytes(pk))};
  const std::size_t col_elems = column_elems(pk);
  const Epilogue e =
      make_epilogue<Out>(pk, d, reinterpret_cast<RequantGroup*>(scratch + 2 * block_bytes(pk)));
  // No clearing: the k..k4 tail of a column may hold any int16 (a vector
  // overrun or an earlier call's data), its weights are 0.
  const int first = pixels.begin, last = pixels.end;
  const std::size_t block_stride = static_cast<std::size_t>(pk.k4) * kLanes;
  DotShape shape{};
  shape.group[0] = DotRuns{nullptr, 1, pk.k4 / 2, 0, col_elems * sizeof(int16_t)};
  int which = 0;
  unfold_block(p, in, in_end, copies, first, std::min(kPixels, last - first), col_elems, cols[0]);
  for (int pix = first; pix < last; pix += kPixels, which ^= 1) {
    const int n_pix = std::min(kPixels, last - pix);
    if (pix + kPixels < last)
      unfold_block(p, in, in_end, copies, pix + kPixels, std::min(kPixels, last - pix - kPixels),
                   col_elems, cols[which ^ 1]);
    const std::size_t index0 = static_cast<std::size_t>(pix) * p.out_c;
    shape.group[0].start = cols[which];
    for (int o0 = 0; o0 < p.out_c; o0 += kLanes) {
      block<Out, kAccIn>(shape, pk.weights16.data() + (o0 / kLanes) * block_stride, n_pix, o0,
                         std::min(kLanes, p.out_c - o0), index0 + o0, e);
    }
  }
}

// Row layout: for each output row, its k_h input rows widened once to int16
// with the padding as zeros; pixel ox's window in kernel row ky starts at
// element ox * stride_w * in_c of unfolded row ky, so the products read the
// rows in place (no column per pixel). Blocks stay inside an output row.
template <class T>
WREN_AVX2_INLINE void unfold_rows(const Conv2dParams& p, const T* in, const T* in_end, int copies,
                                  int oy, std::size_t row_elems, int16_t* dst) {
  const std::size_t lead = static_cast<std::size_t>(p.pad_left) * p.in_c;
  const std::size_t body = static_cast<std::size_t>(p.in_w) * p.in_c;
  for (int ky = 0; ky < p.k_h; ++ky, dst += row_elems) {
    const int iy = oy * p.stride_h + ky - p.pad_top;
    if (iy < 0 || iy >= p.in_h) {
      zero16(dst, row_elems);
      continue;
    }
    if (lead > 0) zero16(dst, lead);
    widen_run(in + static_cast<std::size_t>(iy) * body * copies, body, dst + lead, in_end, copies);
    if (lead + body < row_elems) zero16(dst + lead + body, row_elems - lead - body);
  }
}

// dst[2x] = a[x], dst[2x + 1] = b[x] for x < n (n a multiple of 16): the
// taps of two kernel rows side by side, so one int16 pair holds a tap of each.
WREN_AVX2_INLINE void interleave_rows(const int16_t* a, const int16_t* b, std::size_t n,
                                      int16_t* dst) {
  for (std::size_t x = 0; x < n; x += 16, dst += 32) {
    const __m256i va = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + x));
    const __m256i vb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + x));
    const __m256i lo = _mm256_unpacklo_epi16(va, vb), hi = _mm256_unpackhi_epi16(va, vb);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), _mm256_permute2x128_si256(lo, hi, 0x20));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 16),
                        _mm256_permute2x128_si256(lo, hi, 0x31));
  }
}

template <class T, DType Out, bool kAccIn>
WREN_AVX2 void run_rows(const KernelCtx& ctx, const PackedConv2d& pk, const Conv2dData& d,
                        Range pixels) {
  const Conv2dParams p = logical_params(pk);
  const T* in = static_cast<const T*>(d.in);
  const T* in_end = in + static_cast<std::size_t>(p.in_h) * p.in_w * pk.params.in_c;
  std::byte* scratch = ctx.scratch.data();
  auto* rows = reinterpret_cast<int16_t*>(scratch);
  const std::size_t row_elems = unfolded_row_elems(pk);
  int16_t* pairs = rows + static_cast<std::size_t>(p.k_h) * row_elems + kTail;
  const Epilogue e =
      make_epilogue<Out>(pk, d, reinterpret_cast<RequantGroup*>(scratch + rows_bytes(pk)));
  const auto pixel_elems = static_cast<std::size_t>(p.stride_w) * p.in_c;
  const int paired = 2 * pk.row_pairs;
  DotShape shape{};
  shape.group[0] = DotRuns{pairs, pk.row_pairs, p.k_w * p.in_c, 2 * row_elems,
                           2 * pixel_elems * sizeof(int16_t)};
  shape.group[1] = DotRuns{rows + paired * row_elems, p.k_h - paired, pk.row_taps / 2, row_elems,
                           pixel_elems * sizeof(int16_t)};
  const std::size_t block_stride = (static_cast<std::size_t>(pk.row_pairs) * p.k_w * p.in_c * 2 +
                                    static_cast<std::size_t>(p.k_h - paired) * pk.row_taps) *
                                   kLanes;
  for (int pix = pixels.begin; pix < pixels.end;) {
    const int oy = pix / p.out_w;
    const int row_end = std::min(pixels.end, (oy + 1) * p.out_w);
    unfold_rows(p, in, in_end, pk.in_copies, oy, row_elems, rows);
    for (int j = 0; j < pk.row_pairs; ++j) {
      interleave_rows(rows + 2 * j * row_elems, rows + (2 * j + 1) * row_elems, row_elems,
                      pairs + 2 * j * row_elems);
    }
    for (int n_pix = 0; pix < row_end; pix += n_pix) {
      n_pix = std::min(kPixels, row_end - pix);
      const std::size_t first = static_cast<std::size_t>(pix - oy * p.out_w) * pixel_elems;
      shape.group[0].start = pairs + 2 * first;
      shape.group[1].start = rows + paired * row_elems + first;
      const std::size_t index0 = static_cast<std::size_t>(pix) * p.out_c;
      for (int o0 = 0; o0 < p.out_c; o0 += kLanes) {
        block<Out, kAccIn>(shape, pk.weights16.data() + (o0 / kLanes) * block_stride, n_pix, o0,
                           std::min(kLanes, p.out_c - o0), index0 + o0, e);
      }
    }
  }
}

template <class T, DType Out, bool kAccIn>
void run(const KernelCtx& ctx, const PackedConv2d& pk, const Conv2dData& d, Range pixels) {
  if (pk.row_taps > 0) {
    run_rows<T, Out, kAccIn>(ctx, pk, d, pixels);
  } else {
    run_columns<T, Out, kAccIn>(ctx, pk, d, pixels);
  }
}

template <class T, DType Out>
void run_out(const KernelCtx& ctx, const PackedConv2d& pk, const Conv2dData& d, Range pixels) {
  if (d.acc_in) {
    run<T, Out, true>(ctx, pk, d, pixels);
  } else {
    run<T, Out, false>(ctx, pk, d, pixels);
  }
}

}  // namespace

std::size_t scratch_bytes(const PackedConv2d& packed) {
  const std::size_t products = packed.row_taps > 0 ? rows_bytes(packed) : 2 * block_bytes(packed);
  return (products + table_bytes(packed) + 63) / 64 * 64;
}

void prepare_requant(PackedConv2d& packed, const RequantView& rq, bool acc_in) {
  packed.requant_table.assign(table_bytes(packed), std::byte{0});
  fill_table(packed, rq, acc_in, reinterpret_cast<RequantGroup*>(packed.requant_table.data()));
  packed.requant = rq;
  packed.requant_acc_in = acc_in;
}

Range split_pixels(const PackedConv2d& packed, int core, int cores) {
  // Whole blocks: a block cut by a share boundary would run twice, half empty.
  const Conv2dParams& p = packed.params;
  const int per_row = packed.row_taps > 0 ? (p.out_w + kPixels - 1) / kPixels : 0;
  const int pixels = p.out_h * p.out_w;
  const int blocks = per_row > 0 ? p.out_h * per_row : (pixels + kPixels - 1) / kPixels;
  // Balanced (share c starts at block floor(c * blocks / cores)), not
  // split_range's ceil chunks: fast mode runs 8 shares on 2 threads, and 9
  // blocks (a 7x7 map) in chunks of 2 would leave 8 to the first 4 shares.
  const auto first_block = [&](int c) {
    return static_cast<int>(static_cast<int64_t>(blocks) * c / cores);
  };
  const Range r{first_block(core), first_block(core + 1)};
  const auto start = [&](int b) {
    if (per_row > 0) return b / per_row * p.out_w + b % per_row * kPixels;
    return std::min(b * kPixels, pixels);
  };
  return Range{start(r.begin), start(r.end)};
}

int repeated_input_copies(const Conv2dParams& p, const int8_t* weights_ohwi) {
  constexpr int kMaxCopies = 8;  // kernels::kMaxAddCopies
  const std::size_t n = static_cast<std::size_t>(p.out_c) * p.k_h * p.k_w * p.in_c;
  for (int k = kMaxCopies; k >= 2; --k) {
    if (p.in_c % k != 0) continue;
    bool repeated = true;
    for (std::size_t i = 0; i < n && repeated; ++i)
      repeated = weights_ohwi[i] == weights_ohwi[i - i % static_cast<std::size_t>(k)];
    if (repeated) return k;
  }
  return 1;
}

Conv2dParams logical_params(const PackedConv2d& packed) {
  Conv2dParams p = packed.params;
  p.in_c /= packed.in_copies;
  return p;
}

bool use_row_layout(const Conv2dParams& p) {
  return p.in_c * p.k_w <= kMaxRowLayoutTaps && p.out_w >= kPixels;
}

void conv2d_pixels(const KernelCtx& ctx, const PackedConv2d& packed, const Conv2dData& d,
                   Range pixels) {
  kernels::detail::with_input_type(packed.params.in_type, [&]<class T>() {
    switch (packed.params.out_type) {
      case DType::i32: run_out<T, DType::i32>(ctx, packed, d, pixels); return;
      case DType::i8: run_out<T, DType::i8>(ctx, packed, d, pixels); return;
      case DType::u8: break;
    }
    run_out<T, DType::u8>(ctx, packed, d, pixels);
  });
}

}  // namespace wren::kernels::host::avx2
