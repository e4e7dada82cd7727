// One run, one machine: OpenCV DNN's float inference of PULP-Dronet v2
// (pulp_dronet_v2.onnx, 200x200) against wren on the NEMO-integerized
// PULP-Dronet (same architecture) compiled in-process for GAP8, in fast and
// emulate mode. Prints median and min latency after warm-up and the ratio
// of each to OpenCV's median. Goals: fast <= 0.5x, emulate <= 3x.
//
//   wren_runtime_bench [--iterations N] [--threads N] [--only fast|emulate]
//
// --only keeps the wren rows whose name contains the word (for profiling).
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <thread>
#include <vector>

#include "wren/backend/compile.h"
#include "wren/backend/target.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/evaluation/golden.h"
#include "wren/formats/dory_golden.h"
#include "wren/frontend/import.h"
#include "wren/runtime/executor.h"

namespace {

struct Timing {
  double median_ms = 0, min_ms = 0;
};

Timing time_it(int warmup, int iterations, const std::function<void()>& fn) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> ms;
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  const std::size_t n = ms.size();
  return {n % 2 ? ms[n / 2] : (ms[n / 2 - 1] + ms[n / 2]) / 2, ms.front()};
}

int run(int argc, char** argv) {
  int iterations = 50;
  std::string only;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--iterations") == 0) iterations = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--only") == 0) only = argv[i + 1];
  }
  const int warmup = 5;

  // OpenCV float reference.
  cv::setNumThreads(threads);
  cv::dnn::Net net = cv::dnn::readNetFromONNX(
      wren::find_data("models/pulp-dronet-v2/pulp_dronet_v2.onnx").string());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  cv::Mat image(200, 200, CV_8UC1);
  cv::randu(image, 0, 255);
  const cv::Mat blob = cv::dnn::blobFromImage(image, 1.0 / 255.0);
  const Timing opencv = time_it(warmup, iterations, [&] {
    net.setInput(blob);
    cv::Mat out = net.forward();
    (void)out;
  });

  // wren on the NEMO PULP-Dronet, compiled for the default GAP8 target.
  const auto model = wren::find_data("models/nemo-dronet/model_int.onnx");
  const wren::frontend::ImportedModel imported = wren::frontend::import_onnx(model);
  const wren::ir::Graph& g = imported.graph;
  const std::vector<uint8_t> plan =
      wren::backend::compile_graph(g, wren::backend::load_default_target(), imported.heads)
          .plan_bytes;
  const wren::ir::TensorData input = wren::evaluation::input_from_golden(
      wren::formats::read_dory_golden(model.parent_path() / "input.txt"), g.tensor(g.input));

  struct Row {
    std::string name;
    wren::runtime::ExecOptions options;
    const char* goal;
    Timing t;
  };
  std::vector<Row> rows;
  for (int n : {1, threads}) {
    rows.push_back({fmt::format("wren fast, {} thread(s)", n),
                    {.mode = wren::runtime::ExecMode::fast, .host_threads = std::min(n, 8)},
                    "<= 0.5x",
                    {}});
    if (threads == 1) break;
  }
  for (int n : {1, threads}) {
    rows.push_back(
        {fmt::format("wren emulate, 8 cores on {} thread(s)", n),
         {.mode = wren::runtime::ExecMode::emulate, .cores = 8, .host_threads = std::min(n, 8)},
         "<= 3x",
         {}});
    if (threads == 1) break;
  }
  std::erase_if(rows, [&](const Row& r) { return r.name.find(only) == std::string::npos; });
  std::vector<int32_t> reference;
  std::size_t tiles = 0;
  uint64_t dma_transfers = 0, dma_rows = 0, dma_bytes = 0;
  std::string isa;
  for (Row& row : rows) {
    wren::runtime::Executor ex(wren::load_plan_bytes(plan, "nemo-dronet"), row.options);
    row.t = time_it(warmup, iterations, [&] { ex.run(input.bytes); });
    const std::vector<int32_t> out = ex.run(input.bytes).outputs;
    if (reference.empty()) reference = out;
    if (out != reference) {
      fmt::print(stderr, "{}: outputs differ from the first engine's\n", row.name);
      return 1;
    }
    if (row.options.mode == wren::runtime::ExecMode::fast)
      isa = wren::kernels::host::isa_name(ex.isa());
    tiles = 0;
    for (const auto& node : ex.plan().nodes) tiles += node.tiles.size();
    if (row.options.mode == wren::runtime::ExecMode::emulate) {
      dma_transfers = dma_rows = dma_bytes = 0;
      for (const auto& c : ex.run(input.bytes).counters) {
        dma_transfers += c.dma.total_transfers();
        dma_bytes += c.dma.total_bytes();
        for (const auto& from : c.dma.by_direction)
          for (const auto& d : from) dma_rows += d.rows;
      }
    }
  }

  fmt::print("PULP-Dronet 200x200 on {} host threads, {} iterations after {} warm-up runs\n",
             threads, iterations, warmup);
  fmt::print(
      "wren plan: {} layers, {} tiles, {:.1f} MMAC, {} DMA transfers ({} rows) of {:.1f} kB; "
      "fast ISA {}; outputs {}\n\n",
      g.ops.size(), tiles, static_cast<double>(g.macs()) / 1e6, dma_transfers, dma_rows,
      static_cast<double>(dma_bytes) / 1e3, isa, fmt::join(reference, " "));
  fmt::print("{:<40} {:>10} {:>10} {:>10} {:>8}\n", "engine", "median ms", "min ms", "vs OpenCV",
             "goal");
  const auto row = [&](const std::string& name, const Timing& t, const char* goal) {
    fmt::print("{:<40} {:>10.3f} {:>10.3f} {:>9.2f}x {:>8}\n", name, t.median_ms, t.min_ms,
               t.median_ms / opencv.median_ms, goal);
  };
  row(fmt::format("OpenCV DNN float (v2 ONNX), {} thread(s)", threads), opencv, "");
  for (const Row& r : rows) row(r.name, r.t, r.goal);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const wren::Error& e) {
    fmt::print(stderr, "{}\n", e.what());
    return e.exit_code();
  } catch (const cv::Exception& e) {
    fmt::print(stderr, "OpenCV: {}\n", e.what());
    return 1;
  }
}
