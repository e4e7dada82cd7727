#include "wren/runtime/dma_counters.h"

#include "wren/base/error.h"

namespace wren::runtime {

const DmaDirectionCounts& DmaCounters::at(MemLevel src, MemLevel dst) const {
  if (!is_valid_mem_level(src) || !is_valid_mem_level(dst)) {
    fail(ErrorCode::internal, "dma counters: unknown memory level {} -> {}", static_cast<int>(src),
         static_cast<int>(dst));
  }
  return by_direction[static_cast<size_t>(src)][static_cast<size_t>(dst)];
}

DmaDirectionCounts& DmaCounters::at(MemLevel src, MemLevel dst) {
  return const_cast<DmaDirectionCounts&>(static_cast<const DmaCounters&>(*this).at(src, dst));
}

uint64_t DmaCounters::total_bytes() const {
  uint64_t total = 0;
  for (const auto& row : by_direction) {
    for (const auto& d : row) total += d.bytes;
  }
  return total;
}

uint64_t DmaCounters::total_transfers() const {
  uint64_t total = 0;
  for (const auto& row : by_direction) {
    for (const auto& d : row) total += d.transfers;
  }
  return total;
}

void DmaCounters::add(const DmaTransfer& t) {
  DmaDirectionCounts& d = at(t.src_level, t.dst_level);
  d.bytes += transfer_bytes(t);
  d.rows += transfer_rows(t);
  ++d.transfers;
}

DmaCounters operator-(const DmaCounters& later, const DmaCounters& earlier) {
  DmaCounters diff;
  for (size_t s = 0; s < kNumMemLevels; ++s) {
    for (size_t d = 0; d < kNumMemLevels; ++d) {
      const auto& a = later.by_direction[s][d];
      const auto& b = earlier.by_direction[s][d];
      diff.by_direction[s][d] = {a.bytes - b.bytes, a.transfers - b.transfers, a.rows - b.rows};
    }
  }
  return diff;
}

std::ostream& operator<<(std::ostream& os, const DmaCounters& c) {
  bool any = false;
  for (int s = 0; s < kNumMemLevels; ++s) {
    for (int d = 0; d < kNumMemLevels; ++d) {
      const auto& counts = c.at(static_cast<MemLevel>(s), static_cast<MemLevel>(d));
      if (counts == DmaDirectionCounts{}) continue;
      os << (any ? ", " : "") << mem_level_name(static_cast<MemLevel>(s)) << "->"
         << mem_level_name(static_cast<MemLevel>(d)) << " " << counts.bytes << " B in "
         << counts.transfers << " transfers (" << counts.rows << " rows)";
      any = true;
    }
  }
  if (!any) os << "no transfers";
  return os;
}

}  // namespace wren::runtime
