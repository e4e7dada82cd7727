// `wren accuracy`: what post-training quantization cost. Runs the float model
// (OpenCV DNN) and the quantized network on every image and prints steering
// MAE / RMSE, collision-probability MAE, the share of images whose CNN class
// (left / straight / right at η) is the same, and the per-layer SQNR.
//
// MODEL is a float .onnx quantized on the fly from --calib. Compiled plans
// will be accepted once the runtime's plan executor exists; the quantized
// network runs through frontend::run_quantized(), the one place to swap in.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "wren/base/error.h"
#include "wren/formats/image.h"
#include "wren/frontend/ptq_accuracy.h"
#include "wren/frontend/quantize.h"

namespace wren::cli {

namespace {

namespace fe = wren::frontend;

struct AccuracyCliOptions {
  std::string model;
  std::string float_model;
  std::vector<std::string> images;
  std::vector<std::string> calib;
  std::string estimator = "best";
  double percentile = 99.99;
  bool correct_output_bias = false;
  std::string format = "text";
  float eta = 0.1f;
  bool no_layers = false;
  bool quiet = false;
};

double finite_or(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}

nlohmann::json to_json(const AccuracyCliOptions& o, const fe::QuantizeResult& q,
                       const fe::AccuracyReport& r) {
  nlohmann::json calib = nlohmann::json::array();
  for (const auto& s : q.scores) {
    calib.push_back({{"estimator", fe::estimator_name(s.estimator)},
                     {"steering_rmse", s.steering_rmse},
                     {"collision_mae", s.collision_mae}});
  }
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : r.layers)
    layers.push_back({{"name", l.name}, {"sqnr_db", finite_or(l.sqnr_db, 999.0)}});
  return {{"model", o.model},
          {"float_model", o.float_model},
          {"estimator", fe::estimator_name(q.estimator)},
          {"calibration_images", q.calibration_images},
          {"calibration_scores", calib},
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
          {"layers", layers}};
}

void print_text(const AccuracyCliOptions& o, const fe::QuantizeResult& q,
                const fe::AccuracyReport& r) {
  fmt::print("model        {} (float_ptq, quantized from {} calibration images)\n", o.model,
             q.calibration_images);
  fmt::print("estimator    {}\n", fe::estimator_name(q.estimator));
  for (const auto& s : q.scores) {
    fmt::print("  calibration set, {:<10} steering RMSE {:.5f}  collision MAE {:.5f}\n",
               fe::estimator_name(s.estimator), s.steering_rmse, s.collision_mae);
  }
  fmt::print("images       {}\n", r.images);
  fmt::print("steering     MAE {:.5f}  RMSE {:.5f}  max {:.5f}  bias {:+.5f}\n", r.steering_mae,
             r.steering_rmse, r.max_steering_error, r.steering_bias);
  fmt::print("collision    MAE {:.5f}  max {:.5f}\n", r.collision_mae, r.max_collision_error);
  fmt::print("CNN class    {:.2f} % agree at eta {} ({} of {} differ)\n",
             100.0 * r.decision_agreement, r.eta, r.decisions_differ, r.images);
  if (!r.layers.empty()) fmt::print("layer SQNR (quantized vs float activations)\n");
  for (const auto& l : r.layers) fmt::print("  {:<22} {:7.2f} dB\n", l.name, l.sqnr_db);
}

void run_accuracy(const AccuracyCliOptions& o) {
  const std::filesystem::path model(o.model);
  if (model.extension() != ".onnx") {
    fail(ErrorCode::usage,
         "{}: measuring a compiled plan needs the runtime's plan executor, which wren does not "
         "have yet; "
         "pass the float .onnx model with --calib DIR to quantize it on the fly",
         o.model);
  }
  if (o.calib.empty())
    fail(ErrorCode::usage, "{}: a float model needs --calib DIR to be quantized", o.model);
  const auto estimator = fe::estimator_from_name(o.estimator);
  if (!estimator)
    fail(ErrorCode::usage, "unknown estimator '{}' (minmax, percentile, mse, best)", o.estimator);
  fe::QuantizeOptions q;
  for (const auto& c : o.calib) q.calibration.emplace_back(c);
  q.estimator = *estimator;
  q.percentile = o.percentile;
  q.correct_output_bias = o.correct_output_bias;
  if (!o.quiet) q.progress = fe::stderr_progress();
  const fe::QuantizeResult quantized = fe::quantize_onnx_detailed(model, q);

  std::vector<std::filesystem::path> entries(o.images.begin(), o.images.end());
  const auto images = formats::expand_image_paths(entries);
  fe::AccuracyOptions a;
  a.eta = o.eta;
  a.per_layer = !o.no_layers;
  a.input_scale = q.input_scale;
  a.crop = q.crop;
  if (!o.quiet) a.progress = fe::stderr_progress();
  const fe::AccuracyReport report = fe::measure_accuracy(quantized.graph, o.float_model, images, a);
  if (o.format == "json") {
    fmt::print("{}\n", to_json(o, quantized, report).dump(2));
  } else {
    print_text(o, quantized, report);
  }
}

}  // namespace

void add_accuracy_command(CLI::App& app) {
  auto opts = std::make_shared<AccuracyCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy", "Compare a quantized network with its float model (OpenCV DNN) on images");
  cmd->add_option("model", opts->model,
                  "float .onnx model to quantize (plans: once the runtime executor exists)")
      ->required();
  cmd->add_option("--float", opts->float_model, "the float ONNX model to compare with")->required();
  cmd->add_option("--images", opts->images,
                  "image files or folders (PGM, PNG, JPEG; camera frames are cropped)")
      ->required();
  cmd->add_option("--calib", opts->calib,
                  "calibration image folders or files (for an .onnx MODEL)");
  cmd->add_option("--estimator", opts->estimator,
                  "range estimator: minmax | percentile | mse | best (default)");
  cmd->add_option("--percentile", opts->percentile,
                  "percentile of the percentile estimator (default 99.99)");
  cmd->add_flag("--correct-output-bias", opts->correct_output_bias,
                "shift the output bias by the mean output error on the calibration images");
  cmd->add_option("--eta", opts->eta, "steering class threshold η (default 0.1)");
  cmd->add_flag("--no-layers", opts->no_layers, "skip the per-layer SQNR");
  cmd->add_flag("--quiet", opts->quiet, "no progress on stderr");
  cmd->add_option("--format", opts->format, "text | json")->check(CLI::IsMember({"text", "json"}));
  cmd->callback([opts] { run_accuracy(*opts); });
}

}  // namespace wren::cli
