#include "wren/frontend/ptq_accuracy.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "wren/base/error.h"
#include "wren/perception/direction.h"

namespace wren::frontend {

std::vector<ir::TensorData> run_quantized(const ir::Graph& graph, const formats::GrayImage& image) {
  const ir::Tensor& in = graph.tensor(graph.input);
  if (in.dtype != kernels::DType::u8 || image.width != in.shape.w || image.height != in.shape.h ||
      in.shape.c != 1) {
    fail(ErrorCode::invalid_data, "graph '{}': image is {}x{}, the input is {}x{}x{} {}",
         graph.name, image.width, image.height, in.shape.h, in.shape.w, in.shape.c,
         kernels::dtype_name(in.dtype));
  }
  ir::TensorData x = ir::TensorData::zeros(in.shape, in.dtype);
  std::transform(image.pixels.begin(), image.pixels.end(), x.bytes.begin(),
                 [](uint8_t p) { return static_cast<std::byte>(p); });
  return ir::run_reference(graph, x);
}

HeadValues quantized_heads(const ir::Graph& graph, const std::vector<ir::TensorData>& outputs) {
  WREN_ASSERT(graph.outputs.size() == 1 && outputs.size() == graph.ops.size());
  const int out_id = graph.outputs[0];
  const ir::Tensor& t = graph.tensor(out_id);
  const double s_steer = t.scale_of(graph.heads.steering_index);
  const double s_col = t.scale_of(graph.heads.collision_index);
  if (!(s_steer > 0.0 && s_col > 0.0))
    fail(ErrorCode::invalid_model, "graph '{}': output '{}' has no dequantization scale",
         graph.name, t.name);
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    if (graph.ops[i].output != out_id) continue;
    const ir::TensorData& raw = outputs[i];
    HeadValues h;
    h.steering = raw.at(static_cast<std::size_t>(graph.heads.steering_index)) * s_steer;
    const double c = raw.at(static_cast<std::size_t>(graph.heads.collision_index)) * s_col;
    h.collision = graph.heads.collision_sigmoid ? 1.0 / (1.0 + std::exp(-c)) : c;
    return h;
  }
  fail(ErrorCode::internal, "graph '{}': no op computes the output", graph.name);
}

void AccuracyMeter::add_heads(const HeadValues& reference, const HeadValues& quantized) {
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

AccuracyReport measure_accuracy(const ir::Graph& quantized,
                                const std::filesystem::path& float_model,
                                const std::vector<std::filesystem::path>& images,
                                const AccuracyOptions& options) {
  if (images.empty()) fail(ErrorCode::usage, "no images to measure the accuracy on");
  OpenCvReference reference(float_model);
  std::optional<FloatModel> layers_model;
  std::map<std::string, std::size_t> float_index;
  if (options.per_layer) {
    layers_model.emplace(float_model);
    const auto names = layers_model->layer_names();
    for (std::size_t i = 0; i < names.size(); ++i) float_index[names[i]] = i;
  }
  AccuracyMeter meter(options.eta);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const formats::GrayImage img = formats::load_network_input(images[i], options.crop);
    const auto q = run_quantized(quantized, img);
    meter.add_heads(reference.run(img, options.input_scale), quantized_heads(quantized, q));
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

}  // namespace wren::frontend
