// `wren accuracy PLAN --float MODEL.onnx --images DIR...`: what post-training
// quantization cost, measured on the deployable artifact. Every image runs
// through the float model (OpenCV DNN) and through the compiled plan on the
// wren runtime (fast mode by default, `--mode emulate` for the tiled GAP8
// emulation: same bits); printed are steering MAE / RMSE, collision MAE, the
// share of images whose CNN class (left / straight / right at η) differs,
// with ToF data the share whose whole fused command (agreement bit, yaw
// rate, forward speed) differs, and the per-layer SQNR of the plan's layer
// outputs against wren's float executor.
//
// PLAN may also be a float .onnx model: it is then quantized with --calib and
// compiled in memory for the default target first (what `wren compile` does).
// ToF: `--tof FILE --frame K | --time-ms T` uses one frame for every image;
// `--flight-tof` pairs each flight camera frame (FLIGHT/images/<t>.jpeg) with
// the ToF frame of FLIGHT/state_ToF.csv nearest in time (images outside a
// flight folder are left out of the command share). The perception
// parameters are runtime::resolve_perception's without a manifest: the plan's
// post nodes (wren compile --manifest), else the defaults with the plan's
// output scale as quantum.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "exec_cli.h"
#include "wren/base/atomic_file.h"
#include "wren/base/error.h"
#include "wren/compiler/compile.h"
#include "wren/evaluation/float_reference.h"
#include "wren/evaluation/ptq_accuracy.h"
#include "wren/formats/image.h"
#include "wren/formats/tof_csv.h"
#include "wren/frontend/float_model.h"
#include "wren/frontend/heads.h"
#include "wren/frontend/quantize.h"
#include "wren/perception/direction.h"
#include "wren/perception/perceive.h"
#include "wren/replay/flight.h"
#include "wren/runtime/executor.h"
#include "wren/runtime/post_process.h"
#include "wren/schema/plan_reader.h"

namespace wren::cli {

namespace {

namespace ev = wren::evaluation;
namespace fe = wren::frontend;
namespace fs = std::filesystem;

struct AccuracyCliOptions {
  std::string model;
  std::string float_model;
  std::vector<std::string> images;
  std::vector<std::string> calib;
  std::string estimator = "percentile";
  double percentile = 99.99;
  int pooled_copies = fe::QuantizeOptions{}.pooled_copies;
  ExecCliOptions exec{.mode = "fast"};
  TofFrameCliOptions tof;
  bool flight_tof = false;
  std::string per_image;
  std::string format = "text";
  float eta = 0.1f;
  bool no_layers = false;
  bool quiet = false;
};

// The plan to measure, and where it came from.
struct PlanSource {
  LoadedPlan plan;
  std::optional<compiler::QuantizationReport> quantized;  // when PLAN was a float .onnx
};

PlanSource load_source(const AccuracyCliOptions& o) {
  const fs::path model(o.model);
  if (model.extension() != ".onnx") {
    if (!o.calib.empty())
      fail(ErrorCode::usage, "{}: --calib is for a float .onnx model, not a plan", o.model);
    return PlanSource{load_plan_file(model), std::nullopt};
  }
  if (o.calib.empty())
    fail(ErrorCode::usage, "{}: a float model needs --calib DIR to be quantized", o.model);
  const auto estimator = fe::estimator_from_name(o.estimator);
  if (!estimator)
    fail(ErrorCode::usage, "unknown estimator '{}' (minmax, percentile, mse, best)", o.estimator);
  // What `wren compile MODEL --calib ... --estimator ... --percentile ...` builds.
  compiler::CompileRequest r;
  r.model = model;
  r.dialect = ir::Dialect::float_ptq;
  for (const auto& c : o.calib) r.quantization.calibration.emplace_back(c);
  r.quantization.estimator = *estimator;
  r.quantization.percentile = o.percentile;
  r.quantization.pooled_copies = o.pooled_copies;
  if (!o.quiet) r.quantization.progress = fe::stderr_progress();
  compiler::CompileResult compiled = compiler::compile(r);
  return PlanSource{load_plan_bytes(std::move(compiled.plan_bytes), o.model),
                    std::move(compiled.quantized)};
}

// The ToF frame of each image for the command comparison (null: none).
class TofSource {
 public:
  explicit TofSource(const AccuracyCliOptions& o) : flight_(o.flight_tof) {
    if (o.tof.tof.empty()) {
      if (o.tof.frame >= 0 || o.tof.time_ms >= 0)
        fail(ErrorCode::usage, "--frame / --time-ms need --tof FILE");
      return;
    }
    if (o.flight_tof) fail(ErrorCode::usage, "give --tof FILE or --flight-tof, not both");
    fixed_ = pick_tof_frame(o.tof);
  }

  const perception::ToFFrame* frame_for(const fs::path& image) {
    if (fixed_) return &*fixed_;
    if (!flight_) return nullptr;
    const fs::path images_dir = image.parent_path();
    const fs::path flight_dir = images_dir.parent_path();
    if (images_dir.filename() != "images" || !fs::exists(flight_dir / "state_ToF.csv"))
      return nullptr;
    auto it = flights_.find(flight_dir);
    if (it == flights_.end()) {
      Paired p{replay::read_flight(flight_dir), {}};
      for (const replay::CameraFrame& c : p.flight.camera)
        p.tof_of_image[fs::weakly_canonical(c.image)] = c.tof_index;
      it = flights_.emplace(flight_dir, std::move(p)).first;
    }
    const auto found = it->second.tof_of_image.find(fs::weakly_canonical(image));
    if (found != it->second.tof_of_image.end()) return &it->second.flight.tof[found->second];
    return nullptr;
  }

 private:
  bool flight_ = false;
  std::optional<perception::ToFFrame> fixed_;
  struct Paired {
    replay::Flight flight;
    std::map<fs::path, std::size_t> tof_of_image;  // canonical image path -> ToF frame
  };
  std::map<fs::path, Paired> flights_;
};

fe::HeadValues plan_heads(const runtime::BoundPlan& plan, std::span<const int32_t> raw,
                          const runtime::BoundTensor& out) {
  fe::HeadValues h;
  h.steering =
      raw[static_cast<std::size_t>(plan.steering_index)] * out.scale_of(plan.steering_index);
  const double c =
      raw[static_cast<std::size_t>(plan.collision_index)] * out.scale_of(plan.collision_index);
  h.collision = plan.collision_sigmoid ? 1.0 / (1.0 + std::exp(-c)) : c;
  return h;
}

perception::CnnOutputs cnn_outputs(const fe::HeadValues& h) {
  return {std::clamp(static_cast<float>(h.steering), -1.0f, 1.0f),
          std::clamp(static_cast<float>(h.collision), 0.0f, 1.0f)};
}

struct CommandShare {
  int images = 0;  // images with a ToF frame
  int differ = 0;
  double agreement() const { return images > 0 ? 1.0 - static_cast<double>(differ) / images : 1.0; }
};

struct Measurement {
  ev::AccuracyReport report;
  CommandShare command;
  std::string mode;
  std::string perception_mode;
};

double finite_or(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}

Measurement measure(const AccuracyCliOptions& o, const PlanSource& source) {
  runtime::ExecOptions options = exec_options(o.exec);
  options.keep_layer_outputs = !o.no_layers;
  const std::span<const uint8_t> bytes = source.plan.bytes();
  runtime::Executor ex(LoadedPlan({bytes.begin(), bytes.end()}, o.model), options);
  const runtime::BoundPlan& plan = ex.plan();
  if (plan.outputs.size() != 1)
    fail(ErrorCode::invalid_plan, "{}: {} outputs, expected the one int32 head tensor", o.model,
         plan.outputs.size());
  const runtime::BoundTensor& out = plan.tensors[static_cast<std::size_t>(plan.outputs[0])];
  const std::optional<runtime::OutputQuanta> quanta = runtime::output_quanta(plan);
  if (!quanta)
    fail(ErrorCode::invalid_plan,
         "{}: output '{}' has no dequantization scale (not a float_ptq plan?)", o.model, out.name);
  const runtime::BoundTensor& in = ex.input_tensor();
  if (in.c != 1 || in.dtype != kernels::DType::u8)
    fail(ErrorCode::invalid_plan, "{}: input '{}' is not a u8 grayscale image", o.model, in.name);
  const double input_scale = in.scale > 0.0 ? in.scale : 1.0 / 255.0;

  // The same precedence as run and replay (runtime/post_process.h), no manifest.
  const perception::PerceptionParams params =
      runtime::resolve_perception(*source.plan.plan(), plan, o.model, nullptr).params;

  std::vector<fs::path> entries(o.images.begin(), o.images.end());
  const std::vector<fs::path> images = formats::expand_image_paths(entries);
  if (images.empty()) fail(ErrorCode::usage, "no images to measure the accuracy on");
  TofSource tof(o);

  ev::OpenCvReference reference(o.float_model);
  std::optional<fe::FloatModel> layers_model;
  std::map<std::string, std::size_t> float_index;
  if (!o.no_layers) {
    layers_model.emplace(o.float_model);
    const auto names = layers_model->layer_names();
    for (std::size_t i = 0; i < names.size(); ++i) float_index[names[i]] = i;
  }
  std::optional<std::string> csv;  // written atomically at the end
  if (!o.per_image.empty()) {
    csv.emplace(
        "image,float_steering,plan_steering,float_collision,plan_collision,float_class,"
        "plan_class,float_yaw_dps,plan_yaw_dps,float_forward_mps,plan_forward_mps\n");
  }
  const fe::ProgressFn progress = o.quiet ? fe::ProgressFn{} : fe::stderr_progress();
  ev::AccuracyMeter meter(o.eta);
  Measurement m;
  m.mode = runtime::exec_mode_name(options.mode);
  m.perception_mode = std::string(perception::mode_name(params.mode));
  std::vector<std::byte> input(in.bytes);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const formats::GrayImage img = formats::load_network_input(images[i], params.crop);
    if (img.width != in.w || img.height != in.h)
      fail(ErrorCode::invalid_data, "{}: image of {}x{} after the crop, the plan's input is {}x{}",
           images[i].string(), img.width, img.height, in.w, in.h);
    std::memcpy(input.data(), img.pixels.data(), input.size());
    const runtime::RunResult& r = ex.run(input);
    const fe::HeadValues f = reference.run(img, input_scale);
    const fe::HeadValues q = plan_heads(plan, r.outputs, out);
    meter.add_heads(f, q);
    if (layers_model) {
      const auto fl = layers_model->run(img, input_scale);
      for (const runtime::LayerOutput& l : r.layers) {
        auto it = float_index.find(ev::compared_layer(l.name));
        if (it == float_index.end())
          fail(ErrorCode::invalid_plan, "{}: layer '{}' has no float counterpart in {}", o.model,
               l.name, o.float_model);
        const auto node =
            std::find_if(plan.nodes.begin(), plan.nodes.end(),
                         [&](const runtime::BoundNode& n) { return n.name == l.name; });
        const runtime::BoundTensor& t = plan.tensors[static_cast<std::size_t>(node->output)];
        const std::span<const double> scales =
            t.channel_scales.empty() ? std::span<const double>(&t.scale, 1) : t.channel_scales;
        meter.add_layer(l.name, fl[it->second], l.values, scales, t.copies);
      }
    }
    std::optional<perception::PerceptionOutput> cf, cq;
    if (const perception::ToFFrame* t = tof.frame_for(images[i])) {
      perception::PerceptionState sf, sq;  // fresh: each image is one decision
      cf = perception::perceive(params, sf, cnn_outputs(f), t);
      cq = perception::perceive(params, sq, cnn_outputs(q), t);
      ++m.command.images;
      if (cf->agreement != cq->agreement || cf->yaw_rate_dps != cq->yaw_rate_dps ||
          cf->forward_mps != cq->forward_mps)
        ++m.command.differ;
    }
    if (csv) {
      const auto fc = perception::classify_steering(static_cast<float>(f.steering), o.eta);
      const auto qc = perception::classify_steering(static_cast<float>(q.steering), o.eta);
      *csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{:.6f},{},{}", images[i].string(), f.steering,
                          q.steering, f.collision, q.collision, perception::direction_name(fc),
                          perception::direction_name(qc));
      if (cf) {
        *csv += fmt::format(",{},{},{},{}\n", cf->yaw_rate_dps, cq->yaw_rate_dps, cf->forward_mps,
                            cq->forward_mps);
      } else {
        *csv += ",,,,\n";
      }
    }
    if (progress) progress("measuring", static_cast<int>(i + 1), static_cast<int>(images.size()));
  }
  if (csv) write_file_atomic(o.per_image, *csv);
  m.report = meter.report();
  return m;
}

nlohmann::json to_json(const AccuracyCliOptions& o, const PlanSource& s, const Measurement& m,
                       bool with_tof) {
  const ev::AccuracyReport& r = m.report;
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : r.layers)
    layers.push_back({{"name", l.name}, {"sqnr_db", finite_or(l.sqnr_db, 999.0)}});
  nlohmann::json sweep = nlohmann::json::array();
  for (const auto& e : r.eta_sweep) {
    sweep.push_back({{"eta", e.eta},
                     {"decisions_differ", e.decisions_differ},
                     {"decision_agreement", e.decision_agreement}});
  }
  nlohmann::json j = {{"model", o.model},
                      {"float_model", o.float_model},
                      {"mode", m.mode},
                      {"images", r.images},
                      {"steering_mae", r.steering_mae},
                      {"steering_rmse", r.steering_rmse},
                      {"steering_max_error", r.max_steering_error},
                      {"steering_bias", r.steering_bias},
                      {"collision_mae", r.collision_mae},
                      {"collision_max_error", r.max_collision_error},
                      {"eta", r.eta},
                      {"decisions_differ", r.decisions_differ},
                      {"decision_agreement", r.decision_agreement},
                      {"eta_sweep", sweep},
                      {"mean_sweep_agreement", r.mean_sweep_agreement},
                      {"layers", layers}};
  if (with_tof) {
    j["perception_mode"] = m.perception_mode;
    j["command_images"] = m.command.images;
    j["commands_differ"] = m.command.differ;
    j["command_agreement"] = m.command.agreement();
  }
  if (s.quantized) {
    nlohmann::json calib = nlohmann::json::array();
    for (const auto& c : s.quantized->scores) {
      calib.push_back({{"estimator", fe::estimator_name(c.estimator)},
                       {"steering_rmse", c.steering_rmse},
                       {"collision_mae", c.collision_mae}});
    }
    j["estimator"] = fe::estimator_name(s.quantized->estimator);
    j["calibration_images"] = s.quantized->calibration_images;
    j["calibration_scores"] = calib;
  }
  return j;
}

void print_text(const AccuracyCliOptions& o, const PlanSource& s, const Measurement& m,
                bool with_tof) {
  const ev::AccuracyReport& r = m.report;
  fmt::print("plan         {} (runtime, {} mode)\n", o.model, m.mode);
  if (s.quantized) {
    fmt::print("quantized    from {} calibration images, estimator {}\n",
               s.quantized->calibration_images, fe::estimator_name(s.quantized->estimator));
    for (const auto& c : s.quantized->scores) {
      fmt::print("  calibration set, {:<10} steering RMSE {:.5f}  collision MAE {:.5f}\n",
                 fe::estimator_name(c.estimator), c.steering_rmse, c.collision_mae);
    }
  }
  fmt::print("images       {}\n", r.images);
  fmt::print("steering     MAE {:.5f}  RMSE {:.5f}  max {:.5f}  bias {:+.5f}\n", r.steering_mae,
             r.steering_rmse, r.max_steering_error, r.steering_bias);
  fmt::print("collision    MAE {:.5f}  max {:.5f}\n", r.collision_mae, r.max_collision_error);
  fmt::print("CNN class    {:.2f} % agree at eta {} ({} of {} differ)\n",
             100.0 * r.decision_agreement, r.eta, r.decisions_differ, r.images);
  std::string sweep;
  for (const auto& e : r.eta_sweep) sweep += fmt::format(" {}:{}", e.eta, e.decisions_differ);
  fmt::print("  eta sweep  mean {:.2f} % agree; images that differ at each eta:{}\n",
             100.0 * r.mean_sweep_agreement, sweep);
  if (with_tof) {
    fmt::print("command      {:.2f} % agree ({} perception; {} of {} images with ToF differ)\n",
               100.0 * m.command.agreement(), m.perception_mode, m.command.differ,
               m.command.images);
  }
  if (!r.layers.empty()) fmt::print("layer SQNR (plan layer outputs vs float activations)\n");
  for (const auto& l : r.layers) fmt::print("  {:<22} {:7.2f} dB\n", l.name, l.sqnr_db);
}

void run_accuracy(const AccuracyCliOptions& o) {
  if (o.format != "text" && o.format != "json")
    fail(ErrorCode::usage, "--format {}: expected text or json", o.format);
  const PlanSource source = load_source(o);
  const Measurement m = measure(o, source);
  const bool with_tof = !o.tof.tof.empty() || o.flight_tof;
  if (o.format == "json") {
    fmt::print("{}\n", to_json(o, source, m, with_tof).dump(2));
  } else {
    print_text(o, source, m, with_tof);
  }
}

}  // namespace

void add_accuracy_command(CLI::App& app) {
  auto opts = std::make_shared<AccuracyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy", "Compare a compiled plan (run by the runtime) with its float model on images");
  cmd->add_option("plan", opts->model,
                  "compiled plan (wren compile), or a float .onnx to quantize with --calib")
      ->required();
  cmd->add_option("--float", opts->float_model, "the float ONNX model to compare with")->required();
  cmd->add_option("--images", opts->images,
                  "image files or folders (PGM, PNG, JPEG; camera frames are cropped)")
      ->required();
  add_exec_options(cmd, opts->exec, "fast (default) or emulate (tiled GAP8 emulation)");
  add_tof_frame_options(cmd, opts->tof, "state_ToF.csv: compare the fused commands on one frame");
  cmd->add_flag("--flight-tof", opts->flight_tof,
                "pair flight camera frames with their flight's nearest ToF frame");
  cmd->add_option("--per-image", opts->per_image, "write one CSV line per image to this file");
  cmd->add_option("--calib", opts->calib, "calibration images or folders (for a float .onnx)");
  cmd->add_option("--estimator", opts->estimator,
                  "range estimator: minmax | percentile (default) | mse | best (.onnx only)");
  cmd->add_option("--percentile", opts->percentile,
                  "percentile of the percentile estimator (default 99.99)");
  cmd->add_option("--pooled-copies", opts->pooled_copies,
                  "int8 copies per channel of the first conv, fused with its max pool: 2 (default) "
                  "= 9 bits, 1 = plain int8, 4 = 10 bits (float models)")
      ->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_option("--eta", opts->eta, "steering class threshold η (default 0.1)");
  cmd->add_flag("--no-layers", opts->no_layers, "skip the per-layer SQNR");
  cmd->add_flag("--quiet", opts->quiet, "no progress on stderr");
  cmd->add_option("--format", opts->format, "text | json")->check(CLI::IsMember({"text", "json"}));
  cmd->callback([opts] { run_accuracy(*opts); });
}

}  // namespace wren::cli
