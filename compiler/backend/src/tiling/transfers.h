// DMA transfers between an HWC activation (or a flat constant) in L2 and a
// dense tile buffer in L1, in the plan's Transfer form.
#pragma once

#include <cstdint>

#include "wren/backend/cycle_model.h"

namespace wren::backend::tiling {

// Drops unit dimensions and folds contiguous ones, so that a dense copy is 1-D.
Transfer make_transfer(MemLevel src_level, uint64_t src, MemLevel dst_level, uint64_t dst,
                       uint64_t inner, uint64_t c1, uint64_t ss1, uint64_t ds1, uint64_t c2,
                       uint64_t ss2, uint64_t ds2);

// A dense [rows][cols][chs] region of an HWC tensor [h][w][c].
struct Region {
  int row = 0, rows = 0, col = 0, cols = 0, ch = 0, chs = 0;
};

// The region of the tensor at `base` (w columns, c channels, elem bytes each)
// into a dense L1 buffer, and back.
Transfer l2_to_l1(uint32_t base, int w, int c, int elem, const Region& r, uint32_t l1);
Transfer l1_to_l2(uint32_t l1, uint32_t base, int w, int c, int elem, const Region& r);

Transfer l2_to_l1_flat(uint64_t src, uint32_t l1, uint64_t bytes);

}  // namespace wren::backend::tiling
