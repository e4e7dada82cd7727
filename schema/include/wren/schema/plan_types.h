// The plan's memory levels, L1 buffer kinds and DMA transfers as plain C++
// types, shared by the compiler that writes them and the runtime that
// executes them (the flatbuffers structs are accessors, not values).
#pragma once

#include <cstdint>
#include <limits>

#include "wren/schema/plan_generated.h"

namespace wren::plan {

enum class MemLevel : uint8_t { l1 = 0, l2 = 1, l3 = 2 };
inline constexpr int kNumMemLevels = 3;
static_assert(static_cast<int>(fb::MemLevel::MAX) + 1 == kNumMemLevels);

constexpr const char* mem_level_name(MemLevel level) {
  return level == MemLevel::l1   ? "L1"
         : level == MemLevel::l2 ? "L2"
         : level == MemLevel::l3 ? "L3"
                                 : "L?";
}
constexpr bool is_valid_mem_level(MemLevel level) {
  return static_cast<uint8_t>(level) < kNumMemLevels;
}

enum class BufferKind : uint8_t { input, input2, weights, requant, bias, output, im2col, psum };
inline constexpr int kNumBufferKinds = 8;
static_assert(static_cast<int>(fb::BufferKind::MAX) + 1 == kNumBufferKinds);

constexpr const char* buffer_kind_name(BufferKind kind) {
  constexpr const char* kNames[kNumBufferKinds] = {"input", "input2", "weights", "requant",
                                                   "bias",  "output", "im2col",  "psum"};
  const auto i = static_cast<uint8_t>(kind);
  return i < kNumBufferKinds ? kNames[i] : "unknown";
}

// One DMA transfer: count_2 x count_1 rows of inner_bytes,
//   for i2 < count_2, i1 < count_1:
//     copy inner_bytes from src_offset + i2 * src_stride_2 + i1 * src_stride_1
//                       to   dst_offset + i2 * dst_stride_2 + i1 * dst_stride_1
// with offsets absolute in each level's arena. A 1-D copy has count_1 =
// count_2 = 1 (strides then unused); a 2-D copy has count_2 = 1.
struct Transfer {
  MemLevel src_level = MemLevel::l2;
  uint32_t src_offset = 0;
  MemLevel dst_level = MemLevel::l1;
  uint32_t dst_offset = 0;
  uint32_t inner_bytes = 0;
  uint32_t count_1 = 1;
  uint32_t src_stride_1 = 0;
  uint32_t dst_stride_1 = 0;
  uint32_t count_2 = 1;
  uint32_t src_stride_2 = 0;
  uint32_t dst_stride_2 = 0;

  friend bool operator==(const Transfer&, const Transfer&) = default;
};

// Rows (contiguous bursts) moved: count_1 * count_2.
constexpr uint64_t transfer_rows(const Transfer& t) {
  return uint64_t{t.count_1} * t.count_2;
}

// Bytes moved, saturated at 2^64 - 1 (a hostile plan can ask for 2^96).
constexpr uint64_t transfer_bytes(const Transfer& t) {
  constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
  const uint64_t rows = transfer_rows(t);
  return t.inner_bytes != 0 && rows > kMax / t.inner_bytes ? kMax : rows * t.inner_bytes;
}

inline fb::DmaTransfer to_fb(const Transfer& t) {
  return fb::DmaTransfer(static_cast<fb::MemLevel>(t.src_level), t.src_offset,
                         static_cast<fb::MemLevel>(t.dst_level), t.dst_offset, t.inner_bytes,
                         t.count_1, t.src_stride_1, t.dst_stride_1, t.count_2, t.src_stride_2,
                         t.dst_stride_2);
}

inline Transfer from_fb(const fb::DmaTransfer& t) {
  return Transfer{static_cast<MemLevel>(t.src_level()),
                  t.src_offset(),
                  static_cast<MemLevel>(t.dst_level()),
                  t.dst_offset(),
                  t.inner_bytes(),
                  t.count_1(),
                  t.src_stride_1(),
                  t.dst_stride_1(),
                  t.count_2(),
                  t.src_stride_2(),
                  t.dst_stride_2()};
}

}  // namespace wren::plan
