// One DMA transfer of a plan: a 1-D, 2-D or 3-D strided copy between two
// memory levels (the same fields as the plan's flatbuffers table).
//
//   for i2 < count_2, i1 < count_1:
//     copy inner_bytes from src_offset + i2 * src_stride_2 + i1 * src_stride_1
//                       to   dst_offset + i2 * dst_stride_2 + i1 * dst_stride_1
//
// A 1-D copy has count_1 = count_2 = 1 (strides then unused); a 2-D copy has
// count_2 = 1. Rows are copied in that loop order, each as if by memmove, so
// the result is defined even when source and destination overlap.
#pragma once

#include <cstdint>
#include <string>

#include "wren/runtime/memory.h"

namespace wren::runtime {

struct DmaTransfer {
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

  friend bool operator==(const DmaTransfer&, const DmaTransfer&) = default;
};

// Bytes moved: inner_bytes * count_1 * count_2 (exact in 64 bits).
uint64_t transfer_bytes(const DmaTransfer& t);
// Rows (contiguous bursts) moved: count_1 * count_2.
uint64_t transfer_rows(const DmaTransfer& t);

// One line for messages: "L3[4096] -> L2[0], 2 x 3 x 64 bytes, strides src
// 128/512 dst 64/192".
std::string describe(const DmaTransfer& t);

// Throws ErrorCode::invalid_plan unless both levels are known, no count or
// row size is zero, and every byte read and written lies inside its arena
// (extents computed without overflow). The DMA engine calls it before every
// copy; the bind phase can call it up front.
void validate_transfer(const Memories& memories, const DmaTransfer& t);

// The copy itself, after validate_transfer(); single-threaded.
void copy_transfer(Memories& memories, const DmaTransfer& t);

}  // namespace wren::runtime
