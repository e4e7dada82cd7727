#include "wren/runtime/memory.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "wren/base/error.h"
#include "wren/runtime/cluster_team.h"
#include "wren/runtime/parallel_for.h"

namespace wren::runtime {
namespace {

constexpr ArenaSizes kSizes{.l1_bytes = 4096, .l2_bytes = 16384, .l3_bytes = 65536};
constexpr MemLevel kLevels[] = {MemLevel::l1, MemLevel::l2, MemLevel::l3};

// Runs fn and returns the wren::Error it throws (fails the test otherwise).
template <typename Fn>
Error error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no wren::Error thrown";
  return Error(ErrorCode::internal, "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Memories, SizesAlignmentAndZeroedArenas) {
  Memories mem(kSizes);
  EXPECT_EQ(mem.size_bytes(MemLevel::l1), 4096u);
  EXPECT_EQ(mem.size_bytes(MemLevel::l2), 16384u);
  EXPECT_EQ(mem.size_bytes(MemLevel::l3), 65536u);
  EXPECT_FALSE(mem.checked());
  for (MemLevel level : kLevels) {
    auto all = mem.bytes(level, 0, mem.size_bytes(level));
    EXPECT_EQ(reinterpret_cast<uintptr_t>(all.data()) % 64, 0u);
    for (std::byte b : all) ASSERT_EQ(b, std::byte{0});
    auto part = mem.bytes(level, 100, 28);
    EXPECT_EQ(part.data(), all.data() + 100);
    EXPECT_EQ(part.size(), 28u);
  }
  // Different levels are different storage.
  mem.bytes(MemLevel::l1, 0, 1)[0] = std::byte{7};
  EXPECT_EQ(mem.bytes(MemLevel::l2, 0, 1)[0], std::byte{0});
}

TEST(Memories, RangesUpToTheEndAreAccepted) {
  Memories mem(kSizes);
  EXPECT_EQ(mem.bytes(MemLevel::l1, 4096, 0).size(), 0u);
  EXPECT_EQ(mem.bytes(MemLevel::l1, 4095, 1).size(), 1u);
  EXPECT_EQ(mem.bytes(MemLevel::l3, 0, 65536).size(), 65536u);
  Memories empty({.l1_bytes = 0, .l2_bytes = 0, .l3_bytes = 0});
  EXPECT_EQ(empty.bytes(MemLevel::l3, 0, 0).size(), 0u);
  EXPECT_THROW(empty.bytes(MemLevel::l3, 0, 1), Error);
}

TEST(Memories, OutOfRangeIsAnInvalidPlanNamingLevelOffsetSizeAndArena) {
  Memories mem(kSizes);
  const Error e = error_of([&] { mem.bytes(MemLevel::l2, 16000, 385); });
  EXPECT_EQ(e.code(), ErrorCode::invalid_plan);
  const std::string message = e.what();
  EXPECT_TRUE(contains(message, "L2")) << message;
  EXPECT_TRUE(contains(message, "16000")) << message;
  EXPECT_TRUE(contains(message, "385")) << message;
  EXPECT_TRUE(contains(message, "16384")) << message;

  constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
  const std::vector<std::pair<uint64_t, uint64_t>> bad = {
      {4096, 1}, {4097, 0}, {0, 4097}, {kMax, 2}, {2, kMax}, {kMax, kMax}, {kMax - 10, 20}};
  for (auto [offset, size] : bad) {
    EXPECT_EQ(error_of([&] { mem.bytes(MemLevel::l1, offset, size); }).code(),
              ErrorCode::invalid_plan)
        << offset << " + " << size;
    EXPECT_THROW(mem.check_range(MemLevel::l1, offset, size), Error);
    const Memories& cmem = mem;
    EXPECT_THROW(cmem.bytes(MemLevel::l1, offset, size), Error);
  }
}

TEST(Memories, UnknownLevelAndHugeArenaAreErrors) {
  Memories mem(kSizes);
  EXPECT_EQ(error_of([&] { mem.bytes(static_cast<MemLevel>(3), 0, 1); }).code(),
            ErrorCode::invalid_plan);
  EXPECT_EQ(error_of([&] {
              Memories huge({.l1_bytes = 1, .l2_bytes = 1, .l3_bytes = uint64_t{1} << 40});
            }).code(),
            ErrorCode::invalid_config);
}

TEST(Memories, CheckedModePoisonsEveryArena) {
  Memories a(kSizes, CheckMode::checked, 1);
  Memories b(kSizes, CheckMode::checked, 2);
  for (MemLevel level : kLevels) {
    auto bytes_a = a.bytes(level, 0, a.size_bytes(level));
    auto bytes_b = b.bytes(level, 0, b.size_bytes(level));
    uint64_t differing = 0, zeros = 0;
    for (uint64_t i = 0; i < bytes_a.size(); ++i) {
      ASSERT_EQ(bytes_a[i], poison_byte(1, i));
      ASSERT_EQ(bytes_b[i], poison_byte(2, i));
      differing += bytes_a[i] != bytes_b[i];
      zeros += bytes_a[i] == std::byte{0};
    }
    // The pattern is no constant fill: two seeds differ almost everywhere.
    EXPECT_GT(differing, bytes_a.size() * 9 / 10);
    EXPECT_LT(zeros, bytes_a.size() / 64);
  }
}

TEST(Memories, ReadOfUnwrittenDataShowsUnderTwoSeeds) {
  // A consumer sums 64 bytes of which the producer wrote only 60: the sum
  // depends on the poison seed, so the bug cannot hide.
  auto run = [](uint32_t seed, uint64_t written) {
    Memories mem(kSizes, CheckMode::checked, seed);
    auto buffer = mem.bytes(MemLevel::l1, 512, 64);
    for (uint64_t i = 0; i < written; ++i) buffer[i] = std::byte{3};
    int sum = 0;
    for (std::byte b : buffer) sum += std::to_integer<int>(b);
    return sum;
  };
  EXPECT_EQ(run(1, 64), run(2, 64));
  EXPECT_EQ(run(1, 64), 3 * 64);
  EXPECT_NE(run(1, 60), run(2, 60));
}

TEST(Memories, PoisonRestoresThePattern) {
  Memories mem(kSizes, CheckMode::checked, 9);
  auto bytes = mem.bytes(MemLevel::l2, 1000, 100);
  for (auto& b : bytes) b = std::byte{0};
  mem.poison(MemLevel::l2, 1000, 50);
  for (uint64_t i = 0; i < 100; ++i) {
    EXPECT_EQ(bytes[i], i < 50 ? poison_byte(9, 1000 + i) : std::byte{0}) << i;
  }
  EXPECT_THROW(mem.poison(MemLevel::l2, 16000, 1000), Error);
}

TEST(Memories, GuardRepoisonsFreeBytesAndKeepsLiveOnes) {
  Memories mem(kSizes, CheckMode::checked, 5);
  auto l1 = mem.bytes(MemLevel::l1, 0, 4096);
  for (auto& b : l1) b = std::byte{0x11};  // data of a previous step
  const BufferRange live[] = {{300, 20}, {100, 50}};
  mem.guard(MemLevel::l1, live);
  for (uint64_t i = 0; i < 4096; ++i) {
    const bool is_live = (i >= 100 && i < 150) || (i >= 300 && i < 320);
    ASSERT_EQ(l1[i], is_live ? std::byte{0x11} : poison_byte(5, i)) << i;
  }
  const BufferRange expected_zones[] = {{0, 100}, {150, 150}, {320, 4096 - 320}};
  const auto zones = mem.guard_zones(MemLevel::l1);
  ASSERT_EQ(zones.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(zones[i].offset, expected_zones[i].offset);
    EXPECT_EQ(zones[i].size, expected_zones[i].size);
  }
  // Writing all of the live buffers is fine.
  for (uint64_t i = 100; i < 150; ++i) l1[i] = std::byte{0x22};
  for (uint64_t i = 300; i < 320; ++i) l1[i] = std::byte{0x33};
  EXPECT_NO_THROW(mem.verify_guards(MemLevel::l1, "step 1"));
}

TEST(Memories, OverlappingAndAdjacentLiveBuffersMerge) {
  Memories mem(kSizes, CheckMode::checked);
  const BufferRange live[] = {{10, 20}, {20, 30}, {50, 5}, {0, 0}, {4000, 96}};
  mem.guard(MemLevel::l1, live);
  const auto zones = mem.guard_zones(MemLevel::l1);
  ASSERT_EQ(zones.size(), 2u);
  EXPECT_EQ(zones[0].offset, 0u);
  EXPECT_EQ(zones[0].size, 10u);
  EXPECT_EQ(zones[1].offset, 55u);
  EXPECT_EQ(zones[1].size, 4000u - 55u);
}

TEST(Memories, StrayWritesNextToBuffersAreReported) {
  struct Case {
    uint64_t stray;
    std::string below, above;
  };
  const std::vector<Case> cases = {
      {150, "[100, 150)", "[300, 320)"}, {99, "none", "[100, 150)"},
      {0, "none", "[100, 150)"},         {4095, "[300, 320)", "none"},
      {299, "[100, 150)", "[300, 320)"},
  };
  for (const Case& c : cases) {
    Memories mem(kSizes, CheckMode::checked);
    const BufferRange live[] = {{100, 50}, {300, 20}};
    mem.guard(MemLevel::l1, live);
    auto byte = mem.bytes(MemLevel::l1, c.stray, 1);
    byte[0] = ~byte[0];
    const Error e = error_of([&] { mem.verify_guards(MemLevel::l1, "conv 3 tile 7"); });
    EXPECT_EQ(e.code(), ErrorCode::internal);
    const std::string message = e.what();
    EXPECT_TRUE(contains(message, "conv 3 tile 7")) << message;
    EXPECT_TRUE(contains(message, "L1 byte " + std::to_string(c.stray) + " ")) << message;
    EXPECT_TRUE(contains(message, "below " + c.below + ", above " + c.above)) << message;
  }
}

TEST(Memories, KernelWritingPastItsOutputOnTheClusterIsDetected) {
  // Each core fills its rows of a 16-row output tile; core 2 of the buggy
  // kernel writes one byte past the end of the whole tile.
  constexpr uint64_t kOut = 1024, kRowBytes = 8, kRows = 16;
  for (bool buggy : {false, true}) {
    Memories mem(kSizes, CheckMode::checked);
    const BufferRange live[] = {{kOut, kRows * kRowBytes}};
    mem.guard(MemLevel::l1, live);
    ClusterTeam team(8, 2);
    parallel_for(team, static_cast<int>(kRows), [&](kernels::Range r, int core_id) {
      auto out = mem.bytes(MemLevel::l1, kOut, kRows * kRowBytes + 1);
      for (int y = r.begin; y < r.end; ++y) {
        for (uint64_t x = 0; x < kRowBytes; ++x) out[y * kRowBytes + x] = std::byte{1};
      }
      if (buggy && core_id == 2) out[kRows * kRowBytes] = std::byte{1};
    });
    if (buggy) {
      const Error e = error_of([&] { mem.verify_guards(MemLevel::l1, "buggy kernel"); });
      EXPECT_TRUE(contains(e.what(), "L1 byte " + std::to_string(kOut + kRows * kRowBytes)))
          << e.what();
    } else {
      EXPECT_NO_THROW(mem.verify_guards(MemLevel::l1, "kernel"));
    }
  }
}

TEST(Memories, GuardsAreClearedAndBoundsChecked) {
  Memories mem(kSizes, CheckMode::checked);
  const BufferRange bad[] = {{4000, 100}};
  EXPECT_EQ(error_of([&] { mem.guard(MemLevel::l1, bad); }).code(), ErrorCode::invalid_plan);
  const BufferRange live[] = {{0, 10}};
  mem.guard(MemLevel::l1, live);
  mem.bytes(MemLevel::l1, 20, 1)[0] ^= std::byte{1};
  EXPECT_THROW(mem.verify_guards(MemLevel::l1, "x"), Error);
  mem.clear_guards(MemLevel::l1);
  EXPECT_TRUE(mem.guard_zones(MemLevel::l1).empty());
  EXPECT_NO_THROW(mem.verify_guards(MemLevel::l1, "x"));
  // Other levels have their own guards.
  mem.guard(MemLevel::l2, live);
  mem.bytes(MemLevel::l1, 30, 1)[0] ^= std::byte{1};
  EXPECT_NO_THROW(mem.verify_guards(MemLevel::l2, "y"));
  mem.bytes(MemLevel::l2, 30, 1)[0] ^= std::byte{1};
  EXPECT_THROW(mem.verify_guards(MemLevel::l2, "y"), Error);
}

TEST(Memories, UncheckedModeLeavesBytesAlone) {
  Memories mem(kSizes, CheckMode::off);
  auto l1 = mem.bytes(MemLevel::l1, 0, 4096);
  for (auto& b : l1) b = std::byte{0x5a};
  const BufferRange live[] = {{0, 10}};
  mem.guard(MemLevel::l1, live);
  mem.poison(MemLevel::l1, 0, 4096);
  for (std::byte b : l1) ASSERT_EQ(b, std::byte{0x5a});
  EXPECT_NO_THROW(mem.verify_guards(MemLevel::l1, "off"));
  // Bounds are checked in every mode.
  EXPECT_THROW(mem.guard(MemLevel::l1, std::vector<BufferRange>{{4096, 1}}), Error);
}

}  // namespace
}  // namespace wren::runtime
