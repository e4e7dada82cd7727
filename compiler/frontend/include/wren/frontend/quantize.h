// Post-training quantization of a float ONNX model (PULP-Dronet v2's
// pulp_dronet_v2.onnx): the float path of docs/integer-semantics.md. The model is read into
// a float graph (BatchNormalization folded into the convolutions in double,
// Clip(0,6) kept as activation bounds, Flatten's CHW order permuted to HWC in
// the FC weights), run with Eigen on the calibration images to collect every
// activation's magnitude histogram, and lowered to an ordinary ir::Graph of
// dialect float_ptq: int8 per-output-channel conv weights, uint8 activations
// after Clip / Relu, int8 for the first conv's signed output and its max pool
// (fused into one conv2d_maxpool layer that keeps 2 copies per channel, 9 bits),
// multiplier/shift requantization everywhere, residual adds that align the two
// branches' scales, and an int32 FC output whose dequantization scale is the
// output tensor's `scale` (steering = raw * scale). Exact layout of the numbers:
// compiler/frontend/src/ptq_lowering.h.
//
//   frontend::QuantizeOptions q;
//   q.calibration = {"../shared/data/calibration"};
//   q.progress = frontend::stderr_progress();  // "calibrating 12/49"
//   frontend::ImportedModel m = frontend::quantize_onnx("pulp_dronet_v2.onnx", q);
//
// Range estimators (per activation tensor, threshold t, scale t / levels):
// percentile (the default: 99.99 % of the non-zero magnitudes), minmax and
// mse (the t minimising clipping + rounding error over the histogram); `best`
// quantizes with each and keeps the one whose outputs are closest to the
// float model on the calibration images (steering RMSE + collision MAE). On
// PULP-Dronet's 49 calibration images the three score within noise of each
// other, so `best` is not the default.
// Optionally the output layer's bias absorbs the mean output error on the
// calibration images (correct_output_bias, off by default).
//
// Errors: Error(io) for unreadable files, Error(invalid_model) naming the
// node for a model outside the supported patterns, Error(invalid_data) naming
// the image for a calibration image of the wrong size or format, Error(usage)
// when no calibration image is given.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wren/frontend/imported_model.h"
#include "wren/ir/ir.h"
#include "wren/ir/pass.h"
#include "wren/perception/crop.h"

namespace wren::frontend {

enum class RangeEstimator { minmax, percentile, mse, best };
const char* estimator_name(RangeEstimator e);  // "minmax", "percentile", "mse", "best"
std::optional<RangeEstimator> estimator_from_name(std::string_view name);

// Called after each image with the stage ("calibrating", "scoring mse",
// "measuring") and the count of images done out of total.
using ProgressFn = std::function<void(std::string_view stage, int done, int total)>;
// Prints "\r<stage> <done>/<total>" to stderr, and a newline after the last.
ProgressFn stderr_progress();

struct QuantizeOptions {
  std::vector<std::filesystem::path> calibration;  // image files and/or folders of images
  RangeEstimator estimator = RangeEstimator::percentile;
  double percentile = 99.99;         // for RangeEstimator::percentile
  double input_scale = 1.0 / 255.0;  // network input = pixel * input_scale (manifest "unit")
  perception::CropParams crop;       // camera-size images are cropped as on the AI-deck
  // Shift the output layer's int32 bias by the mean error of the raw outputs
  // on the calibration images. Off by default: on PULP-Dronet v2 the
  // calibration set's offset (+0.014 steering) does not carry over to the
  // flight frames (measured -0.012 after correction, vs ~0 without).
  bool correct_output_bias = false;
  // Round each conv's weights with error feedback through its calibration
  // inputs' moments (GPTQ) rather than to nearest.
  bool error_feedback_rounding = true;
  // One scale per channel for conv outputs that only convs read (the first
  // conv of PULP-Dronet v2: its narrowest channels span a tenth of the
  // widest), folded into the reading convs' weights.
  bool channel_scales = true;
  // Such a conv output that a max pool alone reads (the first conv) is kept
  // as 2 int8 copies per channel, 9 bits, with conv, copies and pool fused
  // (the 100x100 map is never stored); 1 turns it off. Costs the reading
  // convs twice their MACs on that input.
  int pooled_copies = 2;
  ProgressFn progress;  // optional
};

// How an estimator's quantized network matched the float one on the
// calibration images.
struct EstimatorScore {
  RangeEstimator estimator = RangeEstimator::minmax;
  double steering_rmse = 0.0;
  double collision_mae = 0.0;
  double objective() const { return steering_rmse + collision_mae; }
};

// The quantized graph and its heads, and how it was quantized.
struct QuantizeResult : ImportedModel {
  RangeEstimator estimator = RangeEstimator::minmax;  // the one the graph uses
  std::vector<EstimatorScore> scores;                 // one per estimator tried
  int calibration_images = 0;
};

// Quantizes and runs the standard passes ("import", then infer-shapes, prune),
// calling `hooks` after each.
QuantizeResult quantize_onnx_detailed(const std::filesystem::path& model,
                                      const QuantizeOptions& options,
                                      const ir::PassHooks& hooks = {});

ImportedModel quantize_onnx(const std::filesystem::path& model, const QuantizeOptions& options);

// True when `model` is a float model this path quantizes (BatchNormalization
// or non-integral conv weights, and none of the NEMO / Quantlab markers).
bool is_float_onnx(const std::filesystem::path& model);

}  // namespace wren::frontend
