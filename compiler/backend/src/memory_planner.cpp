#include "wren/backend/memory_planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "wren/base/error.h"

namespace wren::backend {

int MemoryPlanner::add_buffer(std::string name, uint64_t bytes, int first_use, int last_use) {
  WREN_ASSERT(first_use <= last_use);
  buffers_.push_back({std::move(name), bytes, first_use, last_use, 0});
  return static_cast<int>(buffers_.size()) - 1;
}

bool lifetimes_overlap(const PlannedBuffer& a, const PlannedBuffer& b) {
  return a.first_use <= b.last_use && b.first_use <= a.last_use;
}

namespace {

// Places buffers in `order`, each at the lowest-waste gap (best fit) among
// the buffers already placed that are alive at the same time.
void place_in_order(std::vector<PlannedBuffer>& out, const std::vector<std::size_t>& order,
                    uint64_t alignment) {
  std::vector<std::size_t> placed;
  std::vector<std::pair<uint64_t, uint64_t>> busy;  // [begin, end)
  for (std::size_t i : order) {
    busy.clear();
    for (std::size_t j : placed) {
      if (lifetimes_overlap(out[i], out[j]))
        busy.emplace_back(out[j].offset, out[j].offset + out[j].bytes);
    }
    std::sort(busy.begin(), busy.end());
    uint64_t best_offset = 0;
    uint64_t best_gap = UINT64_MAX;
    uint64_t cursor = 0;
    bool found = false;
    for (const auto& [begin, end] : busy) {
      const uint64_t start = (cursor + alignment - 1) / alignment * alignment;
      if (begin >= start && begin - start >= out[i].bytes && begin - start < best_gap) {
        best_gap = begin - start;
        best_offset = start;
        found = true;
      }
      cursor = std::max(cursor, end);
    }
    if (!found) best_offset = (cursor + alignment - 1) / alignment * alignment;
    out[i].offset = best_offset;
    placed.push_back(i);
  }
}

}  // namespace

std::vector<PlannedBuffer> MemoryPlanner::plan() const {
  // Greedy best fit under three orders (largest first, longest-lived first,
  // earliest first); the smallest peak wins, ties to the earlier order.
  const auto by = [&](auto key) {
    std::vector<std::size_t> order(buffers_.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return key(buffers_[a]) > key(buffers_[b]);
    });
    return order;
  };
  const std::vector<std::vector<std::size_t>> orders{
      by([](const PlannedBuffer& b) { return static_cast<double>(b.bytes); }),
      by([](const PlannedBuffer& b) {
        return static_cast<double>(b.last_use - b.first_use) * 1e12 + static_cast<double>(b.bytes);
      }),
      by([](const PlannedBuffer& b) {
        return -static_cast<double>(b.first_use) * 1e12 + static_cast<double>(b.bytes);
      }),
  };
  std::vector<PlannedBuffer> best;
  for (const auto& order : orders) {
    std::vector<PlannedBuffer> candidate = buffers_;
    place_in_order(candidate, order, alignment_);
    if (best.empty() || peak_bytes(candidate) < peak_bytes(best)) best = std::move(candidate);
  }
  return best.empty() ? buffers_ : best;
}

uint64_t peak_bytes(const std::vector<PlannedBuffer>& buffers) {
  uint64_t peak = 0;
  for (const auto& b : buffers) peak = std::max(peak, b.offset + b.bytes);
  return peak;
}

std::string check_no_overlap(const std::vector<PlannedBuffer>& buffers) {
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    for (std::size_t j = i + 1; j < buffers.size(); ++j) {
      const PlannedBuffer& a = buffers[i];
      const PlannedBuffer& b = buffers[j];
      if (a.bytes == 0 || b.bytes == 0 || !lifetimes_overlap(a, b)) continue;
      if (a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes) {
        return fmt::format("'{}' [{}, {}) nodes {}..{} overlaps '{}' [{}, {}) nodes {}..{}", a.name,
                           a.offset, a.offset + a.bytes, a.first_use, a.last_use, b.name, b.offset,
                           b.offset + b.bytes, b.first_use, b.last_use);
      }
    }
  }
  return {};
}

std::string format_memory_map(const std::vector<PlannedBuffer>& buffers, int nodes) {
  std::vector<std::size_t> order(buffers.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return buffers[a].offset < buffers[b].offset;
  });
  std::string text = fmt::format("{:>10} {:>10}  {:<9}  {:<{}}  {}\n", "offset", "bytes", "nodes",
                                 "lifetime", std::max(nodes, 8), "name");
  for (std::size_t i : order) {
    const PlannedBuffer& b = buffers[i];
    std::string bar(static_cast<std::size_t>(std::max(nodes, 8)), '.');
    for (int n = std::max(0, b.first_use); n <= b.last_use && n < static_cast<int>(bar.size());
         ++n) {
      bar[static_cast<std::size_t>(n)] = '#';
    }
    text += fmt::format("{:>10} {:>10}  {:>3}..{:<4}  {}  {}\n", b.offset, b.bytes, b.first_use,
                        b.last_use, bar, b.name);
  }
  text += fmt::format("peak {} bytes\n", peak_bytes(buffers));
  return text;
}

}  // namespace wren::backend
