// Fused convolution + copies + max pooling: the oracle and the channel-split
// cluster kernel.
#include "wren/kernels/conv2d_maxpool.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "kernel_common.h"
#include "pool_window.h"
#include "wren/kernels/parallel_split.h"

namespace wren::kernels {
namespace {

constexpr int kMaxCopies = 64;

constexpr int floor_div(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// Pooled outputs [first, last] along one axis whose windows hold map index i.
struct Reach {
  int first, last;
};
constexpr Reach reach(int i, int pad, int k, int stride, int out) {
  return {std::max(0, floor_div(i + pad - k, stride) + 1),
          std::min(out - 1, floor_div(i + pad, stride))};
}

template <class In, class Out>
void maxpool_co_typed(const KernelCtx& ctx, const Conv2dMaxpoolParams& p,
                      const Conv2dMaxpoolData& d) {
  const Conv2dParams& cv = p.conv;
  const Pool2dParams& pl = p.pool;
  const Range ch = split_range(cv.out_c, ctx.core_id, ctx.num_cores);
  if (ch.empty()) return;
  const int k = p.copies;
  const auto oc = static_cast<std::size_t>(p.out_channels());
  const int window = cv.k_h * cv.k_w * cv.in_c;
  auto* col = reinterpret_cast<int16_t*>(ctx.scratch.data());
  const auto* in = static_cast<const In*>(d.in);
  auto* out = static_cast<Out*>(d.out);
  const std::size_t q0 = static_cast<std::size_t>(ch.begin) * k;
  const std::size_t q1 = static_cast<std::size_t>(ch.end) * k;
  for (std::size_t pix = 0; pix < static_cast<std::size_t>(pl.out_h) * pl.out_w; ++pix)
    std::fill(out + pix * oc + q0, out + pix * oc + q1, std::numeric_limits<Out>::lowest());
  const int32_t lo = dtype_min(cv.out_type), hi = dtype_max(cv.out_type);
  for (int y = 0; y < cv.out_h; ++y) {
    const Reach ry = reach(y, pl.pad_top, pl.k_h, pl.stride_h, pl.out_h);
    if (ry.first > ry.last) continue;  // a row no window reads
    for (int x = 0; x < cv.out_w; ++x) {
      const Reach rx = reach(x, pl.pad_left, pl.k_w, pl.stride_w, pl.out_w);
      if (rx.first > rx.last) continue;
      int16_t* c_ptr = col;
      for (int ky = 0; ky < cv.k_h; ++ky) {
        const int iy = y * cv.stride_h + ky - cv.pad_top;
        for (int kx = 0; kx < cv.k_w; ++kx, c_ptr += cv.in_c) {
          const int ix = x * cv.stride_w + kx - cv.pad_left;
          if (iy < 0 || iy >= cv.in_h || ix < 0 || ix >= cv.in_w) {
            std::fill(c_ptr, c_ptr + cv.in_c, int16_t{0});
            continue;
          }
          const In* src = in + (static_cast<std::size_t>(iy) * cv.in_w + ix) * cv.in_c;
          std::copy(src, src + cv.in_c, c_ptr);
        }
      }
      for (int c = ch.begin; c < ch.end; ++c) {
        const int8_t* w = d.weights + static_cast<std::size_t>(c) * window;
        int32_t acc = 0;
        for (int i = 0; i < window; ++i) acc += int32_t{col[i]} * w[i];
        for (int j = 0; j < k; ++j) {
          const int q = c * k + j;
          const auto v = static_cast<Out>(detail::saturate(d.rq.apply(acc, q), lo, hi));
          for (int py = ry.first; py <= ry.last; ++py) {
            for (int px = rx.first; px <= rx.last; ++px) {
              Out& o = out[(static_cast<std::size_t>(py) * pl.out_w + px) * oc + q];
              o = std::max(o, v);
            }
          }
        }
      }
    }
  }
}

template <class Out>
void from_acc_typed(const KernelCtx& ctx, const Conv2dMaxpoolParams& p, const int32_t* acc,
                    const RequantView& rq, Out* out) {
  const Pool2dParams& pl = p.pool;
  const int oc = p.conv.out_c, k = p.copies;
  const int32_t lo = dtype_min(p.conv.out_type), hi = dtype_max(p.conv.out_type);
  bool monotonic = true;
  for (int q = 0; q < (rq.per_channel ? oc * k : 1); ++q) monotonic = monotonic && rq.mul[q] >= 0;
  const auto store = [&](int64_t a, int q) {
    return static_cast<Out>(detail::saturate(rq.apply(a, q), lo, hi));
  };
  const Range rows = split_range(pl.out_h, ctx.core_id, ctx.num_cores);
  std::vector<int32_t> m(static_cast<std::size_t>(oc));
  for (int py = rows.begin; py < rows.end; ++py) {
    for (int px = 0; px < pl.out_w; ++px) {
      const auto [y0, y1, x0, x1] = detail::clipped_window(pl, py, px);
      Out* o = out + (static_cast<std::size_t>(py) * pl.out_w + px) * oc * k;
      if (monotonic) {
        // Channels innermost: contiguous in the map, vectorized.
        std::fill(m.begin(), m.end(), INT32_MIN);
        for (int y = y0; y < y1; ++y) {
          for (int x = x0; x < x1; ++x) {
            const int32_t* a = acc + (static_cast<std::size_t>(y) * p.conv.out_w + x) * oc;
            for (int c = 0; c < oc; ++c) m[c] = std::max(m[c], a[c]);
          }
        }
        for (int c = 0; c < oc; ++c)
          for (int j = 0; j < k; ++j) o[c * k + j] = store(m[c], c * k + j);
        continue;
      }
      for (int c = 0; c < oc; ++c) {
        for (int j = 0; j < k; ++j) {
          Out m = std::numeric_limits<Out>::lowest();
          for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
              m = std::max(m, store(acc[(static_cast<std::size_t>(y) * p.conv.out_w + x) * oc + c],
                                    c * k + j));
          o[c * k + j] = m;
        }
      }
    }
  }
}

template <class Fn>
void with_types(const Conv2dMaxpoolParams& p, Fn&& fn) {
  detail::with_input_type(p.conv.in_type, [&]<class In>() {
    if (p.conv.out_type == DType::i8) {
      fn.template operator()<In, int8_t>();
    } else {
      fn.template operator()<In, uint8_t>();
    }
  });
}

}  // namespace

std::string validate_conv2d_maxpool(const Conv2dMaxpoolParams& p) {
  if (auto e = validate_conv2d(p.conv); !e.empty()) return "conv2d_maxpool: " + e;
  if (auto e = validate_maxpool(p.pool); !e.empty()) return "conv2d_maxpool: " + e;
  if (p.conv.groups != 1)
    return "conv2d_maxpool groups must be 1, got " + std::to_string(p.conv.groups);
  if (p.conv.out_type != DType::u8 && p.conv.out_type != DType::i8) {
    return std::string("conv2d_maxpool output type must be u8 or i8, got ") +
           dtype_name(p.conv.out_type);
  }
  if (p.copies < 1 || p.copies > kMaxCopies) {
    return "conv2d_maxpool copies " + std::to_string(p.copies) + " outside 1.." +
           std::to_string(kMaxCopies);
  }
  if (p.pool.in_h != p.conv.out_h || p.pool.in_w != p.conv.out_w || p.pool.c != p.out_channels() ||
      p.pool.in_type != p.conv.out_type) {
    return "conv2d_maxpool pool input " + std::to_string(p.pool.in_h) + "x" +
           std::to_string(p.pool.in_w) + "x" + std::to_string(p.pool.c) + " " +
           dtype_name(p.pool.in_type) + " must be the conv map " + std::to_string(p.conv.out_h) +
           "x" + std::to_string(p.conv.out_w) + "x" + std::to_string(p.out_channels()) + " " +
           dtype_name(p.conv.out_type);
  }
  return {};
}

void conv2d_maxpool_ref(const Conv2dMaxpoolParams& p, const Conv2dMaxpoolData& d) {
  Conv2dParams raw = p.conv;
  raw.out_type = DType::i32;
  const std::size_t pixels = static_cast<std::size_t>(raw.out_h) * raw.out_w;
  std::vector<int32_t> acc(pixels * static_cast<std::size_t>(raw.out_c));
  Conv2dData cd;
  cd.in = d.in;
  cd.weights = d.weights;
  cd.out = acc.data();
  conv2d_ref(raw, cd);
  const auto oc = static_cast<std::size_t>(p.out_channels());
  const auto k = static_cast<std::size_t>(p.copies);
  std::vector<uint8_t> map(pixels * oc);
  const detail::OutputStore store{p.conv.out_type, d.rq, map.data()};
  for (std::size_t i = 0; i < pixels * oc; ++i)
    store(i, acc[i / oc * static_cast<std::size_t>(raw.out_c) + i % oc / k],
          static_cast<int>(i % oc));
  maxpool_ref(p.pool, map.data(), d.out);
}

void conv2d_maxpool_co(const KernelCtx& ctx, const Conv2dMaxpoolParams& p,
                       const Conv2dMaxpoolData& d) {
  with_types(p, [&]<class In, class Out>() { maxpool_co_typed<In, Out>(ctx, p, d); });
}

void conv2d_maxpool_from_acc_ho(const KernelCtx& ctx, const Conv2dMaxpoolParams& p,
                                const int32_t* acc, const RequantView& rq, void* out) {
  if (p.conv.out_type == DType::i8) {
    from_acc_typed(ctx, p, acc, rq, static_cast<int8_t*>(out));
  } else {
    from_acc_typed(ctx, p, acc, rq, static_cast<uint8_t*>(out));
  }
}

std::size_t conv2d_maxpool_scratch_bytes(const Conv2dMaxpoolParams& p) {
  return static_cast<std::size_t>(p.conv.k_h) * p.conv.k_w * p.conv.in_c * sizeof(int16_t);
}

}  // namespace wren::kernels
