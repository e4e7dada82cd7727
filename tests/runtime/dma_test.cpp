#include "wren/runtime/dma.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "wren/base/error.h"
#include "wren/runtime/cluster_team.h"

namespace wren::runtime {
namespace {

constexpr ArenaSizes kSizes{.l1_bytes = 8192, .l2_bytes = 32768, .l3_bytes = 65536};
constexpr MemLevel kLevels[] = {MemLevel::l1, MemLevel::l2, MemLevel::l3};

using Image = std::array<std::vector<uint8_t>, kNumMemLevels>;

void fill_random(Memories& mem, std::mt19937& rng) {
  for (MemLevel level : kLevels) {
    for (std::byte& b : mem.bytes(level, 0, mem.size_bytes(level))) {
      b = static_cast<std::byte>(rng() & 0xff);
    }
  }
}

Image snapshot(const Memories& mem) {
  Image image;
  for (MemLevel level : kLevels) {
    auto bytes = mem.bytes(level, 0, mem.size_bytes(level));
    auto& v = image[static_cast<size_t>(level)];
    v.resize(bytes.size());
    std::memcpy(v.data(), bytes.data(), bytes.size());
  }
  return image;
}

// The specification, written out plainly: rows in loop order, each row read
// completely before it is written.
void reference_copy(Image& image, const DmaTransfer& t) {
  auto& src = image[static_cast<size_t>(t.src_level)];
  auto& dst = image[static_cast<size_t>(t.dst_level)];
  for (uint64_t i2 = 0; i2 < t.count_2; ++i2) {
    for (uint64_t i1 = 0; i1 < t.count_1; ++i1) {
      const uint64_t s = t.src_offset + i2 * t.src_stride_2 + i1 * t.src_stride_1;
      const uint64_t d = t.dst_offset + i2 * t.dst_stride_2 + i1 * t.dst_stride_1;
      std::vector<uint8_t> row(src.begin() + static_cast<std::ptrdiff_t>(s),
                               src.begin() + static_cast<std::ptrdiff_t>(s + t.inner_bytes));
      for (uint64_t k = 0; k < t.inner_bytes; ++k) dst[d + k] = row[k];
    }
  }
}

void expect_same(const Image& expected, const Memories& mem) {
  const Image actual = snapshot(mem);
  for (MemLevel level : kLevels) {
    const auto& e = expected[static_cast<size_t>(level)];
    const auto& a = actual[static_cast<size_t>(level)];
    const auto diff = std::mismatch(e.begin(), e.end(), a.begin());
    EXPECT_TRUE(diff.first == e.end())
        << mem_level_name(level) << " differs at byte " << (diff.first - e.begin());
  }
}

uint32_t pick(std::mt19937& rng, uint32_t lo, uint32_t hi) {
  return std::uniform_int_distribution<uint32_t>(lo, hi)(rng);
}

// A random in-bounds 1-D, 2-D or 3-D transfer. Strides are usually at least
// a row (tiles), sometimes smaller or zero (overlapping rows, broadcasts).
DmaTransfer random_transfer(std::mt19937& rng, const Memories& mem) {
  DmaTransfer t;
  t.src_level = kLevels[pick(rng, 0, 2)];
  t.dst_level = kLevels[pick(rng, 0, 2)];
  const int dims = static_cast<int>(pick(rng, 1, 3));
  // Mostly the short rows of tiles, sometimes longer ones.
  t.inner_bytes = pick(rng, 0, 7) == 0 ? pick(rng, 65, 300) : pick(rng, 1, 64);
  t.count_1 = dims >= 2 ? pick(rng, 1, 8) : 1;
  t.count_2 = dims >= 3 ? pick(rng, 1, 6) : 1;
  // Contiguous rows (stride == span) a quarter of the time: the engine
  // merges them when source and destination are disjoint.
  auto stride = [&](uint32_t span) {
    const uint32_t kind = pick(rng, 0, 11);
    return kind == 0 ? pick(rng, 0, span) : kind <= 3 ? span : span + pick(rng, 0, 32);
  };
  t.src_stride_1 = dims >= 2 ? stride(t.inner_bytes) : 0;
  t.dst_stride_1 = dims >= 2 ? stride(t.inner_bytes) : 0;
  t.src_stride_2 = dims >= 3 ? stride(t.count_1 * std::max(t.src_stride_1, t.inner_bytes)) : 0;
  t.dst_stride_2 = dims >= 3 ? stride(t.count_1 * std::max(t.dst_stride_1, t.inner_bytes)) : 0;
  auto extent = [&](uint32_t s1, uint32_t s2) {
    return uint64_t{t.count_2 - 1} * s2 + uint64_t{t.count_1 - 1} * s1 + t.inner_bytes;
  };
  const uint64_t src_room = mem.size_bytes(t.src_level) - extent(t.src_stride_1, t.src_stride_2);
  const uint64_t dst_room = mem.size_bytes(t.dst_level) - extent(t.dst_stride_1, t.dst_stride_2);
  t.src_offset = pick(rng, 0, static_cast<uint32_t>(src_room));
  t.dst_offset = pick(rng, 0, static_cast<uint32_t>(dst_room));
  // Now and then end exactly at the arena's last byte.
  if (pick(rng, 0, 15) == 0) t.dst_offset = static_cast<uint32_t>(dst_room);
  return t;
}

// Both ways a transfer gets performed: by the thread that waits for it (the
// default, for small transfers) and by the worker thread (every transfer).
constexpr DmaOptions kPerformers[] = {DmaOptions{}, DmaOptions{.worker_min_bytes = 0}};

std::string performer_name(const DmaOptions& o) {
  return o.worker_min_bytes == 0 ? "worker performs" : "waiter performs";
}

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

TEST(DmaTransfer, BytesRowsAndDescription) {
  const DmaTransfer t{.src_level = MemLevel::l3,
                      .src_offset = 4096,
                      .dst_level = MemLevel::l2,
                      .dst_offset = 0,
                      .inner_bytes = 64,
                      .count_1 = 3,
                      .src_stride_1 = 128,
                      .dst_stride_1 = 64,
                      .count_2 = 2,
                      .src_stride_2 = 512,
                      .dst_stride_2 = 192};
  EXPECT_EQ(transfer_bytes(t), 384u);
  EXPECT_EQ(transfer_rows(t), 6u);
  EXPECT_EQ(describe(t), "L3[4096] -> L2[0], 2 x 3 x 64 bytes, strides src 128/512 dst 64/192");
}

TEST(DmaEngine, RandomTransfersMatchThePlainReferenceCopy) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    std::mt19937 rng(1234);
    Memories mem(kSizes);
    fill_random(mem, rng);
    Image expected = snapshot(mem);
    DmaEngine dma(mem, options);
    DmaCounters expected_counts;
    for (int batch = 0; batch < 20; ++batch) {
      // Issued back to back; FIFO order makes the sequential reference exact.
      for (int i = 0; i < 40; ++i) {
        const DmaTransfer t = random_transfer(rng, mem);
        ASSERT_NO_THROW(validate_transfer(mem, t)) << describe(t);
        reference_copy(expected, t);
        auto& d =
            expected_counts
                .by_direction[static_cast<size_t>(t.src_level)][static_cast<size_t>(t.dst_level)];
        d.bytes += uint64_t{t.inner_bytes} * t.count_1 * t.count_2;
        d.rows += uint64_t{t.count_1} * t.count_2;
        d.transfers += 1;
        dma.issue(t);
      }
      dma.wait_all();
      expect_same(expected, mem);
    }
    EXPECT_EQ(dma.counters(), expected_counts);
    EXPECT_EQ(dma.counters().total_transfers(), 800u);
  }
}

TEST(DmaEngine, CountsBytesTransfersAndRowsPerDirection) {
  Memories mem(kSizes);
  DmaEngine dma(mem);
  // L3 -> L2: one 1-D transfer of 1000 bytes.
  dma.issue({.src_level = MemLevel::l3,
             .src_offset = 0,
             .dst_level = MemLevel::l2,
             .dst_offset = 0,
             .inner_bytes = 1000});
  // L2 -> L1: a 2-D tile of 5 rows of 12 bytes, twice.
  const DmaTransfer tile{.src_level = MemLevel::l2,
                         .src_offset = 0,
                         .dst_level = MemLevel::l1,
                         .dst_offset = 0,
                         .inner_bytes = 12,
                         .count_1 = 5,
                         .src_stride_1 = 40,
                         .dst_stride_1 = 12};
  dma.issue(tile);
  dma.issue(tile);
  // L1 -> L2: a 3-D block 2 x 3 x 4.
  dma.issue({.src_level = MemLevel::l1,
             .src_offset = 0,
             .dst_level = MemLevel::l2,
             .dst_offset = 100,
             .inner_bytes = 4,
             .count_1 = 3,
             .src_stride_1 = 4,
             .dst_stride_1 = 16,
             .count_2 = 2,
             .src_stride_2 = 12,
             .dst_stride_2 = 64});
  dma.wait_all();
  const DmaCounters c = dma.counters();
  EXPECT_EQ(c.bytes(MemLevel::l3, MemLevel::l2), 1000u);
  EXPECT_EQ(c.transfers(MemLevel::l3, MemLevel::l2), 1u);
  EXPECT_EQ(c.at(MemLevel::l3, MemLevel::l2).rows, 1u);
  EXPECT_EQ(c.bytes(MemLevel::l2, MemLevel::l1), 120u);
  EXPECT_EQ(c.transfers(MemLevel::l2, MemLevel::l1), 2u);
  EXPECT_EQ(c.at(MemLevel::l2, MemLevel::l1).rows, 10u);
  EXPECT_EQ(c.bytes(MemLevel::l1, MemLevel::l2), 24u);
  EXPECT_EQ(c.at(MemLevel::l1, MemLevel::l2).rows, 6u);
  EXPECT_EQ(c.bytes(MemLevel::l2, MemLevel::l3), 0u);
  EXPECT_EQ(c.total_bytes(), 1144u);
  EXPECT_EQ(c.total_transfers(), 4u);
  std::ostringstream text;
  text << c;
  EXPECT_EQ(text.str(),
            "L1->L2 24 B in 1 transfers (6 rows), L2->L1 120 B in 2 transfers (10 rows), "
            "L3->L2 1000 B in 1 transfers (1 rows)");

  // Per-layer figures are snapshot differences.
  dma.issue(tile);
  dma.wait_all();
  const DmaCounters layer = dma.counters() - c;
  DmaCounters one_tile;
  one_tile.at(MemLevel::l2, MemLevel::l1) = {60, 1, 5};
  EXPECT_EQ(layer, one_tile);
  dma.reset_counters();
  EXPECT_EQ(dma.counters(), DmaCounters{});
  std::ostringstream none;
  none << DmaCounters{};
  EXPECT_EQ(none.str(), "no transfers");
}

TEST(DmaEngine, OutOfRangeTransfersAreRejectedBeforeCopying) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    constexpr uint32_t kU32Max = std::numeric_limits<uint32_t>::max();
    const DmaTransfer base{.src_level = MemLevel::l2,
                           .src_offset = 0,
                           .dst_level = MemLevel::l1,
                           .dst_offset = 0,
                           .inner_bytes = 16,
                           .count_1 = 4,
                           .src_stride_1 = 32,
                           .dst_stride_1 = 16};
    std::vector<std::pair<std::string, DmaTransfer>> bad;
    auto add = [&](std::string what, auto&& change) {
      DmaTransfer t = base;
      change(t);
      bad.emplace_back(std::move(what), t);
    };
    add("destination", [](DmaTransfer& t) { t.dst_offset = 8192 - 63; });  // needs 64
    add("source", [](DmaTransfer& t) { t.src_offset = 32768 - 111; });     // needs 3*32+16 = 112
    add("destination", [](DmaTransfer& t) { t.dst_offset = kU32Max; });
    add("source", [](DmaTransfer& t) { t.src_stride_1 = kU32Max; });
    add("source", [](DmaTransfer& t) {
      t.count_1 = kU32Max, t.src_stride_1 = kU32Max, t.count_2 = kU32Max, t.src_stride_2 = kU32Max;
      t.src_offset = kU32Max;
    });
    add("destination", [](DmaTransfer& t) { t.count_2 = 2, t.dst_stride_2 = 8192; });
    add("source", [](DmaTransfer& t) {
      t.inner_bytes = kU32Max;
      t.count_1 = 1;
    });
    add("empty", [](DmaTransfer& t) { t.inner_bytes = 0; });
    add("empty", [](DmaTransfer& t) { t.count_1 = 0; });
    add("empty", [](DmaTransfer& t) { t.count_2 = 0; });
    add("unknown", [](DmaTransfer& t) { t.src_level = static_cast<MemLevel>(3); });
    add("unknown", [](DmaTransfer& t) { t.dst_level = static_cast<MemLevel>(200); });

    std::mt19937 rng(7);
    Memories mem(kSizes);
    fill_random(mem, rng);
    const Image before = snapshot(mem);
    DmaEngine dma(mem, options);
    for (const auto& [what, t] : bad) {
      SCOPED_TRACE(describe(t));
      const Error sync = error_of([&] { validate_transfer(mem, t); });
      EXPECT_EQ(sync.code(), ErrorCode::invalid_plan);
      EXPECT_NE(std::string(sync.what()).find(what), std::string::npos) << sync.what();
      const DmaId id = dma.issue(t);
      const Error async = error_of([&] { dma.wait(id); });
      EXPECT_EQ(async.code(), ErrorCode::invalid_plan);
      EXPECT_NE(std::string(async.what()).find("DMA transfer " + std::to_string(id.value)),
                std::string::npos)
          << async.what();
      // Reported once: the failure is consumed by the wait.
      EXPECT_NO_THROW(dma.wait(id));
    }
    expect_same(before, mem);
    EXPECT_EQ(dma.counters(), DmaCounters{});
    // The same transfer ending exactly at the arena's end is fine.
    DmaTransfer fits = base;
    fits.dst_offset = 8192 - 64;
    dma.wait(dma.issue(fits));
    EXPECT_EQ(dma.counters().bytes(MemLevel::l2, MemLevel::l1), 64u);
  }
}

TEST(DmaEngine, WaitAllReportsTheFirstFailureAndLaterTransfersStillRun) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    Memories mem(kSizes);
    DmaEngine dma(mem, options);
    mem.bytes(MemLevel::l2, 0, 1)[0] = std::byte{42};
    const DmaTransfer bad{.src_level = MemLevel::l2,
                          .src_offset = 40000,
                          .dst_level = MemLevel::l1,
                          .dst_offset = 0,
                          .inner_bytes = 1};
    const DmaTransfer good{.src_level = MemLevel::l2,
                           .src_offset = 0,
                           .dst_level = MemLevel::l1,
                           .dst_offset = 5,
                           .inner_bytes = 1};
    const DmaId first = dma.issue(bad);
    dma.issue(bad);
    dma.issue(good);
    const Error e = error_of([&] { dma.wait_all(); });
    EXPECT_NE(std::string(e.what()).find("DMA transfer " + std::to_string(first.value)),
              std::string::npos)
        << e.what();
    EXPECT_EQ(mem.bytes(MemLevel::l1, 5, 1)[0], std::byte{42});
    EXPECT_NO_THROW(dma.wait_all());
    EXPECT_EQ(dma.counters().total_transfers(), 1u);
  }
}

TEST(DmaEngine, WaitOnASpecificIdAndFifoCompletion) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    std::mt19937 rng(99);
    Memories mem(kSizes);
    fill_random(mem, rng);
    Image expected = snapshot(mem);
    DmaEngine dma(mem, options);
    // A chain: L3 -> L2, then that L2 region -> L1. In-order completion makes
    // the second see the first's data.
    const DmaTransfer big{.src_level = MemLevel::l3,
                          .src_offset = 0,
                          .dst_level = MemLevel::l2,
                          .dst_offset = 0,
                          .inner_bytes = 256,
                          .count_1 = 64,
                          .src_stride_1 = 1024,
                          .dst_stride_1 = 256};
    const DmaTransfer chained{.src_level = MemLevel::l2,
                              .src_offset = 256 * 63,
                              .dst_level = MemLevel::l1,
                              .dst_offset = 0,
                              .inner_bytes = 256};
    const DmaTransfer other{.src_level = MemLevel::l3,
                            .src_offset = 60000,
                            .dst_level = MemLevel::l1,
                            .dst_offset = 4096,
                            .inner_bytes = 100};
    std::vector<DmaId> ids;
    for (int i = 0; i < 10; ++i) ids.push_back(dma.issue(big));
    const DmaId chain_id = dma.issue(chained);
    const DmaId other_id = dma.issue(other);
    for (int i = 0; i < 10; ++i) reference_copy(expected, big);
    reference_copy(expected, chained);
    EXPECT_LT(ids.front(), ids.back());
    EXPECT_LT(ids.back(), chain_id);
    dma.wait(chain_id);
    for (DmaId id : ids) EXPECT_TRUE(dma.is_complete(id));
    EXPECT_TRUE(dma.is_complete(chain_id));
    // The chained transfer's bytes are final once its own wait returned.
    const auto& l1 = expected[static_cast<size_t>(MemLevel::l1)];
    auto actual = mem.bytes(MemLevel::l1, 0, 256);
    for (size_t i = 0; i < 256; ++i) ASSERT_EQ(std::to_integer<uint8_t>(actual[i]), l1[i]) << i;
    dma.wait(other_id);
    reference_copy(expected, other);
    expect_same(expected, mem);
    // Earlier ids can still be waited on.
    dma.wait(ids.front());
  }
}

TEST(DmaEngine, WaitingOnAnIdNeverIssuedIsAnInternalError) {
  Memories mem(kSizes);
  DmaEngine dma(mem);
  EXPECT_EQ(error_of([&] { dma.wait(DmaId{0}); }).code(), ErrorCode::internal);
  EXPECT_EQ(error_of([&] { dma.wait(DmaId{1}); }).code(), ErrorCode::internal);
  EXPECT_EQ(error_of([&] { dma.is_complete(DmaId{1}); }).code(), ErrorCode::internal);
  EXPECT_NO_THROW(dma.wait_all());  // nothing issued: nothing to wait for
}

TEST(DmaEngine, OverlappingUseFromTheCluster) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    // Every core double-buffers its own L2 slice into its own L1 buffers: it
    // issues chunk k + 1 before checking chunk k, and waits on its own ids
    // while the other cores' transfers are in flight.
    constexpr int kCores = 8, kChunks = 24;
    constexpr uint32_t kChunkBytes = 96, kSliceBytes = kChunks * kChunkBytes;
    for (int host : {1, 2, 8}) {
      SCOPED_TRACE(std::to_string(host) + " host threads");
      std::mt19937 rng(static_cast<uint32_t>(host));
      Memories mem(kSizes);
      fill_random(mem, rng);
      const Image before = snapshot(mem);
      DmaEngine dma(mem, options);
      ClusterTeam team(kCores, host);
      std::vector<int> mismatches(kCores, 0);
      auto load = [&](int core, int chunk) {
        return dma.issue({.src_level = MemLevel::l2,
                          .src_offset = static_cast<uint32_t>(core) * kSliceBytes +
                                        static_cast<uint32_t>(chunk) * kChunkBytes,
                          .dst_level = MemLevel::l1,
                          .dst_offset = static_cast<uint32_t>(core) * 2 * kChunkBytes +
                                        static_cast<uint32_t>(chunk % 2) * kChunkBytes,
                          .inner_bytes = kChunkBytes});
      };
      team.fork([&](int core) {
        DmaId next = load(core, 0);
        for (int chunk = 0; chunk < kChunks; ++chunk) {
          const DmaId current = next;
          dma.wait(current);
          if (chunk + 1 < kChunks) next = load(core, chunk + 1);
          const auto buffer = mem.bytes(MemLevel::l1,
                                        static_cast<uint64_t>(core) * 2 * kChunkBytes +
                                            static_cast<uint64_t>(chunk % 2) * kChunkBytes,
                                        kChunkBytes);
          const auto& l2 = before[static_cast<size_t>(MemLevel::l2)];
          for (uint32_t i = 0; i < kChunkBytes; ++i) {
            const uint64_t src = static_cast<uint64_t>(core) * kSliceBytes +
                                 static_cast<uint64_t>(chunk) * kChunkBytes + i;
            if (std::to_integer<uint8_t>(buffer[i]) != l2[src])
              ++mismatches[static_cast<size_t>(core)];
          }
          // Write back a result through the DMA as well (L1 -> L3).
          dma.wait(dma.issue({.src_level = MemLevel::l1,
                              .src_offset = static_cast<uint32_t>(core) * 2 * kChunkBytes +
                                            static_cast<uint32_t>(chunk % 2) * kChunkBytes,
                              .dst_level = MemLevel::l3,
                              .dst_offset = static_cast<uint32_t>(core) * kSliceBytes +
                                            static_cast<uint32_t>(chunk) * kChunkBytes,
                              .inner_bytes = kChunkBytes}));
        }
      });
      dma.wait_all();
      for (int core = 0; core < kCores; ++core) EXPECT_EQ(mismatches[static_cast<size_t>(core)], 0);
      // L3 now holds the eight L2 slices.
      const auto l3 = mem.bytes(MemLevel::l3, 0, kCores * kSliceBytes);
      const auto& l2 = before[static_cast<size_t>(MemLevel::l2)];
      for (uint32_t i = 0; i < kCores * kSliceBytes; ++i) {
        ASSERT_EQ(std::to_integer<uint8_t>(l3[i]), l2[i]) << i;
      }
      const DmaCounters c = dma.counters();
      EXPECT_EQ(c.bytes(MemLevel::l2, MemLevel::l1), uint64_t{kCores} * kSliceBytes);
      EXPECT_EQ(c.bytes(MemLevel::l1, MemLevel::l3), uint64_t{kCores} * kSliceBytes);
      EXPECT_EQ(c.transfers(MemLevel::l2, MemLevel::l1), uint64_t{kCores} * kChunks);
    }
  }
}

TEST(DmaEngine, TransfersIntoGuardZonesAreDetected) {
  Memories mem(kSizes, CheckMode::checked);
  DmaEngine dma(mem);
  const BufferRange live[] = {{0, 64}};
  mem.guard(MemLevel::l1, live);
  dma.wait(dma.issue({.src_level = MemLevel::l2,
                      .src_offset = 0,
                      .dst_level = MemLevel::l1,
                      .dst_offset = 0,
                      .inner_bytes = 64}));
  EXPECT_NO_THROW(mem.verify_guards(MemLevel::l1, "in bounds"));
  // One byte too many: lands in the guard zone right after the buffer.
  dma.wait(dma.issue({.src_level = MemLevel::l2,
                      .src_offset = 0,
                      .dst_level = MemLevel::l1,
                      .dst_offset = 1,
                      .inner_bytes = 64}));
  const Error e = error_of([&] { mem.verify_guards(MemLevel::l1, "tile load"); });
  EXPECT_NE(std::string(e.what()).find("L1 byte 64 "), std::string::npos) << e.what();
}

TEST(DmaEngine, DestructionFinishesQueuedTransfers) {
  for (const DmaOptions& options : kPerformers) {
    SCOPED_TRACE(performer_name(options));
    std::mt19937 rng(5);
    Memories mem(kSizes);
    fill_random(mem, rng);
    Image expected = snapshot(mem);
    {
      DmaEngine dma(mem, options);
      for (int i = 0; i < 200; ++i) {
        const DmaTransfer t = random_transfer(rng, mem);
        reference_copy(expected, t);
        dma.issue(t);
      }
    }
    expect_same(expected, mem);
  }
}

TEST(DmaEngine, SmallTransfersWaitForTheirWaiterAndBatchesKeepIssueOrder) {
  std::mt19937 rng(21);
  Memories mem(kSizes);
  fill_random(mem, rng);
  Image expected = snapshot(mem);
  DmaEngine dma(mem);  // default: small transfers are left to the waiter
  const DmaTransfer rows{.src_level = MemLevel::l2,
                         .src_offset = 64,
                         .dst_level = MemLevel::l1,
                         .dst_offset = 0,
                         .inner_bytes = 32,
                         .count_1 = 4,
                         .src_stride_1 = 100,
                         .dst_stride_1 = 32};
  // Reads what `rows` writes: only correct if performed after it.
  const DmaTransfer back{.src_level = MemLevel::l1,
                         .src_offset = 0,
                         .dst_level = MemLevel::l3,
                         .dst_offset = 512,
                         .inner_bytes = 128};
  EXPECT_EQ(dma.issue(std::span<const DmaTransfer>{}), DmaId{});
  const DmaTransfer both[] = {rows, back};
  const DmaId last = dma.issue(both);
  EXPECT_EQ(last, DmaId{2});
  // Asynchronous: issue() copied nothing, and no worker took them either.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(dma.is_complete(DmaId{1}));
  expect_same(expected, mem);
  reference_copy(expected, rows);
  reference_copy(expected, back);
  dma.wait(last);
  EXPECT_TRUE(dma.is_complete(DmaId{1}));
  expect_same(expected, mem);
  EXPECT_EQ(dma.counters().total_transfers(), 2u);
}

TEST(DmaEngine, BigTransfersCompleteOnTheWorkerWithoutAWait) {
  std::mt19937 rng(22);
  Memories mem(kSizes);
  fill_random(mem, rng);
  Image expected = snapshot(mem);
  DmaEngine dma(mem, DmaOptions{.worker_min_bytes = 4096});
  const DmaTransfer small{.src_level = MemLevel::l3,
                          .src_offset = 0,
                          .dst_level = MemLevel::l2,
                          .dst_offset = 0,
                          .inner_bytes = 1000};
  const DmaTransfer big{.src_level = MemLevel::l3,
                        .src_offset = 1000,
                        .dst_level = MemLevel::l2,
                        .dst_offset = 8192,
                        .inner_bytes = 3500};  // 4500 bytes outstanding: the worker's
  dma.issue(small);
  const DmaId id = dma.issue(big);
  reference_copy(expected, small);
  reference_copy(expected, big);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!dma.is_complete(id) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(dma.is_complete(id));
  expect_same(expected, mem);
  EXPECT_EQ(dma.counters().bytes(MemLevel::l3, MemLevel::l2), 4500u);
  dma.wait(id);
}

}  // namespace
}  // namespace wren::runtime
