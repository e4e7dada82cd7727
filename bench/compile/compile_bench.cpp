#include <benchmark/benchmark.h>

#include "test_graphs.h"
#include "wren/base/data_path.h"
#include "wren/compiler/compile.h"

namespace {

// The back-end passes on a graph built in memory.
void BM_CompileDronetSyntheticGraph(benchmark::State& state) {
  const wren::ir::Graph g = wren::testing::make_dronet_graph();
  wren::compiler::CompileRequest request;
  request.target = wren::backend::load_default_target();
  for (auto _ : state) {
    auto result = wren::compiler::compile_imported(g, request);
    benchmark::DoNotOptimize(result.plan_bytes.data());
  }
}
BENCHMARK(BM_CompileDronetSyntheticGraph)->Unit(benchmark::kMillisecond);

// The whole `wren compile` work: ONNX import + compile.
void compile_onnx(benchmark::State& state, const char* relative) {
  wren::compiler::CompileRequest request;
  request.model = wren::find_data(relative);
  request.target = wren::backend::load_default_target();
  for (auto _ : state) {
    auto result = wren::compiler::compile(request);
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
