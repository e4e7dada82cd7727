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

uint64_t transfer_rows(const DmaTransfer& t) {
  return uint64_t{t.count_1} * t.count_2;
}

uint64_t transfer_bytes(const DmaTransfer& t) {
  // Up to 2^96: saturate, validate_transfer() rejects such transfers anyway.
  const uint64_t rows = transfer_rows(t);
  return t.inner_bytes != 0 && rows > kNoExtent / t.inner_bytes ? kNoExtent : rows * t.inner_bytes;
}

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

void copy_transfer(Memories& memories, const DmaTransfer& t) {
  validate_transfer(memories, t);
  // Whole-arena base pointers: validate_transfer() proved every row in range.
  std::byte* src = memories.bytes(t.src_level, 0, memories.size_bytes(t.src_level)).data();
  std::byte* dst = memories.bytes(t.dst_level, 0, memories.size_bytes(t.dst_level)).data();
  for (uint64_t i2 = 0; i2 < t.count_2; ++i2) {
    for (uint64_t i1 = 0; i1 < t.count_1; ++i1) {
      const uint64_t s = t.src_offset + i2 * t.src_stride_2 + i1 * t.src_stride_1;
      const uint64_t d = t.dst_offset + i2 * t.dst_stride_2 + i1 * t.dst_stride_1;
      std::memmove(dst + d, src + s, t.inner_bytes);
    }
  }
}

}  // namespace wren::runtime
