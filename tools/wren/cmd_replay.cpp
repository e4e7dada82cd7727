// `wren replay PLAN FLIGHT_DIR -o OUT_DIR`: a recorded flight through the
// CNN plan and the perception nodes, frame by frame; writes commands.csv
// (and with --video / --plots an annotated video and a plot), shows a
// progress bar and prints a summary. See replay/include/wren/replay/replay.h.
#include <fmt/core.h>

#include <memory>
#include <string>

#include "commands.h"
#include "wren/base/error.h"
#include "wren/replay/progress.h"
#include "wren/replay/replay.h"

namespace wren::cli {
namespace {

struct ReplayCliOptions {
  std::string plan;
  std::string flight;
  std::string out;
  std::string mode = "fused";
  std::string mode_run = "fast";
  bool video = false;
  bool plots = false;
  int threads = 0;
  int cores = 0;
  std::string manifest;
  std::size_t max_frames = 0;
  bool quiet = false;
};

void run_replay_command(const ReplayCliOptions& c) {
  replay::ReplayOptions o;
  o.plan = c.plan;
  o.flight_dir = c.flight;
  o.out_dir = c.out;
  o.modes = replay::parse_modes(c.mode);
  const auto mode = runtime::exec_mode_from_name(c.mode_run);
  if (!mode) fail(ErrorCode::usage, "--mode-run {}: expected emulate or fast", c.mode_run);
  o.exec_mode = *mode;
  o.video = c.video;
  o.plots = c.plots;
  if (c.threads < 0) fail(ErrorCode::usage, "--threads {}: expected 0 (all) or more", c.threads);
  o.threads = c.threads;
  o.cores = c.cores;
  o.manifest = c.manifest;
  o.max_frames = c.max_frames;
  std::unique_ptr<replay::ProgressBar> bar;
  if (!c.quiet) {
    o.on_progress = [&bar, &c](std::size_t done, std::size_t total) {
      if (!bar)
        bar = std::make_unique<replay::ProgressBar>(stderr, fmt::format("replay {}", c.flight),
                                                    total);
      bar->update(done);
    };
  }
  const replay::ReplayResult r = replay::run_replay(o);
  if (bar) bar->finish();
  if (c.quiet) return;
  fmt::print("{}", replay::format_summary(r.summary));
  fmt::print("  {} mode, {} host threads\n", runtime::exec_mode_name(o.exec_mode),
             o.threads > 0 ? fmt::format("{}", o.threads) : std::string("all"));
  for (const auto& p : r.written) fmt::print("wrote {}\n", p.string());
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto opts = std::make_shared<ReplayCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "replay a recorded flight through the plan and the perception: commands.csv, video, plots");
  cmd->add_option("plan", opts->plan, "plan file (wren compile)")->required();
  cmd->add_option("flight", opts->flight, "flight folder (images/<t>.jpeg, state_ToF.csv)")
      ->required();
  cmd->add_option("-o,--output", opts->out, "output folder")->required();
  cmd->add_option("--mode", opts->mode,
                  "perception mode: fused, global, local or all (default fused)");
  cmd->add_option("--mode-run", opts->mode_run, "executor mode: emulate or fast (default fast)");
  cmd->add_flag("--video", opts->video, "write replay.avi (MJPG): camera, ToF heat map, commands");
  cmd->add_flag("--plots", opts->plots, "write commands.png: the commands over time");
  cmd->add_option("--threads", opts->threads, "host threads in all (default: all the machine has)");
  cmd->add_option("--cores", opts->cores,
                  "emulated cluster cores (emulate mode, 1..8; default: the plan's)");
  cmd->add_option("--manifest", opts->manifest,
                  "model manifest (models/*.toml): quantum and perception parameters, instead "
                  "of the plan's post nodes");
  cmd->add_option("--max-frames", opts->max_frames, "replay only the first N camera frames");
  cmd->add_flag("-q,--quiet", opts->quiet, "no progress bar and no summary");
  cmd->callback([opts] { run_replay_command(*opts); });
}

}  // namespace wren::cli
