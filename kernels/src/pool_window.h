// The input window of one pooled output pixel, clipped to the map once per
// pixel: the row-split pooling kernels (max and average, every ISA) share it.
#pragma once

#include <algorithm>

#include "wren/kernels/pool.h"

namespace wren::kernels::detail {

struct PoolWindow {
  int y0, y1;  // input rows [y0, y1)
  int x0, x1;  // input columns [x0, x1)
};

inline PoolWindow clipped_window(const Pool2dParams& p, int oy, int ox) {
  const int y = oy * p.stride_h - p.pad_top, x = ox * p.stride_w - p.pad_left;
  return {std::max(y, 0), std::min(y + p.k_h, p.in_h), std::max(x, 0), std::min(x + p.k_w, p.in_w)};
}

}  // namespace wren::kernels::detail
