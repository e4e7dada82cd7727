// Average pooling: window sums requantized with a RequantView (the divisor
// is in its multiplier and shift). Reference and row-split variant.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

#include "kernel_common.h"
#include "pool_window.h"
#include "wren/kernels/parallel_split.h"
#include "wren/kernels/pool.h"

namespace wren::kernels {
namespace {

template <class T>
void avgpool_ref_typed(const Pool2dParams& p, const RequantView& rq, const T* in, void* out) {
  const detail::OutputStore store{p.out_type, rq, out};
  for (int oy = 0; oy < p.out_h; ++oy) {
    for (int ox = 0; ox < p.out_w; ++ox) {
      for (int c = 0; c < p.c; ++c) {
        int32_t sum = 0;
        for (int ky = 0; ky < p.k_h; ++ky) {
          for (int kx = 0; kx < p.k_w; ++kx) {
            const int iy = oy * p.stride_h + ky - p.pad_top;
            const int ix = ox * p.stride_w + kx - p.pad_left;
            if (iy < 0 || iy >= p.in_h || ix < 0 || ix >= p.in_w) continue;
            sum += in[(static_cast<std::size_t>(iy) * p.in_w + ix) * p.c + c];
          }
        }
        store((static_cast<std::size_t>(oy) * p.out_w + ox) * p.c + c, sum, c);
      }
    }
  }
}

// Channel sums of the clipped window accumulate in a per-pixel int32 row;
// kept on the stack in blocks so the kernel needs no scratch.
template <class T>
void avgpool_rows(const Pool2dParams& p, const RequantView& rq, Range rows, const T* in,
                  void* out) {
  constexpr int kBlock = 64;
  int32_t sums[kBlock];
  const detail::OutputStore store{p.out_type, rq, out};
  for (int oy = rows.begin; oy < rows.end; ++oy) {
    for (int ox = 0; ox < p.out_w; ++ox) {
      const auto [y0, y1, x0, x1] = detail::clipped_window(p, oy, ox);
      const std::size_t base = (static_cast<std::size_t>(oy) * p.out_w + ox) * p.c;
      for (int c0 = 0; c0 < p.c; c0 += kBlock) {
        const int n = std::min(kBlock, p.c - c0);
        std::fill(sums, sums + n, 0);
        for (int iy = y0; iy < y1; ++iy) {
          for (int ix = x0; ix < x1; ++ix) {
            const T* src = in + (static_cast<std::size_t>(iy) * p.in_w + ix) * p.c + c0;
            for (int c = 0; c < n; ++c) sums[c] += src[c];
          }
        }
        for (int c = 0; c < n; ++c) store(base + c0 + c, sums[c], c0 + c);
      }
    }
  }
}

}  // namespace

void avgpool_ref(const Pool2dParams& p, const RequantView& rq, const void* in, void* out) {
  detail::with_input_type(
      p.in_type, [&]<class T>() { avgpool_ref_typed<T>(p, rq, static_cast<const T*>(in), out); });
}

void avgpool_ho(const KernelCtx& ctx, const Pool2dParams& p, const RequantView& rq, const void* in,
                void* out) {
  const Range rows = split_range(p.out_h, ctx.core_id, ctx.num_cores);
  detail::with_input_type(
      p.in_type, [&]<class T>() { avgpool_rows<T>(p, rq, rows, static_cast<const T*>(in), out); });
}

}  // namespace wren::kernels
