// Shared helpers of the executor tests: compiling graphs in-process at an L1
// budget, and running a plan in a given configuration.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/ir/ir.h"
#include "wren/ir/reference_executor.h"
#include "wren/runtime/executor.h"
#include "wren/schema/plan_reader.h"

namespace wren::exec_test {

// The default GAP8 target with the tile budget set directly: budgets up to
// the whole L1 (64000 B) are wanted here, beyond what set_l1_budget allows
// with the stacks reserved, to get few, large tiles as well as many small ones.
inline backend::Target target_with_budget(uint32_t l1_budget_bytes) {
  backend::Target t = backend::load_default_target();
  t.l1_budget_bytes = l1_budget_bytes;
  return t;
}

inline std::vector<uint8_t> compile(const ir::Graph& g, uint32_t l1_budget_bytes) {
  return backend::compile_graph(g, target_with_budget(l1_budget_bytes)).plan_bytes;
}

inline runtime::Executor make_executor(const std::vector<uint8_t>& plan,
                                       const runtime::ExecOptions& o) {
  return runtime::Executor(load_plan_bytes(plan, "test.wplan"), o);
}

// The configurations a whole-graph test runs a plan in: emulate on 1 core,
// emulate on 8 cores over 2 host threads, and fast mode.
inline std::vector<runtime::ExecOptions> every_mode() {
  std::vector<runtime::ExecOptions> modes(3);
  modes[0].mode = runtime::ExecMode::emulate, modes[0].cores = 1;
  modes[1].mode = runtime::ExecMode::emulate, modes[1].cores = 8, modes[1].host_threads = 2;
  modes[2].mode = runtime::ExecMode::fast, modes[2].cores = 8;
  return modes;
}

inline std::span<const std::byte> as_bytes(const ir::TensorData& t) {
  return t.bytes;
}

inline std::string describe(const runtime::ExecOptions& o) {
  return fmt::format("{} cores {} threads {}{}{}", runtime::exec_mode_name(o.mode), o.cores,
                     o.host_threads, o.checked ? " checked" : "",
                     o.dma_worker_min_bytes == 0 ? " dma worker" : "");
}

// Element-by-element comparison of a layer with the reference; names the
// first differing (h, w, c).
inline ::testing::AssertionResult same_layer(const runtime::LayerOutput& actual,
                                             const ir::TensorData& expected) {
  if (static_cast<long long>(actual.values.size()) != expected.elements()) {
    return ::testing::AssertionFailure() << actual.name << ": " << actual.values.size()
                                         << " elements, expected " << expected.elements();
  }
  long long mismatches = 0, first = -1;
  for (std::size_t i = 0; i < actual.values.size(); ++i) {
    if (actual.values[i] != expected.at(i)) {
      if (first < 0) first = static_cast<long long>(i);
      ++mismatches;
    }
  }
  if (mismatches == 0) return ::testing::AssertionSuccess();
  const long long c = first % actual.c, w = first / actual.c % actual.w,
                  h = first / actual.c / actual.w;
  return ::testing::AssertionFailure()
         << actual.name << ": " << mismatches << " of " << actual.values.size()
         << " differ, first at (" << h << "," << w << "," << c << ") expected "
         << expected.at(static_cast<std::size_t>(first)) << " actual "
         << actual.values[static_cast<std::size_t>(first)];
}

// `g` compiled at each of `l1_budgets_bytes` and run on `input` in
// every_mode(), keeping every layer; `check` sees each run's result (traced
// with `name`, the budget and the mode).
template <class Check>
void for_every_run(const ir::Graph& g, std::initializer_list<uint32_t> l1_budgets_bytes,
                   const ir::TensorData& input, const std::string& name, Check check) {
  for (uint32_t budget : l1_budgets_bytes) {
    const std::vector<uint8_t> plan = compile(g, budget);
    for (runtime::ExecOptions o : every_mode()) {
      o.keep_layer_outputs = true;
      SCOPED_TRACE(fmt::format("{} budget {} {}", name, budget, describe(o)));
      runtime::Executor ex = make_executor(plan, o);
      check(ex.run(as_bytes(input)));
    }
  }
}

// for_every_run() whose every layer equals the reference's `outputs`.
inline void expect_every_run_matches(const ir::Graph& g,
                                     std::initializer_list<uint32_t> l1_budgets_bytes,
                                     const ir::TensorData& input,
                                     const std::vector<ir::TensorData>& outputs,
                                     const std::string& name) {
  for_every_run(g, l1_budgets_bytes, input, name, [&](const runtime::RunResult& r) {
    ASSERT_EQ(r.layers.size(), outputs.size());
    for (std::size_t i = 0; i < outputs.size(); ++i)
      EXPECT_TRUE(same_layer(r.layers[i], outputs[i]));
  });
}

}  // namespace wren::exec_test
