#include "wren/runtime/cluster_team.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "watchdog.h"
#include "wren/base/error.h"

namespace wren::runtime {
namespace {

using namespace std::chrono_literals;

struct TeamShape {
  int cores;
  int host_threads;
};

std::vector<TeamShape> all_shapes() {
  std::vector<TeamShape> shapes;
  for (int cores = 1; cores <= ClusterTeam::kMaxCores; ++cores) {
    for (int host : {1, 2, 8}) shapes.push_back({cores, host});
  }
  return shapes;
}

std::string shape_name(const TeamShape& s) {
  return std::to_string(s.cores) + " cores, " + std::to_string(s.host_threads) + " host threads";
}

TEST(ClusterTeam, ForkRunsEveryCoreIdExactlyOnce) {
  test::Watchdog watchdog(120s, "fork every core id");
  for (const auto& shape : all_shapes()) {
    SCOPED_TRACE(shape_name(shape));
    ClusterTeam team(shape.cores, shape.host_threads);
    EXPECT_EQ(team.num_cores(), shape.cores);
    EXPECT_EQ(team.host_threads(), std::min(shape.host_threads, shape.cores));
    std::vector<std::atomic<int>> calls(ClusterTeam::kMaxCores);
    std::atomic<int> out_of_range{0};
    team.fork([&](int core_id) {
      if (core_id < 0 || core_id >= shape.cores) {
        ++out_of_range;
        return;
      }
      ++calls[static_cast<size_t>(core_id)];
    });
    EXPECT_EQ(out_of_range.load(), 0);
    for (int core = 0; core < ClusterTeam::kMaxCores; ++core) {
      EXPECT_EQ(calls[static_cast<size_t>(core)].load(), core < shape.cores ? 1 : 0)
          << "core " << core;
    }
  }
}

TEST(ClusterTeam, EachCoreIsItsOwnPersistentThread) {
  ClusterTeam team(8, 2);
  std::vector<std::thread::id> first(8), second(8);
  team.fork([&](int core_id) { first[static_cast<size_t>(core_id)] = std::this_thread::get_id(); });
  team.fork(
      [&](int core_id) { second[static_cast<size_t>(core_id)] = std::this_thread::get_id(); });
  EXPECT_EQ(first, second);
  EXPECT_EQ(std::set<std::thread::id>(first.begin(), first.end()).size(), 8u);
  EXPECT_EQ(std::count(first.begin(), first.end(), std::this_thread::get_id()), 0);
}

TEST(ClusterTeam, RejectsBadCoreAndThreadCounts) {
  for (int cores : {-1, 0, 9, 64}) {
    try {
      ClusterTeam team(cores, 1);
      ADD_FAILURE() << cores << " cores accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_config);
      EXPECT_NE(std::string(e.what()).find(std::to_string(cores)), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ClusterTeam(4, -1), Error);
  EXPECT_EQ(ClusterTeam(2, 8).host_threads(), 2);
  const int automatic = ClusterTeam(8, 0).host_threads();
  EXPECT_GE(automatic, 1);
  EXPECT_LE(automatic, 8);
}

TEST(ClusterTeam, AtMostHostThreadsCoresRunAtOnceAlsoAcrossBarriers) {
  test::Watchdog watchdog(120s, "host thread bound");
  for (int host : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(host) + " host threads");
    ClusterTeam team(8, host);
    std::atomic<int> running{0};
    std::atomic<int> max_running{0};
    auto busy = [&] {
      const int now = ++running;
      int seen = max_running.load();
      while (now > seen && !max_running.compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(200us);
      --running;
    };
    team.fork([&](int) {
      busy();
      team.barrier();
      busy();
      team.barrier();
      busy();
    });
    EXPECT_GE(max_running.load(), 1);
    EXPECT_LE(max_running.load(), host);
  }
}

TEST(ClusterTeam, BarrierSeparatesPhases) {
  test::Watchdog watchdog(120s, "barrier phases");
  constexpr int kPhases = 40;
  for (const auto& shape : all_shapes()) {
    SCOPED_TRACE(shape_name(shape));
    ClusterTeam team(shape.cores, shape.host_threads);
    // Plain ints on purpose: the barrier must order them (TSan checks it).
    std::vector<int> phase_of(static_cast<size_t>(shape.cores), -1);
    std::vector<int> wrong(static_cast<size_t>(shape.cores), 0);
    team.fork([&](int core_id) {
      for (int phase = 0; phase < kPhases; ++phase) {
        phase_of[static_cast<size_t>(core_id)] = phase;
        team.barrier();
        for (int other = 0; other < shape.cores; ++other) {
          if (phase_of[static_cast<size_t>(other)] != phase) ++wrong[static_cast<size_t>(core_id)];
        }
        team.barrier();
      }
    });
    for (int core = 0; core < shape.cores; ++core) {
      EXPECT_EQ(wrong[static_cast<size_t>(core)], 0) << "core " << core;
      EXPECT_EQ(phase_of[static_cast<size_t>(core)], kPhases - 1);
    }
  }
}

TEST(ClusterTeam, TenThousandForkJoinCyclesDoNotHang) {
  test::Watchdog watchdog(300s, "10000 fork/join cycles");
  constexpr int kCycles = 10000;
  for (int host : {8, 2}) {
    SCOPED_TRACE(std::to_string(host) + " host threads");
    ClusterTeam team(8, host);
    std::vector<int> per_core(8, 0);
    for (int cycle = 0; cycle < kCycles; ++cycle) {
      team.fork([&](int core_id) { ++per_core[static_cast<size_t>(core_id)]; });
    }
    for (int core = 0; core < 8; ++core) EXPECT_EQ(per_core[static_cast<size_t>(core)], kCycles);
    EXPECT_EQ(team.fork_count(), static_cast<uint64_t>(kCycles));
  }
}

TEST(ClusterTeam, RepeatedForksWithBarriersDoNotHang) {
  test::Watchdog watchdog(300s, "forks with barriers");
  for (int cores : {3, 5, 7, 8}) {
    ClusterTeam team(cores, 1);
    int total = 0;
    std::vector<int> contribution(static_cast<size_t>(cores), 0);
    for (int cycle = 0; cycle < 500; ++cycle) {
      team.fork([&](int core_id) {
        contribution[static_cast<size_t>(core_id)] = cycle + core_id;
        team.barrier();
        if (core_id == 0) {
          for (int v : contribution) total += v;
        }
      });
    }
    // sum over cycles and cores of (cycle + core) = cores * sum(cycle) + 500 * sum(core)
    const int expected = cores * (499 * 500 / 2) + 500 * (cores * (cores - 1) / 2);
    EXPECT_EQ(total, expected) << cores << " cores";
  }
}

TEST(ClusterTeam, ExceptionIsRethrownOnTheCallerAndTeamStaysUsable) {
  ClusterTeam team(8, 2);
  try {
    team.fork([](int core_id) {
      if (core_id == 3) fail(ErrorCode::invalid_data, "core {} failed", core_id);
    });
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::invalid_data);
    EXPECT_STREQ(e.what(), "core 3 failed");
  }
  std::atomic<int> calls{0};
  team.fork([&](int) { ++calls; });
  EXPECT_EQ(calls.load(), 8);
}

TEST(ClusterTeam, LowestFailingCoreIsReported) {
  ClusterTeam team(8, 8);
  for (int repeat = 0; repeat < 20; ++repeat) {
    try {
      team.fork([](int core_id) {
        if (core_id == 6 || core_id == 2 || core_id == 7) {
          throw std::runtime_error("core " + std::to_string(core_id));
        }
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "core 2");
    }
  }
}

TEST(ClusterTeam, NonStandardExceptionsPropagate) {
  ClusterTeam team(4, 1);
  EXPECT_THROW(team.fork([](int core_id) {
    if (core_id == 1) throw 42;
  }),
               int);
}

TEST(ClusterTeam, ExceptionReleasesCoresWaitingInABarrier) {
  test::Watchdog watchdog(120s, "exception with waiting cores");
  for (int host : {1, 2, 8}) {
    SCOPED_TRACE(std::to_string(host) + " host threads");
    ClusterTeam team(8, host);
    std::atomic<int> passed_second_barrier{0};
    try {
      team.fork([&](int core_id) {
        team.barrier();
        if (core_id == 5) fail(ErrorCode::mismatch, "core 5 gave up");
        team.barrier();
        ++passed_second_barrier;
      });
      ADD_FAILURE() << "no exception";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::mismatch);
      EXPECT_STREQ(e.what(), "core 5 gave up");
    }
    EXPECT_EQ(passed_second_barrier.load(), 0);
    // The barrier state is reset: a full fork with barriers works again.
    std::atomic<int> after{0};
    team.fork([&](int) {
      team.barrier();
      ++after;
      team.barrier();
    });
    EXPECT_EQ(after.load(), 8);
  }
}

TEST(ClusterTeam, NestedForkAndBarrierOutsideForkAreInternalErrors) {
  ClusterTeam team(2, 2);
  try {
    team.fork([&](int core_id) {
      if (core_id == 0) team.fork([](int) {});
    });
    ADD_FAILURE() << "nested fork accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::internal);
  }
  try {
    team.barrier();
    ADD_FAILURE() << "barrier outside a fork accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::internal);
  }
}

TEST(ClusterTeam, AcceptsStdFunctionAndCountsForks) {
  ClusterTeam team(3, 2);
  std::atomic<int> sum{0};
  const std::function<void(int)> fn = [&](int core_id) { sum += core_id + 1; };
  team.fork(fn);
  team.fork(fn);
  EXPECT_EQ(sum.load(), 2 * (1 + 2 + 3));
  EXPECT_EQ(team.fork_count(), 2u);
}

TEST(ClusterTeam, ForksFromSeveralOutsideThreadsAreSerialised) {
  test::Watchdog watchdog(120s, "concurrent forkers");
  ClusterTeam team(4, 2);
  std::vector<int> per_core(4, 0);  // plain ints: forks must not overlap
  auto forker = [&] {
    for (int i = 0; i < 200; ++i) {
      team.fork([&](int core_id) {
        ++per_core[static_cast<size_t>(core_id)];
        team.barrier();
      });
    }
  };
  std::thread a(forker), b(forker);
  a.join();
  b.join();
  for (int v : per_core) EXPECT_EQ(v, 400);
}

TEST(ClusterTeam, CreatingAndDestroyingTeamsJoinsCleanly) {
  test::Watchdog watchdog(120s, "team destruction");
  for (int i = 0; i < 100; ++i) {
    ClusterTeam idle(1 + i % 8, 1 + i % 3);
    if (i % 2 == 0) {
      std::atomic<int> calls{0};
      idle.fork([&](int) { ++calls; });
      EXPECT_EQ(calls.load(), idle.num_cores());
    }
  }
}

// Threads of this process (Linux: one /proc/self/task entry each).
int process_threads() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}

// Fast mode's team (8 shares on 2 threads) runs only fork_independent():
// one runner thread, not 8; the other cores start with the first fork().
TEST(ClusterTeamIndependent, OnlyTheRunnersStartUntilTheFirstFork) {
  if (!std::filesystem::exists("/proc/self/task")) GTEST_SKIP() << "no /proc";
  test::Watchdog watchdog(60s, "lazy threads");
  const int before = process_threads();
  ClusterTeam team(8, 2);
  for (int i = 0; i < 10; ++i) team.fork_independent([](int) {});
  EXPECT_EQ(process_threads() - before, 1);
  std::atomic<int> calls{0};
  team.fork([&](int) {
    ++calls;
    team.barrier();
  });
  EXPECT_EQ(calls.load(), 8);
  EXPECT_EQ(process_threads() - before, 8);
  for (int i = 0; i < 10; ++i) team.fork_independent([](int) {});
  EXPECT_EQ(process_threads() - before, 8);
}

TEST(ClusterTeamIndependent, RunsEveryCoreIdOnceOnAtMostHostThreads) {
  test::Watchdog watchdog(120s, "fork_independent");
  for (const auto& shape : all_shapes()) {
    SCOPED_TRACE(shape_name(shape));
    ClusterTeam team(shape.cores, shape.host_threads);
    for (int repeat = 0; repeat < 20; ++repeat) {
      std::vector<int> calls(8, 0);  // plain ints: each core id has one writer
      std::vector<std::thread::id> thread_of(8);
      team.fork_independent([&](int core_id) {
        ++calls[static_cast<size_t>(core_id)];
        thread_of[static_cast<size_t>(core_id)] = std::this_thread::get_id();
      });
      for (int core = 0; core < 8; ++core) {
        EXPECT_EQ(calls[static_cast<size_t>(core)], core < shape.cores ? 1 : 0) << "core " << core;
      }
      const std::set<std::thread::id> threads(thread_of.begin(), thread_of.begin() + shape.cores);
      EXPECT_LE(static_cast<int>(threads.size()), team.host_threads());
      // The caller runs the first block.
      EXPECT_EQ(thread_of[0], std::this_thread::get_id());
    }
    EXPECT_EQ(team.fork_count(), 20u);
  }
}

TEST(ClusterTeamIndependent, ManyCyclesMixedWithForks) {
  test::Watchdog watchdog(300s, "fork_independent cycles");
  for (int host : {1, 2, 8}) {
    ClusterTeam team(8, host);
    std::vector<int> per_core(8, 0);
    for (int cycle = 0; cycle < 3000; ++cycle) {
      auto bump = [&](int core_id) { ++per_core[static_cast<size_t>(core_id)]; };
      if (cycle % 3 == 0) {
        team.fork(bump);
      } else {
        team.fork_independent(bump);
      }
    }
    for (int v : per_core) EXPECT_EQ(v, 3000) << host << " host threads";
  }
}

TEST(ClusterTeamIndependent, BarrierAndNestedForksAreInternalErrors) {
  for (int host : {1, 2, 8}) {
    SCOPED_TRACE(std::to_string(host) + " host threads");
    ClusterTeam team(8, host);
    for (int calling_core : {0, 7}) {
      try {
        team.fork_independent([&](int core_id) {
          if (core_id == calling_core) team.barrier();
        });
        ADD_FAILURE() << "barrier accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::internal);
      }
      try {
        team.fork_independent([&](int core_id) {
          if (core_id == calling_core) team.fork([](int) {});
        });
        ADD_FAILURE() << "nested fork accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::internal);
      }
      try {
        team.fork_independent([&](int core_id) {
          if (core_id == calling_core) team.fork_independent([](int) {});
        });
        ADD_FAILURE() << "nested fork_independent accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::internal);
      }
    }
    // Barriers still work in a normal fork afterwards.
    std::atomic<int> after{0};
    team.fork([&](int) {
      team.barrier();
      ++after;
    });
    EXPECT_EQ(after.load(), 8);
  }
}

TEST(ClusterTeamIndependent, LowestFailingCoreIsReportedAndOthersStillRun) {
  for (int host : {1, 2, 8}) {
    ClusterTeam team(8, host);
    std::atomic<int> ran{0};
    try {
      team.fork_independent([&](int core_id) {
        ++ran;
        if (core_id == 3 || core_id == 6) fail(ErrorCode::invalid_data, "core {}", core_id);
      });
      ADD_FAILURE() << "no exception";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "core 3");
    }
    EXPECT_EQ(ran.load(), 8);
  }
}

TEST(ClusterTeamIndependent, ThreadCapBoundsTheHostThreadsUsed) {
  test::Watchdog watchdog(120s, "fork_independent thread cap");
  for (int host : {1, 2, 8}) {
    SCOPED_TRACE(std::to_string(host) + " host threads");
    ClusterTeam team(8, host);
    for (int cap : {-1, 0, 1, 2, 3, 8, 100}) {
      SCOPED_TRACE("cap " + std::to_string(cap));
      for (int repeat = 0; repeat < 20; ++repeat) {
        std::vector<int> calls(8, 0);
        std::vector<std::thread::id> thread_of(8);
        team.fork_independent(
            [&](int core_id) {
              ++calls[static_cast<size_t>(core_id)];
              thread_of[static_cast<size_t>(core_id)] = std::this_thread::get_id();
            },
            cap);
        for (int v : calls) EXPECT_EQ(v, 1);
        const std::set<std::thread::id> threads(thread_of.begin(), thread_of.end());
        EXPECT_LE(static_cast<int>(threads.size()), std::clamp(cap, 1, host));
        if (cap <= 1) {
          EXPECT_EQ(threads, std::set{std::this_thread::get_id()});
        }
      }
    }
    EXPECT_EQ(team.fork_count(), 7u * 20u);
  }
}

TEST(ClusterTeamIndependent, AStalledRunnerSendsTheNextForksToTheCaller) {
  test::Watchdog watchdog(120s, "stalled runner");
  ClusterTeam team(8, 2);
  const std::thread::id caller = std::this_thread::get_id();
  // Until a runner takes part: it then holds the join for 20 ms while the
  // caller had nothing left to do, which is what a descheduled runner does.
  bool stalled = false;
  const auto give_up = std::chrono::steady_clock::now() + 30s;
  while (!stalled && std::chrono::steady_clock::now() < give_up) {
    std::atomic<bool> runner_ran{false};
    team.fork_independent([&](int) {
      if (std::this_thread::get_id() == caller) return;
      runner_ran = true;
      std::this_thread::sleep_for(20ms);
    });
    stalled = runner_ran;
  }
  ASSERT_TRUE(stalled) << "no runner took an offer in 30 s";
  for (int i = 0; i < ClusterTeam::kSerialForksAfterStall; ++i) {
    std::vector<std::thread::id> thread_of(8);
    team.fork_independent(
        [&](int core_id) { thread_of[static_cast<size_t>(core_id)] = std::this_thread::get_id(); });
    EXPECT_EQ(std::set<std::thread::id>(thread_of.begin(), thread_of.end()), std::set{caller})
        << "fork " << i << " after the stall";
  }
}

}  // namespace
}  // namespace wren::runtime
