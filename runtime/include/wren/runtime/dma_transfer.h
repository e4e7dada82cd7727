// DMA transfers of a plan (plan::Transfer, schema/plan_types.h): checks,
// descriptions and the copy. Rows are copied in the transfer's loop order,
// each as if by memmove, so the result is defined even when source and
// destination overlap.
#pragma once

#include <cstdint>
#include <string>

#include "wren/runtime/memory.h"

namespace wren::runtime {

// The plan's transfer type; transfer_bytes() and transfer_rows() come with it.
using DmaTransfer = plan::Transfer;
using plan::transfer_bytes;
using plan::transfer_rows;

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
