// What the DMA engine moved, per direction (source level -> destination
// level): bytes, transfers and rows (contiguous bursts, what a DMA pays a
// setup cost for). Per-layer figures are differences of two snapshots; the
// compile-time report must give the same numbers.
#pragma once

#include <array>
#include <cstdint>
#include <ostream>

#include "wren/runtime/dma_transfer.h"
#include "wren/runtime/memory.h"

namespace wren::runtime {

struct DmaDirectionCounts {
  uint64_t bytes = 0;
  uint64_t transfers = 0;
  uint64_t rows = 0;
  friend bool operator==(const DmaDirectionCounts&, const DmaDirectionCounts&) = default;
};

struct DmaCounters {
  // Indexed [src level][dst level].
  std::array<std::array<DmaDirectionCounts, kNumMemLevels>, kNumMemLevels> by_direction{};

  DmaDirectionCounts& at(MemLevel src, MemLevel dst);
  const DmaDirectionCounts& at(MemLevel src, MemLevel dst) const;
  uint64_t bytes(MemLevel src, MemLevel dst) const { return at(src, dst).bytes; }
  uint64_t transfers(MemLevel src, MemLevel dst) const { return at(src, dst).transfers; }
  uint64_t total_bytes() const;
  uint64_t total_transfers() const;

  // Counts one completed transfer.
  void add(const DmaTransfer& t);

  friend bool operator==(const DmaCounters&, const DmaCounters&) = default;
  // Element-wise difference (later snapshot minus earlier one).
  friend DmaCounters operator-(const DmaCounters& later, const DmaCounters& earlier);
};

// "L3->L2 4096 B in 2 transfers (8 rows), L2->L1 ..." (nonzero directions
// only; "no transfers" when empty).
std::ostream& operator<<(std::ostream& os, const DmaCounters& c);

}  // namespace wren::runtime
