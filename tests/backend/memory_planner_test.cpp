#include "wren/backend/memory_planner.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace wren::backend {
namespace {

TEST(MemoryPlanner, RandomLifetimesNeverOverlapAndStayTight) {
  std::mt19937 rng(7);
  for (int round = 0; round < 200; ++round) {
    MemoryPlanner planner(16);
    const int nodes = 2 + static_cast<int>(rng() % 20);
    const int count = 1 + static_cast<int>(rng() % 30);
    std::vector<uint64_t> live(static_cast<std::size_t>(nodes), 0);
    for (int i = 0; i < count; ++i) {
      const int a = static_cast<int>(rng() % nodes);
      const int b = a + static_cast<int>(rng() % (nodes - a));
      const uint64_t bytes = 1 + rng() % 5000;
      planner.add_buffer(fmt::format("b{}", i), bytes, a, b);
      for (int n = a; n <= b; ++n) live[static_cast<std::size_t>(n)] += bytes;
    }
    const auto placed = planner.plan();
    ASSERT_EQ(placed.size(), static_cast<std::size_t>(count));
    EXPECT_EQ(check_no_overlap(placed), "") << "round " << round;
    for (const auto& b : placed) EXPECT_EQ(b.offset % 16, 0u);
    // The peak is at least what is alive at once, at most everything side by side.
    const uint64_t lower = *std::max_element(live.begin(), live.end());
    uint64_t upper = 0;
    for (const auto& b : placed) upper += (b.bytes + 15) / 16 * 16;
    EXPECT_GE(peak_bytes(placed), lower);
    EXPECT_LE(peak_bytes(placed), upper);
  }
}

TEST(MemoryPlanner, DisjointLifetimesShareMemory) {
  MemoryPlanner planner(8);
  planner.add_buffer("a", 1000, 0, 1);
  planner.add_buffer("b", 1000, 2, 3);
  planner.add_buffer("c", 1000, 1, 2);
  const auto placed = planner.plan();
  EXPECT_EQ(check_no_overlap(placed), "");
  EXPECT_EQ(peak_bytes(placed), 2000u);
}

TEST(MemoryPlanner, CheckerFindsOverlaps) {
  std::vector<PlannedBuffer> bad{{"x", 100, 0, 2, 0}, {"y", 100, 2, 3, 50}};
  EXPECT_NE(check_no_overlap(bad).find("'x'"), std::string::npos);
  bad[1].first_use = 3;  // no longer alive together
  EXPECT_EQ(check_no_overlap(bad), "");
  bad[1].first_use = 1;
  bad[1].offset = 100;  // adjacent, not overlapping
  EXPECT_EQ(check_no_overlap(bad), "");
}

TEST(MemoryPlanner, PrintsTheMap) {
  MemoryPlanner planner(8);
  planner.add_buffer("conv1", 320000, 0, 1);
  planner.add_buffer("pool1", 80000, 1, 4);
  const std::string text = format_memory_map(planner.plan(), 5);
  EXPECT_NE(text.find("conv1"), std::string::npos);
  EXPECT_NE(text.find("pool1"), std::string::npos);
  EXPECT_NE(text.find("peak 400000 bytes"), std::string::npos) << text;
}

}  // namespace
}  // namespace wren::backend
