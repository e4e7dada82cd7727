// The one work-splitting helper of the cluster: forks the team and gives
// every core its PULP-NN chunk of [0, n) (kernels::split_range: chunk =
// ceil(n / cores), begin = min(chunk * core, n), end = min(begin + chunk, n)).
//
//   parallel_for(team, rows, [&](kernels::Range r, int core_id) {
//     for (int y = r.begin; y < r.end; ++y) ...
//   });
//
// fn(range, core_id) is called on every core, also when its range is empty
// (n < cores, or the last cores of an uneven split), so fn may call
// team.barrier(). Exceptions propagate as in ClusterTeam::fork().
#pragma once

#include "wren/base/error.h"
#include "wren/kernels/parallel_split.h"
#include "wren/runtime/cluster_team.h"

namespace wren::runtime {

template <typename Fn>
void parallel_for(ClusterTeam& team, int n, Fn&& fn) {
  if (n < 0) fail(ErrorCode::internal, "parallel_for: negative item count {}", n);
  const int cores = team.num_cores();
  team.fork([&](int core_id) { fn(kernels::split_range(n, core_id, cores), core_id); });
}

// The same split on ClusterTeam::fork_independent(): for bodies that never
// call team.barrier().
template <typename Fn>
void parallel_for_independent(ClusterTeam& team, int n, Fn&& fn) {
  if (n < 0) fail(ErrorCode::internal, "parallel_for_independent: negative item count {}", n);
  const int cores = team.num_cores();
  team.fork_independent([&](int core_id) { fn(kernels::split_range(n, core_id, cores), core_id); });
}

}  // namespace wren::runtime
