#include "wren/runtime/dma_transfer.h"

#include <cstring>
#include <limits>

#include "wren/base/error.h"

namespace wren::runtime {
namespace {

constexpr uint64_t kNoExtent = std::numeric_limits<uint64_t>::max();

// a + b, or kNoExtent if it overflows (no arena is that large).
uint64_t add_saturating(uint64_t a, uint64_t b) {
  return a > kNoExtent - b ? kNoExtent : a + b;
}

// One past the last byte touched on one side of the transfer. Each product
// is below 2^64 ((2^32 - 1)^2); only the sums can overflow.
uint64_t side_end(uint32_t offset, uint32_t stride_1, uint32_t stride_2, const DmaTransfer& t) {
  uint64_t end = offset;
  end = add_saturating(end, uint64_t{t.count_2 - 1} * stride_2);
  end = add_saturating(end, uint64_t{t.count_1 - 1} * stride_1);
  return add_saturating(end, t.inner_bytes);
}

void check_side(const Memories& memories, const char* side, MemLevel level, uint32_t offset,
                uint64_t end, const DmaTransfer& t) {
  if (!is_valid_mem_level(level)) {
    fail(ErrorCode::invalid_plan, "dma: {}: unknown {} memory level {}", describe(t), side,
         static_cast<int>(level));
  }
  const uint64_t arena_bytes = memories.size_bytes(level);
  if (end > arena_bytes) {
    fail(ErrorCode::invalid_plan, "dma: {}: {} bytes [{}, {}) exceed the {} arena of {} bytes",
         describe(t), side, offset,
         end == kNoExtent ? std::string("overflow") : std::to_string(end), mem_level_name(level),
         arena_bytes);
  }
}

}  // namespace

std::string describe(const DmaTransfer& t) {
  return fmt::format("{}[{}] -> {}[{}], {} x {} x {} bytes, strides src {}/{} dst {}/{}",
                     mem_level_name(t.src_level), t.src_offset, mem_level_name(t.dst_level),
                     t.dst_offset, t.count_2, t.count_1, t.inner_bytes, t.src_stride_1,
                     t.src_stride_2, t.dst_stride_1, t.dst_stride_2);
}

void validate_transfer(const Memories& memories, const DmaTransfer& t) {
  if (t.inner_bytes == 0 || t.count_1 == 0 || t.count_2 == 0) {
    fail(ErrorCode::invalid_plan, "dma: {}: empty transfer (row size and counts must be >= 1)",
         describe(t));
  }
  check_side(memories, "source", t.src_level, t.src_offset,
             side_end(t.src_offset, t.src_stride_1, t.src_stride_2, t), t);
  check_side(memories, "destination", t.dst_level, t.dst_offset,
             side_end(t.dst_offset, t.dst_stride_1, t.dst_stride_2, t), t);
}

namespace {

// One row of a transfer whose source and destination do not overlap: rows
// of a few dozen bytes are the common case (a tile's channel slice per
// pixel), where a library call per row costs more than the copy.
inline void copy_row(std::byte* dst, const std::byte* src, std::size_t n) {
  // Two possibly overlapping fixed-size copies cover [0, n): the compiler
  // turns each into one load and one store.
  if (n >= 16 && n <= 32) {
    std::byte head[16], tail[16];
    std::memcpy(head, src, 16);
    std::memcpy(tail, src + n - 16, 16);
    std::memcpy(dst, head, 16);
    std::memcpy(dst + n - 16, tail, 16);
  } else if (n > 32 && n <= 64) {
    std::byte head[32], tail[32];
    std::memcpy(head, src, 32);
    std::memcpy(tail, src + n - 32, 32);
    std::memcpy(dst, head, 32);
    std::memcpy(dst + n - 32, tail, 32);
  } else if (n >= 8 && n < 16) {
    std::byte head[8], tail[8];
    std::memcpy(head, src, 8);
    std::memcpy(tail, src + n - 8, 8);
    std::memcpy(dst, head, 8);
    std::memcpy(dst + n - 8, tail, 8);
  } else {
    std::memcpy(dst, src, n);
  }
}

}  // namespace

void copy_transfer(Memories& memories, const DmaTransfer& t) {
  validate_transfer(memories, t);
  // Whole-arena base pointers: validate_transfer() proved every row in range.
  std::byte* src = memories.bytes(t.src_level, 0, memories.size_bytes(t.src_level)).data();
  std::byte* dst = memories.bytes(t.dst_level, 0, memories.size_bytes(t.dst_level)).data();
  const uint64_t src_end = side_end(t.src_offset, t.src_stride_1, t.src_stride_2, t);
  const uint64_t dst_end = side_end(t.dst_offset, t.dst_stride_1, t.dst_stride_2, t);
  const bool disjoint =
      t.src_level != t.dst_level || src_end <= t.dst_offset || dst_end <= t.src_offset;
  if (!disjoint) {
    // Row by row, each as if by memmove: the defined result for overlaps.
    for (uint64_t i2 = 0; i2 < t.count_2; ++i2) {
      for (uint64_t i1 = 0; i1 < t.count_1; ++i1) {
        const uint64_t s = t.src_offset + i2 * t.src_stride_2 + i1 * t.src_stride_1;
        const uint64_t d = t.dst_offset + i2 * t.dst_stride_2 + i1 * t.dst_stride_1;
        std::memmove(dst + d, src + s, t.inner_bytes);
      }
    }
    return;
  }
  // No byte is both read and written, so the order of the rows does not
  // matter and rows that are contiguous on both sides are one row.
  uint64_t row = t.inner_bytes, count_1 = t.count_1;
  if (count_1 > 1 && t.src_stride_1 == row && t.dst_stride_1 == row) {
    row *= count_1;
    count_1 = 1;
  }
  for (uint64_t i2 = 0; i2 < t.count_2; ++i2) {
    const std::byte* s = src + t.src_offset + i2 * t.src_stride_2;
    std::byte* d = dst + t.dst_offset + i2 * t.dst_stride_2;
    for (uint64_t i1 = 0; i1 < count_1; ++i1) {
      copy_row(d, s, row);
      s += t.src_stride_1;
      d += t.dst_stride_1;
    }
  }
}

}  // namespace wren::runtime
