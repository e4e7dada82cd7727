// What post-training quantization cost: the quantized graph against the float
// model on a set of images (steering MAE / RMSE, collision-probability MAE,
// agreement of the CNN class left / straight / right at η, per-layer SQNR).
//
//   evaluation::AccuracyOptions o;                     // η = 0.1, pixel / 255
//   evaluation::AccuracyReport r =
//       evaluation::measure_accuracy(model, "pulp_dronet_v2.onnx", images, o);
//
// measure_accuracy() runs the quantized graph with the IR reference executor
// (frontend::run_quantized()). `wren accuracy` measures the compiled plan on
// the runtime instead (evaluation does not depend on the runtime) and feeds
// the same AccuracyMeter; tests/quantize checks that both give the same bits.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wren/evaluation/float_reference.h"
#include "wren/formats/image.h"
#include "wren/frontend/heads.h"
#include "wren/frontend/quantize.h"
#include "wren/ir/ir.h"
#include "wren/ir/reference_executor.h"
#include "wren/perception/crop.h"

namespace wren::evaluation {

struct LayerSqnr {
  std::string name;
  double sqnr_db = 0.0;  // 10 log10(Σ ref² / Σ (ref − dequantized)²) over all images
};

// The CNN-class agreement at one threshold of a sweep.
struct EtaAgreement {
  float eta = 0.1f;
  int decisions_differ = 0;
  double decision_agreement = 1.0;
};

// The thresholds of AccuracyReport::eta_sweep: images near one threshold
// flip by chance (the count moves by several images between neighbouring
// thresholds), so the sweep shows how robust the agreement at `eta` is.
inline constexpr float kEtaSweep[] = {0.05f, 0.08f, 0.1f, 0.12f, 0.15f, 0.2f, 0.25f, 0.3f};

struct AccuracyReport {
  int images = 0;
  double steering_mae = 0.0;
  double steering_rmse = 0.0;
  double steering_bias = 0.0;  // mean of quantized − float steering
  double collision_mae = 0.0;
  double max_steering_error = 0.0;
  double max_collision_error = 0.0;
  int decisions_differ = 0;         // images whose CNN class differs
  double decision_agreement = 1.0;  // share of images with the same CNN class
  float eta = 0.1f;
  std::vector<EtaAgreement> eta_sweep;  // one per kEtaSweep threshold
  double mean_sweep_agreement = 1.0;    // mean of eta_sweep's agreements
  std::vector<LayerSqnr> layers;
};

// The float layer a quantized layer is compared with: a fused layer
// ("Conv_0+MaxPool_1") produces its last part's output.
inline std::string compared_layer(const std::string& name) {
  const std::size_t plus = name.rfind('+');
  return plus == std::string::npos ? name : name.substr(plus + 1);
}

// Accumulates image by image.
class AccuracyMeter {
 public:
  explicit AccuracyMeter(float eta = 0.1f) : eta_(eta) {}
  void add_heads(const frontend::HeadValues& reference, const frontend::HeadValues& quantized);
  // `reference` and `quantized` hold the same layer in HWC order;
  // quantized = integer * scale, `scales` holding one scale for the layer or
  // one per stored channel (element i is channel i % scales.size()); with
  // `copies` > 1 each reference channel is the sum of that many stored ones.
  void add_layer(const std::string& name, std::span<const float> reference,
                 const ir::TensorData& quantized, std::span<const double> scales, int copies = 1);
  // The same with the layer's integers as the plan runtime returns them.
  void add_layer(const std::string& name, std::span<const float> reference,
                 std::span<const int32_t> quantized, std::span<const double> scales,
                 int copies = 1);
  AccuracyReport report() const;

 private:
  struct Layer {
    std::string name;
    double signal = 0.0, noise = 0.0;
  };
  float eta_;
  int images_ = 0, differ_ = 0;
  std::vector<std::pair<float, float>> steering_;  // (reference, quantized) per image
  double steer_abs_ = 0.0, steer_sq_ = 0.0, steer_sum_ = 0.0, col_abs_ = 0.0, steer_max_ = 0.0,
         col_max_ = 0.0;
  std::vector<Layer> layers_;
};

struct AccuracyOptions {
  double input_scale = 1.0 / 255.0;
  perception::CropParams crop;  // camera frames are cropped to the network input
  float eta = 0.1f;
  bool per_layer = true;  // SQNR per layer (runs wren's float executor too)
  frontend::ProgressFn progress;
};

// Float model by OpenCV DNN, quantized graph by frontend::run_quantized(), on every image.
AccuracyReport measure_accuracy(const frontend::ImportedModel& quantized,
                                const std::filesystem::path& float_model,
                                const std::vector<std::filesystem::path>& images,
                                const AccuracyOptions& options);

}  // namespace wren::evaluation
