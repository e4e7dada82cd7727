#include "wren/runtime/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "watchdog.h"
#include "wren/base/error.h"

namespace wren::runtime {
namespace {

using namespace std::chrono_literals;

struct Coverage {
  std::vector<int> hits;        // per index
  std::vector<int> owner;       // core that handled the index
  std::vector<int> calls;       // per core
  std::vector<int> bad_ranges;  // per core: ranges outside [0, n)
};

Coverage run_coverage(ClusterTeam& team, int n) {
  Coverage c{std::vector<int>(static_cast<size_t>(n), 0),
             std::vector<int>(static_cast<size_t>(n), -1),
             std::vector<int>(static_cast<size_t>(team.num_cores()), 0),
             std::vector<int>(static_cast<size_t>(team.num_cores()), 0)};
  std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
  parallel_for(team, n, [&](kernels::Range r, int core_id) {
    ++c.calls[static_cast<size_t>(core_id)];
    if (r.begin < 0 || r.end > n || (r.begin > r.end)) {
      ++c.bad_ranges[static_cast<size_t>(core_id)];
      return;
    }
    for (int i = r.begin; i < r.end; ++i) {
      ++hits[static_cast<size_t>(i)];
      c.owner[static_cast<size_t>(i)] = core_id;
    }
  });
  for (int i = 0; i < n; ++i) c.hits[static_cast<size_t>(i)] = hits[static_cast<size_t>(i)].load();
  return c;
}

void expect_pulp_nn_split(ClusterTeam& team, int n) {
  const int cores = team.num_cores();
  SCOPED_TRACE("n = " + std::to_string(n) + ", " + std::to_string(cores) + " cores, " +
               std::to_string(team.host_threads()) + " host threads");
  const Coverage c = run_coverage(team, n);
  for (int core = 0; core < cores; ++core) {
    EXPECT_EQ(c.calls[static_cast<size_t>(core)], 1) << "core " << core;
    EXPECT_EQ(c.bad_ranges[static_cast<size_t>(core)], 0) << "core " << core;
  }
  // PULP-NN: contiguous chunks of ceil(n / cores) in core order.
  const int chunk = (n + cores - 1) / cores;
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(c.hits[static_cast<size_t>(i)], 1) << "index " << i;
    EXPECT_EQ(c.owner[static_cast<size_t>(i)], i / chunk) << "index " << i;
  }
}

TEST(ParallelFor, FewerItemsThanCores) {
  ClusterTeam team(8, 2);
  for (int n : {0, 1, 7}) expect_pulp_nn_split(team, n);
}

TEST(ParallelFor, UnevenSplitsOnThreeFiveSevenCores) {
  for (int cores : {3, 5, 7}) {
    ClusterTeam team(cores, 2);
    expect_pulp_nn_split(team, 10);
  }
}

TEST(ParallelFor, EveryCoreCountAndHostThreadCount) {
  test::Watchdog watchdog(120s, "parallel_for coverage");
  for (int cores = 1; cores <= 8; ++cores) {
    for (int host : {1, 2, 8}) {
      ClusterTeam team(cores, host);
      for (int n : {0, 1, 2, 7, 8, 9, 10, 63, 64, 200, 1001}) expect_pulp_nn_split(team, n);
    }
  }
}

TEST(ParallelFor, EmptyRangesStillReachTheBarrier) {
  ClusterTeam team(8, 1);
  std::atomic<int> after_barrier{0};
  parallel_for(team, 3, [&](kernels::Range, int) {
    team.barrier();
    ++after_barrier;
  });
  EXPECT_EQ(after_barrier.load(), 8);
}

// A two-stage computation with a barrier between the stages, as a tiled
// kernel does; the result must equal the serial one for every team shape.
std::vector<int64_t> two_stage(ClusterTeam& team, int n) {
  std::vector<int64_t> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
  parallel_for(team, n, [&](kernels::Range r, int) {
    for (int i = r.begin; i < r.end; ++i) {
      a[static_cast<size_t>(i)] = (static_cast<int64_t>(i) * 2654435761LL) % 1000003;
    }
    team.barrier();
    for (int i = r.begin; i < r.end; ++i) {
      b[static_cast<size_t>(i)] = a[static_cast<size_t>(n - 1 - i)] * 3 - a[static_cast<size_t>(i)];
    }
  });
  return b;
}

TEST(ParallelFor, ResultsDoNotDependOnCoresOrHostThreads) {
  constexpr int n = 517;
  std::vector<int64_t> expected(n), a(n);
  for (int i = 0; i < n; ++i)
    a[static_cast<size_t>(i)] = (static_cast<int64_t>(i) * 2654435761LL) % 1000003;
  for (int i = 0; i < n; ++i) {
    expected[static_cast<size_t>(i)] =
        a[static_cast<size_t>(n - 1 - i)] * 3 - a[static_cast<size_t>(i)];
  }
  for (int cores = 1; cores <= 8; ++cores) {
    for (int host : {1, 2, 8}) {
      ClusterTeam team(cores, host);
      EXPECT_EQ(two_stage(team, n), expected) << cores << " cores, " << host << " host threads";
    }
  }
}

TEST(ParallelFor, IndependentForkGivesTheSameSplit) {
  for (int cores = 1; cores <= 8; ++cores) {
    for (int host : {1, 2, 8}) {
      ClusterTeam team(cores, host);
      for (int n : {0, 1, 7, 10, 64}) {
        std::vector<int> owner(static_cast<size_t>(n), -1);
        parallel_for_independent(team, n, [&](kernels::Range r, int core_id) {
          for (int i = r.begin; i < r.end; ++i) owner[static_cast<size_t>(i)] = core_id;
        });
        const int chunk = (n + cores - 1) / cores;
        for (int i = 0; i < n; ++i) EXPECT_EQ(owner[static_cast<size_t>(i)], i / chunk);
      }
    }
  }
}

TEST(ParallelFor, NegativeCountIsAnInternalError) {
  ClusterTeam team(2, 1);
  try {
    parallel_for(team, -1, [](kernels::Range, int) {});
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::internal);
  }
}

TEST(ParallelFor, ExceptionsPropagate) {
  ClusterTeam team(5, 2);
  EXPECT_THROW(parallel_for(team, 10,
                            [](kernels::Range r, int) {
                              if (r.begin <= 7 && 7 < r.end)
                                fail(ErrorCode::invalid_data, "item 7");
                            }),
               Error);
}

}  // namespace
}  // namespace wren::runtime
