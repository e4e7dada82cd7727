#include <vector>

#include "checked_error.h"
#include "wren/fuzz/targets.h"
#include "wren/runtime/memory.h"
#include "wren/runtime/plan_binding.h"
#include "wren/schema/plan_reader.h"

namespace wren::fuzz {

void plan_bind(std::span<const uint8_t> bytes) {
  expect_success_or_error([&] {
    const LoadedPlan plan =
        load_plan_bytes(std::vector<uint8_t>(bytes.begin(), bytes.end()), "fuzz.wplan");
    const runtime::Memories memories(runtime::plan_arena_sizes(plan));
    // As many cores as the plan was compiled for, so that binding goes past the core check.
    const int target_cores = plan->target() != nullptr ? plan->target()->cores() : 8;
    const int cores = target_cores >= 1 && target_cores <= 8 ? target_cores : 8;
    (void)runtime::bind_plan(plan, runtime::BindOptions{.cores = cores}, memories);
  });
}

}  // namespace wren::fuzz
