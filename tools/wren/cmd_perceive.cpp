// `wren perceive`: runs only the perception nodes that follow the CNN (ToF
// local perception, fusion, velocity commands) on recorded ToF frames and a
// given CNN output, and prints the commands.
#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "wren/base/error.h"
#include "wren/formats/manifest.h"
#include "wren/formats/tof_csv.h"
#include "wren/perception/perceive.h"

namespace wren::cli {

namespace {

namespace p = wren::perception;

struct PerceiveOptions {
  std::string tof_file;
  std::optional<int64_t> frame;
  std::optional<int64_t> time_ms;
  bool all_frames = false;
  std::optional<float> steering;
  std::optional<float> collision;
  std::string mode;
  std::string format = "text";
  std::string manifest;
  std::string fusion_table;
};

// A float as JSON number with its shortest decimal form (0.3, not 0.30000001).
double tidy(float value) {
  return std::stod(fmt::format("{}", value));
}

nlohmann::json to_json(size_t index, const p::ToFFrame& frame, const p::PerceptionOutput& out,
                       p::PerceptionMode mode) {
  return {{"frame", index},
          {"timestamp_ms", frame.timestamp_ms},
          {"mode", p::mode_name(mode)},
          {"x_dmax", out.x_dmax},
          {"x_class", p::direction_name(out.x_class)},
          {"d_c_mm", out.d_c_mm},
          {"steering", tidy(out.steering)},
          {"collision", tidy(out.collision)},
          {"cnn_class", p::direction_name(out.cnn_class)},
          {"agreement", out.agreement},
          {"yaw_rate_dps", tidy(out.yaw_rate_dps)},
          {"forward_mps", tidy(out.forward_mps)},
          {"braked", out.braked}};
}

std::string to_line(size_t index, const p::ToFFrame& frame, const p::PerceptionOutput& out) {
  return fmt::format(
      "frame={} t_ms={} x_dmax={} x_class={} d_c_mm={} cnn_class={} agreement={} "
      "yaw_rate_dps={} forward_mps={}{}",
      index, frame.timestamp_ms, out.x_dmax, p::direction_name(out.x_class), out.d_c_mm,
      p::direction_name(out.cnn_class), out.agreement, out.yaw_rate_dps, out.forward_mps,
      out.braked ? " braked" : "");
}

std::string to_block(size_t index, const p::ToFFrame& frame, const p::PerceptionOutput& out,
                     p::PerceptionMode mode) {
  return fmt::format(
      "frame        {} (t = {} ms), mode {}\n"
      "x_dmax       {} ({})\n"
      "d_C          {} mm\n"
      "CNN          steering {}, collision {} -> {}\n"
      "agreement    {}\n"
      "yaw rate     {} deg/s\n"
      "forward      {} m/s{}\n",
      index, frame.timestamp_ms, p::mode_name(mode), out.x_dmax, p::direction_name(out.x_class),
      out.d_c_mm, out.steering, out.collision, p::direction_name(out.cnn_class), out.agreement,
      out.yaw_rate_dps, out.forward_mps, out.braked ? " (emergency brake)" : "");
}

void run_perceive(const PerceiveOptions& o) {
  p::PerceptionParams params;
  if (!o.manifest.empty()) params = formats::load_manifest(o.manifest).perception;
  if (!o.fusion_table.empty()) params.fusion.table = formats::load_fusion_table(o.fusion_table);
  if (!o.mode.empty()) {
    const auto mode = p::parse_mode(o.mode);
    if (!mode) fail(ErrorCode::usage, "--mode: '{}' is not one of fused, global, local", o.mode);
    params.mode = *mode;
  }
  p::validate_perception(params);

  if (int{o.frame.has_value()} + int{o.time_ms.has_value()} + int{o.all_frames} != 1) {
    fail(ErrorCode::usage, "give exactly one of --frame K, --time-ms T and --all-frames");
  }
  if (params.mode != p::PerceptionMode::local && (!o.steering || !o.collision)) {
    fail(ErrorCode::usage, "mode '{}' needs --steering and --collision (the CNN's outputs)",
         p::mode_name(params.mode));
  }
  p::CnnOutputs cnn;
  if (o.steering) {
    if (!(*o.steering >= -1.0f && *o.steering <= 1.0f)) {
      fail(ErrorCode::usage, "--steering {} is outside [-1, 1]", *o.steering);
    }
    cnn.steering = *o.steering;
  }
  if (o.collision) {
    if (!(*o.collision >= 0.0f && *o.collision <= 1.0f)) {
      fail(ErrorCode::usage, "--collision {} is outside [0, 1]", *o.collision);
    }
    cnn.collision = *o.collision;
  }

  const std::vector<p::ToFFrame> frames = formats::read_tof_csv(o.tof_file);
  size_t first = 0;
  size_t last = frames.size();
  if (o.frame) {
    if (*o.frame < 0 || static_cast<uint64_t>(*o.frame) >= frames.size()) {
      fail(ErrorCode::usage, "--frame {}: {} has frames 0 to {}", *o.frame, o.tof_file,
           frames.size() - 1);
    }
    first = static_cast<size_t>(*o.frame);
    last = first + 1;
  } else if (o.time_ms) {
    first = formats::nearest_tof_frame(frames, *o.time_ms);
    last = first + 1;
  }

  p::PerceptionState state;  // one flight: the low-pass runs across frames
  std::string text;
  for (size_t i = first; i < last; ++i) {
    const p::PerceptionOutput out = p::perceive(params, state, cnn, &frames[i]);
    if (o.format == "json") {
      text += to_json(i, frames[i], out, params.mode).dump() + "\n";
    } else if (o.all_frames) {
      text += to_line(i, frames[i], out) + "\n";
    } else {
      text += to_block(i, frames[i], out, params.mode);
    }
  }
  fmt::print("{}", text);
}

}  // namespace

void add_perceive_command(CLI::App& app) {
  auto opts = std::make_shared<PerceiveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "perceive", "Run the perception nodes (ToF local perception, fusion, velocity commands)");
  cmd->add_option("--tof", opts->tof_file, "state_ToF.csv of a flight")->required();
  cmd->add_option("--frame", opts->frame, "ToF frame index (0-based)");
  cmd->add_option("--time-ms", opts->time_ms,
                  "the ToF frame nearest this time in ms (e.g. a camera image's timestamp)");
  cmd->add_flag("--all-frames", opts->all_frames,
                "run every frame in order (one state: low-pass across frames), one line each");
  cmd->add_option("--steering", opts->steering, "CNN steering θ in [-1, 1] (positive = left)");
  cmd->add_option("--collision", opts->collision, "CNN collision probability in [0, 1]");
  cmd->add_option("--mode", opts->mode, "fused | global | local (default: the manifest's, fused)");
  cmd->add_option("--format", opts->format, "text | json (JSON Lines with --all-frames)")
      ->check(CLI::IsMember({"text", "json"}));
  cmd->add_option("--manifest", opts->manifest, "model manifest (models/*.toml) for parameters");
  cmd->add_option("--fusion-table", opts->fusion_table, "fusion table TOML replacing the default");
  cmd->callback([opts] { run_perceive(*opts); });
}

}  // namespace wren::cli
