#include <benchmark/benchmark.h>

#include "test_graphs.h"
#include "wren/backend/compile.h"
#include "wren/base/data_path.h"
#include "wren/frontend/import.h"

namespace {

void BM_CompileDronetSyntheticGraph(benchmark::State& state) {
  const wren::ir::Graph g = wren::testing::make_dronet_graph();
  const wren::backend::Target target = wren::backend::load_default_target();
  for (auto _ : state) {
    auto result = wren::backend::compile_graph(g, target);
    benchmark::DoNotOptimize(result.plan_bytes.data());
  }
}
BENCHMARK(BM_CompileDronetSyntheticGraph)->Unit(benchmark::kMillisecond);

// The whole `wren compile` work: ONNX import + compile.
void compile_onnx(benchmark::State& state, const char* relative) {
  const auto model = wren::find_data(relative);
  const wren::backend::Target target = wren::backend::load_default_target();
  for (auto _ : state) {
    const wren::ir::Graph g = wren::frontend::import_onnx(model);
    auto result = wren::backend::compile_graph(g, target);
    benchmark::DoNotOptimize(result.plan_bytes.data());
  }
}
BENCHMARK_CAPTURE(compile_onnx, nemo_dronet, "models/nemo-dronet/model_int.onnx")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(compile_onnx, quantlab_dronet_v3,
                  "models/quantlab-dronet-v3/DRONETV3_ql_integerized.onnx")
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
