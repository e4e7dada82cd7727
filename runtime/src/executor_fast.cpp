// Fast mode: whole layers on their L2 tensors, each node's kernel table
// entries (layer_kernel_table) across the host threads.
#include "wren/runtime/executor.h"

namespace wren::runtime {

void Executor::run_fast() {
  ClusterTeam& team = *team_;
  for (std::size_t ni = 0; ni < bound_.nodes.size(); ++ni) {
    const uint64_t forks_before = team.fork_count();
    for (const KernelCall& call : kernels_.node(ni)) run_kernel_call(team, call, bases_, isa_);
    LayerCounters& counters = result_.counters[ni];
    counters.kernel_calls = team.fork_count() - forks_before;
    counters.macs = static_cast<uint64_t>(kernels::params_macs(bound_.nodes[ni].params));
    collect(ni);
  }
}

}  // namespace wren::runtime
