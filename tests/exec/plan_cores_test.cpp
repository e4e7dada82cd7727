// The plan's target cores are the executor's default: a plan compiled for a
// 4-core cluster runs with default options (4 emulated cores), gives the
// reference bits, and asking for more cores than the plan's is refused.
#include <gtest/gtest.h>

#include "exec_support.h"
#include "expect_error.h"
#include "random_net.h"

namespace wren::exec_test {
namespace {

using runtime::ExecMode;
using runtime::ExecOptions;

std::vector<uint8_t> compile_for_cores(const ir::Graph& g, int cores, uint32_t budget) {
  backend::Target t = target_with_budget(budget);
  t.cores = cores;
  return backend::compile_graph(g, t).plan_bytes;
}

TEST(PlanCores, AFourCorePlanRunsWithDefaultOptions) {
  const uint32_t seed = 4242;
  const ir::Graph g = RandomNetBuilder(seed).build();
  const std::vector<uint8_t> plan = compile_for_cores(g, 4, 4000);
  ASSERT_EQ(load_plan_bytes(plan, "p").plan()->target()->cores(), 4);
  const ir::TensorData input = random_input(g.tensor(g.input), seed);
  const std::vector<ir::TensorData> expected = ir::run_reference(g, input);
  for (ExecMode mode : {ExecMode::emulate, ExecMode::fast}) {
    SCOPED_TRACE(runtime::exec_mode_name(mode));
    runtime::Executor ex =
        make_executor(plan, ExecOptions{.mode = mode, .keep_layer_outputs = true});
    EXPECT_EQ(ex.options().cores, 4);
    const runtime::RunResult& r = ex.run(as_bytes(input));
    ASSERT_EQ(r.layers.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i)
      EXPECT_TRUE(same_layer(r.layers[i], expected[i])) << "layer " << i;
  }
  test::expect_error([&] { make_executor(plan, ExecOptions{.cores = 8}); },
                     ErrorCode::invalid_config,
                     "8 cores requested, the plan was compiled for 1..4");
  EXPECT_EQ(make_executor(plan, ExecOptions{.cores = 3}).options().cores, 3);
}

TEST(PlanCores, AnEightCorePlanDefaultsToEight) {
  const std::vector<uint8_t> plan = compile(RandomNetBuilder(7).build(), 4000);
  EXPECT_EQ(make_executor(plan, ExecOptions{}).options().cores, 8);
}

}  // namespace
}  // namespace wren::exec_test
