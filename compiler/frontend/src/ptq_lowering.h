// Lowering of a float graph to wren's integer IR once every activation's
// scale is known (post-training quantization, dialect float_ptq).
//
// Numbers (real value = integer * scale, zero point 0 everywhere):
//  - input: the pixel itself, scale = input_scale (1/255 for pixel/255), uint8;
//  - activations: scale = threshold / levels; uint8 (levels 255) when the
//    tensor is non-negative by construction (Clip / Relu, max or sum of such),
//    int8 (levels 127) otherwise (the first conv, which has no ReLU, and its
//    max pool, which keeps its input's scale). A conv output read only by
//    convs (directly or through a max pool) has one scale per channel
//    (`channel_scales`, from each channel's own threshold): a narrow channel
//    keeps its resolution, and the consumer conv folds scale_c / s_ref into
//    input channel c's weights, s_ref the largest channel scale; when a max
//    pool alone reads it and pooled_copies k > 1, conv and pool become one
//    conv2d_maxpool whose output holds k copies per channel, each at scale_c / k
//    (copy j = floor((u + j) / k) of the value u at that step: they sum to u),
//    and its readers repeat every weight over the k copies (s_in / k per unit);
//  - conv weights: int8 symmetric per output channel, s_w[o] = max|w[o]| / 127
//    of the (folded) weights, raised where the bias would not fit int32;
//    rounded to nearest or, given the calibration moments, with error feedback;
//    bias b_q = round(b / (s_in s_w[o])) in the requant offset; the requant
//    y = clamp(((acc + b_q) * M[o] + 2^(s-1)) >> s, lo, hi) with
//    M[o] = round(s_in s_w[o] / s_out * 2^s) < 2^31 and one shift s for the
//    layer (kernels::Requant::from_multiplier_shift, round half up); Clip(a, b)
//    becomes lo = ceil(a / s_out), hi = floor(b / s_out) within the type;
//  - residual add: r_i = x_i * M_i with M_i = round(s_i / s_out * 2^k), then
//    y = clamp((r_1 + r_2 + 2^(k-1)) >> k): both branches aligned to a common
//    scale s_out / 2^k and rounded once;
//  - linear: int8 weights per output row, s_w[r] = max|w[r]| / 127; the
//    int32 output r has the scale s_in * s_w[r] (the output tensor's
//    `channel_scales`, so head r = raw[r] * channel_scales[r]), bias
//    b_q = round(b[r] / (s_in s_w[r])) as int32.
// Every Requant and AddParams is validated; Error(invalid_model) names the op.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "float_graph.h"
#include "wren/ir/ir.h"

namespace wren::frontend {

// What calibration measured, indexed by float tensor / op id.
struct PtqCalibration {
  // The clipping threshold of tensor t (ignored for the input and for max
  // pool outputs, which take their input's scale).
  std::vector<double> thresholds;
  // When not empty (one per channel), tensor t gets per-channel scales from
  // these (each at least 1/16 of thresholds[t], at most it). Only for tensors
  // read by convolutions alone, directly or through max pools.
  std::vector<std::vector<double>> channel_thresholds;
  // When not empty, the patch moments of conv op i's inputs: its weights are
  // rounded with error feedback (ptq_rounding.h) instead of to nearest.
  std::vector<Eigen::MatrixXd> conv_moments;
};

struct PtqLoweringOptions {
  double input_scale = 1.0 / 255.0;
  // A conv output with per-channel scales that a max pool alone reads is
  // stored as this many int8 copies per channel (log2 more bits), with the
  // conv, the copies and the pool fused into one conv2d_maxpool; the convs
  // reading the pool repeat each weight over the copies. 1: plain int8.
  int pooled_copies = 1;
};

ir::Graph lower_quantized(const FloatGraph& graph, const PtqCalibration& calibration,
                          const PtqLoweringOptions& options);

}  // namespace wren::frontend
