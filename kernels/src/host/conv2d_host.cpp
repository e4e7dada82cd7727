// Host convolution: im2col of 8 pixels, packed weights, one inner loop per
// ISA. The inner loops are the only ISA-specific code; im2col, packing and
// the epilogue are shared, so all ISAs compute the same sums.
#include "wren/kernels/host/conv2d_host.h"

#include <immintrin.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "../kernel_common.h"
#include "conv2d_host_avx2.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels::host {
namespace {

constexpr int kPixels = 8;     // pixels per block
constexpr int kLanes = 16;     // output channels per packed block
constexpr int kMaxBlocks = 2;  // packed blocks per inner-loop call (32 channels)

// acc[p][j * 16 + lane] for pixel p, packed block j of the pair.
struct Acc {
  alignas(64) int32_t v[kPixels][kMaxBlocks * kLanes];
};

// Portable inner loop (also the AVX2 body: compiled again for AVX2 below,
// where GCC vectorises it). Sums wrap modulo 2^32 like vpdpbusd.
[[gnu::always_inline]] inline void dot_block_generic(const uint8_t* col, int k4, const int8_t* w,
                                                     int blocks, Acc& acc) {
  const std::size_t block_stride = static_cast<std::size_t>(k4) * kLanes;
  for (int p = 0; p < kPixels; ++p) {
    const uint8_t* x = col + static_cast<std::size_t>(p) * k4;
    for (int j = 0; j < blocks; ++j) {
      const int8_t* wb = w + j * block_stride;
      uint32_t sum[kLanes] = {};
      for (int s = 0; s < k4 / 4; ++s) {
        const int8_t* ws = wb + static_cast<std::size_t>(s) * kLanes * 4;
        for (int lane = 0; lane < kLanes; ++lane) {
          uint32_t t = 0;
          for (int q = 0; q < 4; ++q) {
            t += static_cast<uint32_t>(static_cast<int32_t>(x[s * 4 + q]) * ws[lane * 4 + q]);
          }
          sum[lane] += t;
        }
      }
      for (int lane = 0; lane < kLanes; ++lane)
        acc.v[p][j * kLanes + lane] = static_cast<int32_t>(sum[lane]);
    }
  }
}

void dot_block_portable(const uint8_t* col, int k4, const int8_t* w, int blocks, Acc& acc) {
  dot_block_generic(col, k4, w, blocks, acc);
}

__attribute__((target("avx512f,avx512bw,avx512vnni"))) void dot_block_vnni(const uint8_t* col,
                                                                           int k4, const int8_t* w,
                                                                           int blocks, Acc& acc) {
  const std::size_t block_stride = static_cast<std::size_t>(k4) * kLanes;
  const int steps = k4 / 4;
  if (blocks == 2) {
    __m512i a[kPixels][2];
    for (int p = 0; p < kPixels; ++p) a[p][0] = a[p][1] = _mm512_setzero_si512();
    const int8_t* w0 = w;
    const int8_t* w1 = w + block_stride;
    for (int s = 0; s < steps; ++s) {
      const __m512i v0 = _mm512_loadu_si512(w0 + static_cast<std::size_t>(s) * 64);
      const __m512i v1 = _mm512_loadu_si512(w1 + static_cast<std::size_t>(s) * 64);
      for (int p = 0; p < kPixels; ++p) {
        int32_t x;
        std::memcpy(&x, col + static_cast<std::size_t>(p) * k4 + s * 4, 4);
        const __m512i b = _mm512_set1_epi32(x);
        a[p][0] = _mm512_dpbusd_epi32(a[p][0], b, v0);
        a[p][1] = _mm512_dpbusd_epi32(a[p][1], b, v1);
      }
    }
    for (int p = 0; p < kPixels; ++p) {
      _mm512_store_si512(acc.v[p], a[p][0]);
      _mm512_store_si512(acc.v[p] + kLanes, a[p][1]);
    }
  } else {
    __m512i a[kPixels];
    for (int p = 0; p < kPixels; ++p) a[p] = _mm512_setzero_si512();
    for (int s = 0; s < steps; ++s) {
      const __m512i v0 = _mm512_loadu_si512(w + static_cast<std::size_t>(s) * 64);
      for (int p = 0; p < kPixels; ++p) {
        int32_t x;
        std::memcpy(&x, col + static_cast<std::size_t>(p) * k4 + s * 4, 4);
        a[p] = _mm512_dpbusd_epi32(a[p], _mm512_set1_epi32(x), v0);
      }
    }
    for (int p = 0; p < kPixels; ++p) _mm512_store_si512(acc.v[p], a[p]);
  }
}

// GCC 12 reports its own _mm512_undefined_* placeholders inside the
// intrinsics as maybe-uninitialized (GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// Epilogue of channels [o_begin, o_end) of pixels 0..n_pix-1 of a block,
// AVX-512, 16 channels at a time with their requant parameters loaded once
// for all pixels: the same integer steps as the scalar epilogue (offset
// correction and partial sums added modulo 2^32, then (acc * mul + add) >>
// shift in int64 -- |mul| < 2^31, so the signed 32x32->64 multiply is exact
// -- then the clamp to [lo, hi] saturated to the storage type, which equals
// clamping and then saturating).
__attribute__((target("avx512f,avx512bw,avx512dq,avx512vl"))) void store_block_avx512(
    const Acc& acc, int n_pix, int o_begin, int o_end, const int32_t* correction,
    const int32_t* acc_in, const RequantView& rq, DType type, void* out, std::size_t base,
    std::size_t pixel_stride) {
  const bool is_u8 = type == DType::u8;
  const int32_t tmin = is_u8 ? 0 : -128, tmax = is_u8 ? 255 : 127;
  const __m512i lo = _mm512_set1_epi64(std::clamp(rq.lo, tmin, tmax));
  const __m512i hi = _mm512_set1_epi64(std::clamp(rq.hi, tmin, tmax));
  const __m128i shift = _mm_cvtsi32_si128(rq.shift);
  for (int o = o_begin; o < o_end; o += kLanes) {
    const int n = std::min(kLanes, o_end - o);
    const __mmask16 m16 = static_cast<__mmask16>((1u << n) - 1u);
    const __m512i corr =
        correction ? _mm512_maskz_loadu_epi32(m16, correction + o) : _mm512_setzero_si512();
    __m512i mul[2] = {}, add[2] = {};
    for (int h = 0; h < 2 && type != DType::i32; ++h) {
      const int first = h * 8;
      const __mmask8 m8 =
          static_cast<__mmask8>(n > first ? ((1u << std::min(8, n - first)) - 1u) : 0u);
      mul[h] = rq.per_channel ? _mm512_maskz_loadu_epi64(m8, rq.mul + o + first)
                              : _mm512_set1_epi64(rq.mul[0]);
      add[h] = rq.per_channel ? _mm512_maskz_loadu_epi64(m8, rq.add + o + first)
                              : _mm512_set1_epi64(rq.add[0]);
    }
    for (int q = 0; q < n_pix; ++q) {
      const std::size_t index = base + static_cast<std::size_t>(q) * pixel_stride + o;
      __m512i v = _mm512_add_epi32(_mm512_loadu_si512(&acc.v[q][o - o_begin]), corr);
      if (acc_in) v = _mm512_add_epi32(v, _mm512_maskz_loadu_epi32(m16, acc_in + index));
      if (type == DType::i32) {
        _mm512_mask_storeu_epi32(static_cast<int32_t*>(out) + index, m16, v);
        continue;
      }
      __m128i bytes[2];
      for (int h = 0; h < 2; ++h) {
        const __m512i x = _mm512_cvtepi32_epi64(h == 0 ? _mm512_castsi512_si256(v)
                                                       : _mm512_extracti64x4_epi64(v, 1));
        __m512i y = _mm512_sra_epi64(_mm512_add_epi64(_mm512_mul_epi32(x, mul[h]), add[h]), shift);
        y = _mm512_min_epi64(_mm512_max_epi64(y, lo), hi);
        bytes[h] = _mm512_cvtepi64_epi8(y);
      }
      _mm_mask_storeu_epi8(static_cast<uint8_t*>(out) + index, m16,
                           _mm_unpacklo_epi64(bytes[0], bytes[1]));
    }
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

using DotFn = void (*)(const uint8_t*, int, const int8_t*, int, Acc&);

DotFn dot_function(Isa isa) {
  switch (isa) {
    case Isa::avx512_vnni: return dot_block_vnni;
    case Isa::avx2: break;  // its own loop (conv2d_host_avx2.cpp)
    case Isa::portable: break;
  }
  return dot_block_portable;
}

std::size_t col_bytes(const PackedConv2d& pk) {
  return static_cast<std::size_t>(kPixels) * pk.k4;
}

// One column buffer, rounded to whole cache lines.
std::size_t col_stride_bytes(const PackedConv2d& pk) {
  return (col_bytes(pk) + 63) / 64 * 64;
}

// Unfolds pixel (oy, ox) into k4 unsigned bytes: x (u8) or x + 128 (i8),
// padding as the image of zero, the k..k4 tail as 0 (its weights are 0).
template <class T>
void unfold_pixel(const PackedConv2d& pk, const T* in, int oy, int ox, uint8_t* dst) {
  const Conv2dParams& p = pk.params;
  constexpr bool is_signed = std::is_same_v<T, int8_t>;
  const uint8_t pad = is_signed ? 0x80 : 0x00;
  const std::size_t run = static_cast<std::size_t>(p.in_c);
  // Window columns inside the input: consecutive taps of a row are
  // consecutive pixels of the input row, so each row is one copy.
  const int ix0 = ox * p.stride_w - p.pad_left;
  const int kx_begin = std::max(0, -ix0);
  const int kx_end = std::min(p.k_w, p.in_w - ix0);
  const std::size_t row_bytes = run * static_cast<std::size_t>(p.k_w);
  if (row_bytes <= 8 && kx_begin == 0 && kx_end == p.k_w) {
    // Short rows of a window inside the input horizontally (the 5x5 one-
    // channel first layer): one 8-byte move per row when its excess lands on
    // the following rows' bytes of this column, written right after; other
    // rows, and rows whose 8-byte read would leave the input, exactly.
    // Locals: the byte stores below may alias anything, p's fields included.
    const int k_h = p.k_h, in_h = p.in_h, iy0 = oy * p.stride_h - p.pad_top;
    const std::size_t row_stride = static_cast<std::size_t>(p.in_w) * p.in_c;
    const std::size_t k = static_cast<std::size_t>(pk.k);
    const auto stride = static_cast<std::ptrdiff_t>(row_stride);
    const std::ptrdiff_t in_len = static_cast<std::ptrdiff_t>(in_h) * stride;
    // Offsets, not pointers: a row above the input has a negative offset.
    std::ptrdiff_t off = static_cast<std::ptrdiff_t>(iy0) * stride + ix0 * p.in_c;
    constexpr uint64_t kFlip = is_signed ? 0x8080808080808080ull : 0;
    std::size_t at = 0;
    for (int ky = 0; ky < k_h; ++ky, at += row_bytes, off += stride) {
      const int iy = iy0 + ky;
      if (iy < 0 || iy >= in_h) {
        for (std::size_t i = 0; i < row_bytes; ++i) dst[at + i] = pad;
        continue;
      }
      const T* src = in + off;
      if (at + 8 <= k && off + 8 <= in_len) {
        uint64_t v;
        std::memcpy(&v, src, 8);
        v ^= kFlip;
        std::memcpy(dst + at, &v, 8);
      } else if constexpr (is_signed) {
        for (std::size_t i = 0; i < row_bytes; ++i)
          dst[at + i] = static_cast<uint8_t>(src[i]) ^ 0x80;
      } else {
        detail::copy_bytes(dst + at, src, row_bytes);
      }
    }
    return;
  }
  for (int ky = 0; ky < p.k_h; ++ky) {
    const int iy = oy * p.stride_h + ky - p.pad_top;
    if (iy < 0 || iy >= p.in_h || kx_end <= kx_begin) {
      std::memset(dst, pad, row_bytes);
    } else {
      const std::size_t lead = run * static_cast<std::size_t>(kx_begin);
      const std::size_t body = run * static_cast<std::size_t>(kx_end - kx_begin);
      if (lead > 0) std::memset(dst, pad, lead);
      const T* src = in + (static_cast<std::size_t>(iy) * p.in_w + ix0 + kx_begin) * p.in_c;
      uint8_t* out = dst + lead;
      if constexpr (is_signed) {
        for (std::size_t i = 0; i < body; ++i) out[i] = static_cast<uint8_t>(src[i]) ^ 0x80;
      } else {
        detail::copy_bytes(out, src, body);  // no libc call for short rows
      }
      if (lead + body < row_bytes) std::memset(out + body, pad, row_bytes - lead - body);
    }
    dst += row_bytes;
  }
  // dst[k, k4) stays 0 from run_rows' initial clear: nothing writes there.
}

template <class T>
void run_rows(const KernelCtx& ctx, const PackedConv2d& pk, const Conv2dData& d, Range rows) {
  const Conv2dParams& p = pk.params;
  const T* in = static_cast<const T*>(d.in);
  uint8_t* col = reinterpret_cast<uint8_t*>(ctx.scratch.data());
  const DotFn dot = dot_function(pk.isa);
  const detail::OutputStore store{p.out_type, d.rq, d.out};
  const bool offset = std::is_same_v<T, int8_t>;
  const std::size_t block_stride = static_cast<std::size_t>(pk.k4) * kLanes;
  const int n_blocks = pk.oc_pad / kLanes;
  // Two column buffers: block i + 1 is unfolded before block i is
  // multiplied, so the dot products do not read bytes stored just before
  // (the short rows' overlapping stores cannot be forwarded to wider loads).
  uint8_t* cols[2] = {col, col + col_stride_bytes(pk)};
  std::memset(col, 0, 2 * col_stride_bytes(pk));
  const auto unfold_block = [&](int oy, int ox0, uint8_t* dst) {
    const int n_pix = std::min(kPixels, p.out_w - ox0);
    for (int q = 0; q < n_pix; ++q)
      unfold_pixel(pk, in, oy, ox0 + q, dst + static_cast<std::size_t>(q) * pk.k4);
  };
  Acc acc;
  int which = 0;
  unfold_block(rows.begin, 0, cols[0]);
  for (int oy = rows.begin; oy < rows.end; ++oy) {
    for (int ox0 = 0; ox0 < p.out_w; ox0 += kPixels, which ^= 1) {
      const int n_pix = std::min(kPixels, p.out_w - ox0);
      if (ox0 + kPixels < p.out_w) {
        unfold_block(oy, ox0 + kPixels, cols[which ^ 1]);
      } else if (oy + 1 < rows.end) {
        unfold_block(oy + 1, 0, cols[which ^ 1]);
      }
      const uint8_t* col_now = cols[which];
      for (int b = 0; b < n_blocks; b += kMaxBlocks) {
        const int blocks = std::min(kMaxBlocks, n_blocks - b);
        const int o_begin = b * kLanes;
        const int o_end = std::min(p.out_c, (b + blocks) * kLanes);
        dot(col_now, pk.k4, pk.weights.data() + b * block_stride, blocks, acc);
        if (pk.isa == Isa::avx512_vnni && !d.rq.minus_one) {
          store_block_avx512(
              acc, n_pix, o_begin, o_end, offset ? pk.offset_correction.data() : nullptr, d.acc_in,
              d.rq, p.out_type, d.out, (static_cast<std::size_t>(oy) * p.out_w + ox0) * p.out_c,
              static_cast<std::size_t>(p.out_c));
          continue;
        }
        for (int q = 0; q < n_pix; ++q) {
          const std::size_t base = (static_cast<std::size_t>(oy) * p.out_w + ox0 + q) * p.out_c;
          for (int o = o_begin; o < o_end; ++o) {
            int32_t sum = acc.v[q][o - o_begin];
            if (offset)
              sum = detail::wrap_add(sum, pk.offset_correction[static_cast<std::size_t>(o)]);
            if (d.acc_in) sum = detail::wrap_add(d.acc_in[base + o], sum);
            store(base + o, sum, o);
          }
        }
      }
    }
  }
}

// Isa::avx2: int16 pairs of 16 channels, in window order (columns) or with
// every kernel row padded to an even row_taps (row layout); one tap per
// group of in_copies input channels (logical tap i is physical i * copies).
void pack_avx2(PackedConv2d& pk, const int8_t* weights_ohwi) {
  const Conv2dParams& p = pk.params;
  const int physical_k = pk.k;
  pk.in_copies = avx2::repeated_input_copies(p, weights_ohwi);
  const Conv2dParams lp = avx2::logical_params(pk);
  pk.k = lp.k_h * lp.k_w * lp.in_c;
  pk.k4 = (pk.k + 3) / 4 * 4;
  const int row = lp.k_w * lp.in_c;
  pk.row_taps = avx2::use_row_layout(lp) ? (row + 1) / 2 * 2 : 0;
  pk.row_pairs = pk.row_taps > 0 && row % 2 == 1 ? p.k_h / 2 : 0;
  const int paired = 2 * pk.row_pairs;  // kernel rows in pairs
  const int taps = pk.row_taps > 0 ? paired * row + (p.k_h - paired) * pk.row_taps : pk.k4;
  const int stride = pk.row_taps > 0 ? pk.row_taps : row;  // packed taps per unpaired kernel row
  pk.weights16.assign(static_cast<std::size_t>(pk.oc_pad) * taps, 0);
  pk.acc_bound.assign(static_cast<std::size_t>(p.out_c), 0);
  const int32_t max_input = p.in_type == DType::u8 ? 255 : 128;
  for (int o = 0; o < p.out_c; ++o) {
    const int8_t* src = weights_ohwi + static_cast<std::size_t>(o) * physical_k;
    int32_t magnitude = 0;  // <= k * 128: validate_conv2d bounds k * 255 * 128 < 2^31
    for (int i = 0; i < physical_k; ++i) magnitude += src[i] < 0 ? -src[i] : src[i];
    pk.acc_bound[static_cast<std::size_t>(o)] = magnitude * max_input;
    int16_t* block = pk.weights16.data() + static_cast<std::size_t>(o / kLanes) * taps * kLanes +
                     static_cast<std::size_t>(o % kLanes) * 2;
    for (int ky = 0; ky < p.k_h; ++ky) {
      for (int t = 0; t < row; ++t) {
        // Paired rows: step (ky / 2) * row + t, slot ky % 2.
        const int i = ky < paired ? 2 * ((ky / 2) * row + t) + ky % 2
                                  : paired * row + (ky - paired) * stride + t;
        block[static_cast<std::size_t>(i / 2) * kLanes * 2 + i % 2] =
            src[static_cast<std::size_t>(ky * row + t) * pk.in_copies];
      }
    }
  }
}

}  // namespace

bool host_conv2d_supports(const Conv2dParams& p) {
  return p.groups == 1 && (p.in_type == DType::u8 || p.in_type == DType::i8) &&
         validate_conv2d(p).empty();
}

PackedConv2d pack_conv2d(const Conv2dParams& p, const int8_t* weights_ohwi, Isa isa) {
  // Callers check these at bind time; kernels have no error channel of their own.
  if (!host_conv2d_supports(p) || !isa_supported(isa) || weights_ohwi == nullptr) {
    throw std::logic_error("pack_conv2d: unsupported convolution or ISA");
  }
  PackedConv2d pk;
  pk.params = p;
  pk.isa = isa;
  pk.k = p.k_h * p.k_w * p.in_c;
  pk.k4 = (pk.k + 3) / 4 * 4;
  pk.oc_pad = (p.out_c + kLanes - 1) / kLanes * kLanes;
  if (isa == Isa::avx2) {
    pack_avx2(pk, weights_ohwi);
    return pk;
  }
  pk.weights.assign(static_cast<std::size_t>(pk.oc_pad) * pk.k4, 0);
  pk.weight_sums.assign(static_cast<std::size_t>(p.out_c), 0);
  pk.offset_correction.assign(static_cast<std::size_t>(p.out_c), 0);
  for (int o = 0; o < p.out_c; ++o) {
    const int8_t* src = weights_ohwi + static_cast<std::size_t>(o) * pk.k;
    int8_t* block = pk.weights.data() + static_cast<std::size_t>(o / kLanes) * pk.k4 * kLanes;
    int32_t sum = 0;
    for (int i = 0; i < pk.k; ++i) {
      block[(static_cast<std::size_t>(i / 4) * kLanes + o % kLanes) * 4 + i % 4] = src[i];
      sum += src[i];
    }
    pk.weight_sums[static_cast<std::size_t>(o)] = sum;
    pk.offset_correction[static_cast<std::size_t>(o)] =
        static_cast<int32_t>(0u - static_cast<uint32_t>(sum) * 128u);
  }
  return pk;
}

void prepare_requant(PackedConv2d& packed, const RequantView& rq, bool acc_in) {
  if (packed.isa == Isa::avx2) avx2::prepare_requant(packed, rq, acc_in);
}

std::size_t host_conv2d_scratch_bytes(const PackedConv2d& packed) {
  if (packed.isa == Isa::avx2) return avx2::scratch_bytes(packed);
  return 2 * col_stride_bytes(packed);
}

void host_conv2d(const KernelCtx& ctx, const PackedConv2d& packed, const Conv2dData& d) {
  const Conv2dParams& p = packed.params;
  if (packed.isa == Isa::avx2) {
    const Range pixels = avx2::split_pixels(packed, ctx.core_id, ctx.num_cores);
    if (!pixels.empty()) avx2::conv2d_pixels(ctx, packed, d, pixels);
    return;
  }
  const Range rows = split_range(p.out_h, ctx.core_id, ctx.num_cores);
  if (rows.empty()) return;
  detail::with_input_type(packed.params.in_type,
                          [&]<class T>() { run_rows<T>(ctx, packed, d, rows); });
}

}  // namespace wren::kernels::host
