#include "float_im2col.h"

#include <algorithm>

namespace wren::frontend {

FloatRowMatrix im2col(const kernels::Conv2dParams& p, std::span<const float> in, int group) {
  const int ig = p.in_c_per_group();
  FloatRowMatrix cols = FloatRowMatrix::Zero(p.out_h * p.out_w, p.k_h * p.k_w * ig);
  for (int y = 0; y < p.out_h; ++y)
    for (int x = 0; x < p.out_w; ++x) {
      float* row = cols.row(y * p.out_w + x).data();
      for (int ky = 0; ky < p.k_h; ++ky) {
        const int iy = y * p.stride_h + ky - p.pad_top;
        if (iy < 0 || iy >= p.in_h) continue;
        for (int kx = 0; kx < p.k_w; ++kx) {
          const int ix = x * p.stride_w + kx - p.pad_left;
          if (ix < 0 || ix >= p.in_w) continue;
          const float* src =
              &in[(static_cast<std::size_t>(iy) * p.in_w + ix) * p.in_c + group * ig];
          std::copy(src, src + ig, row + (ky * p.k_w + kx) * ig);
        }
      }
    }
  return cols;
}

}  // namespace wren::frontend
