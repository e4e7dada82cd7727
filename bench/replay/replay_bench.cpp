// Replay throughput per flight: run_replay (fast mode, decoding + CNN +
// perception + commands.csv) with the NEMO PULP-Dronet plan compiled once at
// start. Counter frames_per_second = camera frames / wall time of one replay
// (JPEG decoding included; plan loading and flight reading are in it too).
//   wren_replay_bench [--benchmark_filter=O0] [--benchmark_min_time=2]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/base/data_path.h"
#include "wren/frontend/import.h"
#include "wren/replay/replay.h"

namespace {

namespace fs = std::filesystem;

const fs::path& nemo_plan() {
  static const fs::path plan = [] {
    const fs::path p =
        fs::temp_directory_path() / ("wren-replay-bench-" + std::to_string(getpid()) + ".wplan");
    const wren::frontend::ImportedModel m =
        wren::frontend::import_onnx(wren::find_data("models/nemo-dronet/model_int.onnx"));
    wren::backend::write_plan_file(
        p, wren::backend::compile_graph(m.graph, wren::backend::load_default_target(), m.heads)
               .plan_bytes);
    return p;
  }();
  return plan;
}

void replay_flight(benchmark::State& state, const std::string& flight, int threads,
                   const std::string& modes) {
  wren::replay::ReplayOptions o;
  o.plan = nemo_plan();
  o.flight_dir = wren::find_data(fs::path("data/flights") / flight);
  o.out_dir = fs::temp_directory_path() / ("wren-replay-bench-out-" + std::to_string(getpid()));
  o.modes = wren::replay::parse_modes(modes);
  o.threads = threads;
  o.exec_mode = wren::runtime::ExecMode::fast;
  std::size_t frames = 0;
  double seconds = 0, loop_seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const wren::replay::ReplayResult r = wren::replay::run_replay(o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loop_seconds += r.summary.seconds;
    frames += r.summary.frames;
  }
  state.counters["frames"] = static_cast<double>(frames) / static_cast<double>(state.iterations());
  state.counters["frames_per_second"] = static_cast<double>(frames) / seconds;
  state.counters["loop_frames_per_second"] = static_cast<double>(frames) / loop_seconds;
  std::error_code ec;
  fs::remove_all(o.out_dir, ec);
}

}  // namespace

BENCHMARK_CAPTURE(replay_flight, O0, std::string("O0"), 2, std::string("fused"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(replay_flight, O9, std::string("O9"), 2, std::string("fused"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(replay_flight, A0, std::string("A0"), 2, std::string("fused"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(replay_flight, R0, std::string("R0"), 2, std::string("fused"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(replay_flight, R0_all_modes, std::string("R0"), 2, std::string("all"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(replay_flight, R0_1_thread, std::string("R0"), 1, std::string("fused"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
