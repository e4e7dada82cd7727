// Replay of a recorded flight through the whole pipeline:
//   per camera frame (in time order): decode the JPEG and crop the CNN input
//   (worker threads, decode_pipeline.h) -> CnnStep::run (the plan on the
//   runtime executor) -> PerceptionStep::run (decoding + perceive() per mode
//   with the paired ToF frame) -> commands.csv row, video frame.
//
//   ReplayOptions o{.plan = "nemo.wplan", .flight_dir = "flights/O0", .out_dir = "out"};
//   o.modes = all_modes();  o.video = o.plots = true;
//   ReplayResult r = run_replay(o);
//   fmt::print("{}", format_summary(r.summary));
//
// Outputs in out_dir (created if needed):
//   commands.csv  (commands_csv.h)           always
//   replay.avi    (video.h, MJPG)             with video
//   commands.png  (plots.h)                   with plots
//   summary.txt   (format_summary)            always
// Everything is first written into out_dir/.replay-tmp-<pid>/ and renamed
// into place only after the last frame succeeded; on any error the
// temporary folder is removed, so a failed replay writes none of them.
//
// Determinism: the rows depend only on the plan, the flight and the
// parameters, never on threads or on emulate/fast (the executor's contract);
// the summary's time and the progress do.
//
// Parameters: runtime::resolve_perception (the manifest's, else the plan's
// post nodes, else the defaults; its header states the precedence of the
// quantum and the output heads), the same as `wren run`. The crop size must
// equal the plan's input size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "wren/perception/perceive.h"
#include "wren/replay/frame_record.h"
#include "wren/replay/summary.h"
#include "wren/runtime/executor.h"

namespace wren::replay {

struct ReplayOptions {
  std::filesystem::path plan;
  std::filesystem::path flight_dir;
  std::filesystem::path out_dir;
  std::vector<perception::PerceptionMode> modes{perception::PerceptionMode::fused};
  bool video = false;
  bool plots = false;
  runtime::ExecMode exec_mode = runtime::ExecMode::fast;
  int threads = 0;  // host threads in all: 1 decodes JPEGs ahead when >= 2, the rest run the
                    // network; 0 = hardware threads
  int cores = 0;    // emulated cluster cores (emulate); 0 = the plan's
  std::filesystem::path manifest;  // empty: default parameters
  std::size_t max_frames = 0;      // replay only the first N camera frames (0 = all)
  std::function<void(std::size_t done, std::size_t total)> on_progress;
};

struct ReplayResult {
  ReplaySummary summary;
  std::vector<FrameRecord> records;
  std::vector<std::filesystem::path> written;  // final paths
};

std::vector<perception::PerceptionMode> all_modes();  // fused, global, local
// "fused" | "global" | "local" | "all"; Error(usage) otherwise.
std::vector<perception::PerceptionMode> parse_modes(const std::string& name);

ReplayResult run_replay(const ReplayOptions& options);

}  // namespace wren::replay
