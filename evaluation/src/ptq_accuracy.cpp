#include "wren/evaluation/ptq_accuracy.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "wren/base/error.h"
#include "wren/frontend/float_model.h"
#include "wren/perception/direction.h"

namespace wren::evaluation {

void AccuracyMeter::add_heads(const frontend::HeadValues& reference,
                              const frontend::HeadValues& quantized) {
  ++images_;
  const double ds = std::fabs(quantized.steering - reference.steering);
  const double dc = std::fabs(quantized.collision - reference.collision);
  steer_abs_ += ds;
  steer_sum_ += quantized.steering - reference.steering;
  steer_sq_ += ds * ds;
  col_abs_ += dc;
  steer_max_ = std::max(steer_max_, ds);
  col_max_ = std::max(col_max_, dc);
  const auto a = perception::classify_steering(static_cast<float>(reference.steering), eta_);
  const auto b = perception::classify_steering(static_cast<float>(quantized.steering), eta_);
  if (a != b) ++differ_;
  steering_.emplace_back(static_cast<float>(reference.steering),
                         static_cast<float>(quantized.steering));
}

void AccuracyMeter::add_layer(const std::string& name, std::span<const float> reference,
                              const ir::TensorData& quantized, std::span<const double> scales,
                              int copies) {
  std::vector<int32_t> values(static_cast<std::size_t>(quantized.elements()));
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = quantized.at(i);
  add_layer(name, reference, values, scales, copies);
}

void AccuracyMeter::add_layer(const std::string& name, std::span<const float> reference,
                              std::span<const int32_t> quantized, std::span<const double> scales,
                              int copies) {
  const auto k = static_cast<std::size_t>(copies);
  if (copies < 1 || reference.size() * k != quantized.size() || scales.empty()) {
    fail(ErrorCode::internal,
         "layer '{}': float has {} values, quantized {} ({} scales, {} copies)", name,
         reference.size(), quantized.size(), scales.size(), copies);
  }
  auto it =
      std::find_if(layers_.begin(), layers_.end(), [&](const Layer& l) { return l.name == name; });
  if (it == layers_.end()) it = layers_.insert(layers_.end(), Layer{name, 0.0, 0.0});
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const double r = reference[i];
    double q = 0.0;
    for (std::size_t j = i * k; j < (i + 1) * k; ++j) q += quantized[j] * scales[j % scales.size()];
    const double e = r - q;
    it->signal += r * r;
    it->noise += e * e;
  }
}

AccuracyReport AccuracyMeter::report() const {
  AccuracyReport r;
  r.images = images_;
  r.eta = eta_;
  if (images_ > 0) {
    const double n = images_;
    r.steering_mae = steer_abs_ / n;
    r.steering_rmse = std::sqrt(steer_sq_ / n);
    r.steering_bias = steer_sum_ / n;
    r.collision_mae = col_abs_ / n;
    r.max_steering_error = steer_max_;
    r.max_collision_error = col_max_;
    r.decisions_differ = differ_;
    r.decision_agreement = 1.0 - differ_ / n;
    double sum = 0.0;
    for (float eta : kEtaSweep) {
      EtaAgreement e;
      e.eta = eta;
      for (const auto& [ref, q] : steering_) {
        e.decisions_differ +=
            perception::classify_steering(ref, eta) != perception::classify_steering(q, eta);
      }
      e.decision_agreement = 1.0 - e.decisions_differ / n;
      sum += e.decision_agreement;
      r.eta_sweep.push_back(e);
    }
    r.mean_sweep_agreement = sum / static_cast<double>(r.eta_sweep.size());
  }
  for (const Layer& l : layers_) {
    const double db = l.noise > 0.0 ? 10.0 * std::log10(l.signal / l.noise) : INFINITY;
    r.layers.push_back(LayerSqnr{l.name, db});
  }
  return r;
}

AccuracyReport measure_accuracy(const frontend::ImportedModel& model,
                                const std::filesystem::path& float_model,
                                const std::vector<std::filesystem::path>& images,
                                const AccuracyOptions& options) {
  const ir::Graph& quantized = model.graph;
  if (images.empty()) fail(ErrorCode::usage, "no images to measure the accuracy on");
  OpenCvReference reference(float_model);
  std::optional<frontend::FloatModel> layers_model;
  std::map<std::string, std::size_t> float_index;
  if (options.per_layer) {
    layers_model.emplace(float_model);
    const auto names = layers_model->layer_names();
    for (std::size_t i = 0; i < names.size(); ++i) float_index[names[i]] = i;
  }
  AccuracyMeter meter(options.eta);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const formats::GrayImage img = formats::load_network_input(images[i], options.crop);
    const auto q = frontend::run_quantized(quantized, img);
    meter.add_heads(reference.run(img, options.input_scale),
                    frontend::quantized_heads(quantized, model.heads, q));
    if (layers_model) {
      const auto f = layers_model->run(img, options.input_scale);
      for (std::size_t k = 0; k < quantized.ops.size(); ++k) {
        const ir::Op& op = quantized.ops[k];
        auto it = float_index.find(compared_layer(op.name));
        if (it == float_index.end()) {
          fail(ErrorCode::invalid_model,
               "layer '{}' of the quantized graph has no float counterpart in {}", op.name,
               float_model.string());
        }
        const ir::Tensor& t = quantized.tensor(op.output);
        const std::span<const double> scales =
            t.channel_scales.empty() ? std::span<const double>(&t.scale, 1) : t.channel_scales;
        meter.add_layer(op.name, f[it->second], q[k], scales, t.copies);
      }
    }
    if (options.progress)
      options.progress("measuring", static_cast<int>(i + 1), static_cast<int>(images.size()));
  }
  return meter.report();
}

}  // namespace wren::evaluation
