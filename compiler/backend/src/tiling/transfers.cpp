#include "transfers.h"

#include <limits>

#include "wren/base/error.h"

namespace wren::backend::tiling {

Transfer make_transfer(MemLevel src_level, uint64_t src, MemLevel dst_level, uint64_t dst,
                       uint64_t inner, uint64_t c1, uint64_t ss1, uint64_t ds1, uint64_t c2,
                       uint64_t ss2, uint64_t ds2) {
  if (c1 > 1 && inner == ss1 && inner == ds1) {
    inner *= c1;
    c1 = 1;
  }
  if (c1 == 1) {
    c1 = c2;
    ss1 = ss2;
    ds1 = ds2;
    c2 = 1;
    if (c1 > 1 && inner == ss1 && inner == ds1) {
      inner *= c1;
      c1 = 1;
    }
  } else if (c2 > 1 && ss2 == c1 * ss1 && ds2 == c1 * ds1) {
    c1 *= c2;
    c2 = 1;
  }
  if (c1 == 1) ss1 = ds1 = 0;
  if (c2 == 1) ss2 = ds2 = 0;
  const auto u32 = [](uint64_t v) {
    WREN_ASSERT(v <= std::numeric_limits<uint32_t>::max());
    return static_cast<uint32_t>(v);
  };
  return Transfer{src_level, u32(src), dst_level, u32(dst), u32(inner), u32(c1),
                  u32(ss1),  u32(ds1), u32(c2),   u32(ss2), u32(ds2)};
}

Transfer l2_to_l1(uint32_t base, int w, int c, int elem, const Region& r, uint32_t l1) {
  const uint64_t e = static_cast<uint64_t>(elem);
  const uint64_t src = base + ((static_cast<uint64_t>(r.row) * w + r.col) * c + r.ch) * e;
  return make_transfer(MemLevel::l2, src, MemLevel::l1, l1, r.chs * e, r.cols, c * e, r.chs * e,
                       r.rows, static_cast<uint64_t>(w) * c * e,
                       static_cast<uint64_t>(r.cols) * r.chs * e);
}

Transfer l1_to_l2(uint32_t l1, uint32_t base, int w, int c, int elem, const Region& r) {
  const uint64_t e = static_cast<uint64_t>(elem);
  const uint64_t dst = base + ((static_cast<uint64_t>(r.row) * w + r.col) * c + r.ch) * e;
  return make_transfer(MemLevel::l1, l1, MemLevel::l2, dst, r.chs * e, r.cols, r.chs * e, c * e,
                       r.rows, static_cast<uint64_t>(r.cols) * r.chs * e,
                       static_cast<uint64_t>(w) * c * e);
}

Transfer l2_to_l1_flat(uint64_t src, uint32_t l1, uint64_t bytes) {
  return make_transfer(MemLevel::l2, src, MemLevel::l1, l1, bytes, 1, 0, 0, 1, 0, 0);
}

}  // namespace wren::backend::tiling
