// L2/L3 memory planning from lifetimes (as TFLM's GreedyMemoryPlanner):
// buffers are added with a size and the first and last node index that use
// them; plan() assigns offsets so that buffers alive at the same time never
// overlap, trying to keep the peak small (best fit under several greedy
// orders, the smallest peak kept). The check
// and the text print are independent of the planner so that tests and the
// runtime can verify any plan, including one computed elsewhere.
//
//   MemoryPlanner planner(8);
//   int a = planner.add_buffer("conv1.out", 320000, 0, 1);
//   int b = planner.add_buffer("pool1.out", 80000, 1, 4);
//   std::vector<PlannedBuffer> placed = planner.plan();
//   check_no_overlap(placed);          // empty string when valid
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wren::backend {

struct PlannedBuffer {
  std::string name;
  uint64_t bytes = 0;
  int first_use = 0;  // inclusive node indices
  int last_use = 0;
  uint64_t offset = 0;
};

class MemoryPlanner {
 public:
  explicit MemoryPlanner(uint64_t alignment_bytes) : alignment_(alignment_bytes) {}
  // Returns the buffer's index in plan()'s result.
  int add_buffer(std::string name, uint64_t bytes, int first_use, int last_use);
  std::vector<PlannedBuffer> plan() const;

 private:
  uint64_t alignment_;
  std::vector<PlannedBuffer> buffers_;
};

bool lifetimes_overlap(const PlannedBuffer& a, const PlannedBuffer& b);
// Highest offset + bytes over all buffers.
uint64_t peak_bytes(const std::vector<PlannedBuffer>& buffers);
// Empty when no two buffers alive at the same time share an address, else the
// first offending pair.
std::string check_no_overlap(const std::vector<PlannedBuffer>& buffers);
// One line per buffer: offset, size, lifetime and a bar over the node range.
std::string format_memory_map(const std::vector<PlannedBuffer>& buffers, int nodes);

}  // namespace wren::backend
