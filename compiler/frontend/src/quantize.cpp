#include "wren/frontend/quantize.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <optional>

#include "float_executor.h"
#include "float_graph.h"
#include "onnx_model.h"
#include "ptq_lowering.h"
#include "ptq_ranges.h"
#include "ptq_rounding.h"
#include "wren/base/error.h"
#include "wren/formats/image.h"
#include "wren/frontend/float_model.h"
#include "wren/frontend/heads.h"
#include "wren/kernels/conv2d_maxpool.h"

namespace wren::frontend {

const char* estimator_name(RangeEstimator e) {
  switch (e) {
    case RangeEstimator::minmax: return "minmax";
    case RangeEstimator::percentile: return "percentile";
    case RangeEstimator::mse: return "mse";
    case RangeEstimator::best: return "best";
  }
  return "?";
}

std::optional<RangeEstimator> estimator_from_name(std::string_view name) {
  for (RangeEstimator e : {RangeEstimator::minmax, RangeEstimator::percentile, RangeEstimator::mse,
                           RangeEstimator::best}) {
    if (name == estimator_name(e)) return e;
  }
  return std::nullopt;
}

ProgressFn stderr_progress() {
  return [](std::string_view stage, int done, int total) {
    fmt::print(stderr, "\r{} {}/{}", stage, done, total);
    if (done >= total) fmt::print(stderr, "\n");
    std::fflush(stderr);
  };
}

bool is_float_onnx(const std::filesystem::path& model) {
  return is_float_model(OnnxModel(model));
}

namespace {

// True when every reader of tensor t is a conv (groups 1), or a max pool
// whose every reader is.
bool only_convs_read(const FloatGraph& g, int t) {
  bool read = false;
  for (const FloatOp& op : g.ops) {
    if (std::find(op.inputs.begin(), op.inputs.end(), t) == op.inputs.end()) continue;
    read = true;
    if (op.type == FloatOpType::conv && op.conv.groups == 1) continue;
    if (op.type == FloatOpType::maxpool && op.output != g.output && only_convs_read(g, op.output))
      continue;
    return false;
  }
  return read;
}

// Channel c of an HWC activation into hist[c] (nothing when hist is empty).
void add_channels(std::vector<MagnitudeHistogram>& hist, const std::vector<float>& hwc) {
  if (hist.empty()) return;
  const std::size_t c = hist.size();
  std::vector<float> channel(hwc.size() / c);
  for (std::size_t k = 0; k < c; ++k) {
    for (std::size_t i = 0; i < channel.size(); ++i) channel[i] = hwc[i * c + k];
    hist[k].add(channel);
  }
}

std::vector<formats::GrayImage> load_calibration(const QuantizeOptions& options) {
  std::vector<formats::GrayImage> images;
  for (const auto& f : formats::expand_image_paths(options.calibration)) {
    images.push_back(formats::load_network_input(f, options.crop));
  }
  return images;
}

EstimatorScore score(const ir::Graph& g, const ir::OutputHeads& heads, RangeEstimator e,
                     const std::vector<formats::GrayImage>& images,
                     const std::vector<HeadValues>& reference, const ProgressFn& progress) {
  EstimatorScore s;
  s.estimator = e;
  const std::string stage = fmt::format("scoring {}", estimator_name(e));
  for (std::size_t i = 0; i < images.size(); ++i) {
    const HeadValues q = quantized_heads(g, heads, run_quantized(g, images[i]));
    const double ds = q.steering - reference[i].steering;
    s.steering_rmse += ds * ds;
    s.collision_mae += std::fabs(q.collision - reference[i].collision);
    if (progress) progress(stage, static_cast<int>(i + 1), static_cast<int>(images.size()));
  }
  const double n = static_cast<double>(images.size());
  s.steering_rmse = std::sqrt(s.steering_rmse / n);
  s.collision_mae /= n;
  return s;
}

// Shifts the int32 bias of the output layer by the mean error of its raw
// outputs over the calibration images (in output LSBs), so that the offset
// the 8-bit layers accumulate does not bias steering and collision.
void correct_output_bias(ir::Graph& g, const std::vector<formats::GrayImage>& images,
                         const std::vector<std::vector<float>>& reference_raw,
                         const ProgressFn& progress) {
  WREN_ASSERT(!g.ops.empty() && g.ops.back().type == ir::OpType::linear &&
              g.ops.back().output == g.outputs[0]);
  ir::Op& fc = g.ops.back();
  const ir::Tensor& out = g.tensor(fc.output);
  std::vector<double> err(fc.bias.size(), 0.0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::vector<ir::TensorData> outputs = run_quantized(g, images[i]);
    const ir::TensorData& raw = outputs.back();
    for (std::size_t o = 0; o < err.size(); ++o)
      err[o] += raw.at(o) * out.scale_of(static_cast<int>(o)) - reference_raw[i][o];
    if (progress)
      progress("bias correction", static_cast<int>(i + 1), static_cast<int>(images.size()));
  }
  for (std::size_t o = 0; o < err.size(); ++o) {
    fc.bias[o] -= static_cast<int32_t>(std::nearbyint(err[o] / static_cast<double>(images.size()) /
                                                      out.scale_of(static_cast<int>(o))));
  }
}

// What one float pass over the calibration images measures.
struct CalibrationStats {
  std::vector<MagnitudeHistogram> hist;  // per tensor
  // Per tensor, one histogram per channel for the tensors that may get a
  // scale per channel; empty for the others.
  std::vector<std::vector<MagnitudeHistogram>> channel_hist;
  std::vector<std::optional<ConvPatchMoments>> moments;  // per op: its input's, for convs
  std::vector<HeadValues> reference;                     // float heads per image
  std::vector<std::vector<float>> reference_raw;         // the output layer's values per image
};

CalibrationStats collect_statistics(const FloatGraph& fg,
                                    const std::vector<formats::GrayImage>& images,
                                    const QuantizeOptions& options) {
  CalibrationStats st;
  st.hist.resize(fg.tensors.size());
  st.channel_hist.resize(fg.tensors.size());
  st.moments.resize(fg.ops.size());
  std::vector<int> producer(fg.tensors.size(), -1);  // op computing each tensor
  for (std::size_t k = 0; k < fg.ops.size(); ++k)
    producer[static_cast<std::size_t>(fg.ops[k].output)] = static_cast<int>(k);
  // Tensors that may get one scale per channel: conv outputs that only convs
  // read, directly or through max pools (a scale per channel cannot cross an
  // add or the linear layer), with enough values per channel that at least
  // ten lie beyond the percentile (options.percentile, whichever estimator
  // then sets the thresholds): PULP-Dronet's 7x7 maps, estimated per channel
  // from 49 images, clip the held-out images (steering RMSE 0.012).
  const double min_values = 10.0 / std::max(1.0 - options.percentile / 100.0, 1e-9);
  for (std::size_t k = 0; k < fg.ops.size(); ++k) {
    const FloatOp& op = fg.ops[k];
    if (op.type != FloatOpType::conv) continue;
    const ir::Shape& shape = fg.tensor(op.output).shape;
    const double values =
        static_cast<double>(shape.h) * shape.w * static_cast<double>(images.size());
    if (options.channel_scales && op.output != fg.output && values >= min_values &&
        only_convs_read(fg, op.output))
      st.channel_hist[static_cast<std::size_t>(op.output)].resize(
          static_cast<std::size_t>(shape.c));
    if (options.error_feedback_rounding && op.conv.groups == 1) st.moments[k].emplace(op.conv);
  }
  const FloatExecutor exec(fg);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::vector<float> x = normalised_input(images[i], options.input_scale);
    const auto layers = exec.run(x);
    for (std::size_t k = 0; k < fg.ops.size(); ++k) {
      const auto t = static_cast<std::size_t>(fg.ops[k].output);
      st.hist[t].add(layers[k]);
      add_channels(st.channel_hist[t], layers[k]);
      if (st.moments[k]) {
        const int from = producer[static_cast<std::size_t>(fg.ops[k].inputs.at(0))];
        st.moments[k]->add(from < 0 ? x : layers[static_cast<std::size_t>(from)]);
      }
    }
    st.reference.push_back(float_heads(fg, layers));
    st.reference_raw.push_back(layers.back());
    if (options.progress)
      options.progress("calibrating", static_cast<int>(i + 1), static_cast<int>(images.size()));
  }
  return st;
}

}  // namespace

QuantizeResult quantize_onnx_detailed(const std::filesystem::path& model,
                                      const QuantizeOptions& options, const ir::PassHooks& hooks) {
  if (options.calibration.empty()) {
    fail(ErrorCode::usage,
         "{}: a float model needs calibration images to be quantized, and none were given",
         model.string());
  }
  if (!(options.input_scale > 0.0)) fail(ErrorCode::usage, "input scale must be positive");
  const unsigned copies = static_cast<unsigned>(std::max(options.pooled_copies, 0));
  if (!std::has_single_bit(copies) || options.pooled_copies > kernels::kMaxConv2dMaxpoolCopies) {
    fail(ErrorCode::usage, "pooled copies {}: expected a power of two from 1 to {}",
         options.pooled_copies, kernels::kMaxConv2dMaxpoolCopies);
  }
  if (!(options.percentile > 0.0 && options.percentile <= 100.0)) {
    fail(ErrorCode::usage, "percentile {} outside (0, 100]", options.percentile);
  }
  const OnnxModel m(model);
  if (!is_float_model(m)) {
    fail(ErrorCode::invalid_model,
         "{}: not a float model (no BatchNormalization or float weights, or integer "
         "dialect nodes): it needs no calibration",
         model.string());
  }
  const FloatGraph fg = read_float_model(m);
  const std::vector<formats::GrayImage> images = load_calibration(options);
  const FloatTensor& in = fg.tensor(fg.input);
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (images[i].width != in.shape.w || images[i].height != in.shape.h) {
      fail(ErrorCode::invalid_data, "calibration image {} is {}x{}, the model takes {}x{}", i,
           images[i].width, images[i].height, in.shape.w, in.shape.h);
    }
  }

  const CalibrationStats stats = collect_statistics(fg, images, options);
  PtqCalibration calib;
  for (const auto& moments : stats.moments)
    calib.conv_moments.push_back(moments ? moments->matrix() : Eigen::MatrixXd());

  std::vector<RangeEstimator> tried;
  if (options.estimator == RangeEstimator::best) {
    tried = {RangeEstimator::minmax, RangeEstimator::percentile, RangeEstimator::mse};
  } else {
    tried = {options.estimator};
  }
  QuantizeResult result;
  result.heads = fg.heads;
  result.calibration_images = static_cast<int>(images.size());
  double best_objective = 0.0;
  for (RangeEstimator e : tried) {
    calib.thresholds.assign(fg.tensors.size(), 0.0);
    calib.channel_thresholds.assign(fg.tensors.size(), {});
    for (std::size_t t = 0; t < fg.tensors.size(); ++t) {
      const int levels = fg.tensors[t].non_negative ? 255 : 127;
      calib.thresholds[t] = estimate_threshold(stats.hist[t], e, levels, options.percentile);
      for (const MagnitudeHistogram& h : stats.channel_hist[t])
        calib.channel_thresholds[t].push_back(estimate_threshold(h, e, levels, options.percentile));
    }
    ir::Graph g = lower_quantized(
        fg, calib, {.input_scale = options.input_scale, .pooled_copies = options.pooled_copies});
    if (options.correct_output_bias)
      correct_output_bias(g, images, stats.reference_raw, options.progress);
    const EstimatorScore s = score(g, fg.heads, e, images, stats.reference, options.progress);
    result.scores.push_back(s);
    if (result.scores.size() == 1 || s.objective() < best_objective) {
      best_objective = s.objective();
      result.graph = std::move(g);
      result.estimator = e;
    }
  }
  if (hooks.after_pass) hooks.after_pass("import", result.graph);
  ir::run_passes(result.graph, ir::standard_passes(), hooks);
  return result;
}

ImportedModel quantize_onnx(const std::filesystem::path& model, const QuantizeOptions& options) {
  QuantizeResult q = quantize_onnx_detailed(model, options);
  return ImportedModel{std::move(q.graph), q.heads};
}

}  // namespace wren::frontend
