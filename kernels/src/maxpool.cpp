// Max pooling: the reference over the whole map and the row-split variant
// (portable, or AVX2 over 32 channels at a time).
#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "kernel_common.h"
#include "pool_window.h"
#include "wren/kernels/parallel_split.h"
#include "wren/kernels/pool.h"

namespace wren::kernels {
namespace {

template <class T>
void maxpool_ref_typed(const Pool2dParams& p, const T* in, T* out) {
  for (int oy = 0; oy < p.out_h; ++oy) {
    for (int ox = 0; ox < p.out_w; ++ox) {
      for (int c = 0; c < p.c; ++c) {
        int32_t best = INT32_MIN;
        for (int ky = 0; ky < p.k_h; ++ky) {
          for (int kx = 0; kx < p.k_w; ++kx) {
            const int iy = oy * p.stride_h + ky - p.pad_top;
            const int ix = ox * p.stride_w + kx - p.pad_left;
            if (iy < 0 || iy >= p.in_h || ix < 0 || ix >= p.in_w) continue;
            best =
                std::max<int32_t>(best, in[(static_cast<std::size_t>(iy) * p.in_w + ix) * p.c + c]);
          }
        }
        out[(static_cast<std::size_t>(oy) * p.out_w + ox) * p.c + c] = static_cast<T>(best);
      }
    }
  }
}

// Rows [rows.begin, rows.end): the window is clipped once per pixel and the
// channel loop is innermost, contiguous in both input and output.
template <class T>
void maxpool_rows(const Pool2dParams& p, Range rows, const T* in, T* out) {
  for (int oy = rows.begin; oy < rows.end; ++oy) {
    for (int ox = 0; ox < p.out_w; ++ox) {
      const auto [y0, y1, x0, x1] = detail::clipped_window(p, oy, ox);
      T* o = out + (static_cast<std::size_t>(oy) * p.out_w + ox) * p.c;
      const T* first = in + (static_cast<std::size_t>(y0) * p.in_w + x0) * p.c;
      std::copy(first, first + p.c, o);
      for (int iy = y0; iy < y1; ++iy) {
        for (int ix = x0; ix < x1; ++ix) {
          const T* src = in + (static_cast<std::size_t>(iy) * p.in_w + ix) * p.c;
          for (int c = 0; c < p.c; ++c) o[c] = std::max(o[c], src[c]);
        }
      }
    }
  }
}

template <class T>
__attribute__((target("avx2"))) inline __m256i max32(__m256i a, __m256i b) {
  return std::is_signed_v<T> ? _mm256_max_epi8(a, b) : _mm256_max_epu8(a, b);
}

template <class T>
__attribute__((target("avx2"))) inline __m128i max16(__m128i a, __m128i b) {
  return std::is_signed_v<T> ? _mm_max_epi8(a, b) : _mm_max_epu8(a, b);
}

// maxpool_rows with the channel loop in 32- and 16-byte vectors, the last
// c % 16 channels scalar; the window is visited in the same order.
template <class T>
__attribute__((target("avx2"))) void maxpool_rows_avx2(const Pool2dParams& p, Range rows,
                                                       const T* in, T* out) {
  const std::size_t row_stride = static_cast<std::size_t>(p.in_w) * p.c;
  for (int oy = rows.begin; oy < rows.end; ++oy) {
    for (int ox = 0; ox < p.out_w; ++ox) {
      const auto [y0, y1, x0, x1] = detail::clipped_window(p, oy, ox);
      T* o = out + (static_cast<std::size_t>(oy) * p.out_w + ox) * p.c;
      const T* first = in + (static_cast<std::size_t>(y0) * p.in_w + x0) * p.c;
      int c = 0;
      for (; c + 32 <= p.c; c += 32) {
        __m256i m = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(first + c));
        for (int iy = y0; iy < y1; ++iy) {
          const T* src = first + (iy - y0) * row_stride + c;
          for (int ix = x0; ix < x1; ++ix, src += p.c)
            m = max32<T>(m, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src)));
        }
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + c), m);
      }
      for (; c + 16 <= p.c; c += 16) {
        __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(first + c));
        for (int iy = y0; iy < y1; ++iy) {
          const T* src = first + (iy - y0) * row_stride + c;
          for (int ix = x0; ix < x1; ++ix, src += p.c)
            m = max16<T>(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(src)));
        }
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o + c), m);
      }
      for (; c < p.c; ++c) {
        T m = first[c];
        for (int iy = y0; iy < y1; ++iy) {
          const T* src = first + (iy - y0) * row_stride + c;
          for (int ix = x0; ix < x1; ++ix, src += p.c) m = std::max(m, *src);
        }
        o[c] = m;
      }
    }
  }
}

}  // namespace

void maxpool_ref(const Pool2dParams& p, const void* in, void* out) {
  detail::with_input_type(p.in_type, [&]<class T>() {
    maxpool_ref_typed<T>(p, static_cast<const T*>(in), static_cast<T*>(out));
  });
}

void maxpool_ho(const KernelCtx& ctx, const Pool2dParams& p, const void* in, void* out) {
  const Range rows = split_range(p.out_h, ctx.core_id, ctx.num_cores);
  if (rows.empty()) return;
  const bool avx2 = effective_isa(ctx) >= Isa::avx2;
  detail::with_input_type(p.in_type, [&]<class T>() {
    if (avx2) {
      maxpool_rows_avx2<T>(p, rows, static_cast<const T*>(in), static_cast<T*>(out));
    } else {
      maxpool_rows<T>(p, rows, static_cast<const T*>(in), static_cast<T*>(out));
    }
  });
}

}  // namespace wren::kernels
