// Error-feedback rounding of convolution weights (the GPTQ algorithm of
// Frantar et al., "GPTQ: Accurate Post-Training Quantization for Generative
// Pre-trained Transformers", 2023). Rounding every weight to the nearest step
// ignores that a conv's inputs are correlated (neighbouring pixels, and on
// PULP-Dronet's first layer an all-positive image): the errors of one output
// channel add up coherently. Here the weights of a channel are rounded one
// input position at a time and each rounding error is spread over the
// positions not yet rounded, through the inverse of the calibration inputs'
// second-moment matrix H = sum x x^T: a greedy descent on ||(W - Q s) X||^2
// over the calibration patches X that ends far below nearest rounding. The
// scales are the caller's (max|w| / 127 per channel in the PTQ lowering);
// only the choice of the integer changes.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <span>
#include <vector>

#include "wren/kernels/conv2d.h"

namespace wren::frontend {

// H = sum over the im2col patches of a conv's input of x x^T, K x K with
// K = k_h * k_w * in_c in the weights' (ky, kx, c) order; zero padding
// contributes zeros, as it does to the convolution.
class ConvPatchMoments {
 public:
  explicit ConvPatchMoments(const kernels::Conv2dParams& p);
  void add(std::span<const float> input_hwc);
  const Eigen::MatrixXd& matrix() const { return h_; }

 private:
  kernels::Conv2dParams p_;
  Eigen::MatrixXd h_;
};

// `weights` is rows x K (row-major, one row per output channel) and
// `row_scales` one positive step per row; returns the int8 codes, each in
// [-127, 127]. `moments` is K x K; `damping` (a fraction of H's mean diagonal,
// added to the diagonal) keeps the inverse defined when some directions never
// occur in the calibration data. An input that is always zero is rounded to
// nearest and passes no error on.
std::vector<int8_t> round_with_error_feedback(std::span<const double> weights,
                                              std::span<const double> row_scales,
                                              const Eigen::MatrixXd& moments,
                                              double damping = 0.01);

}  // namespace wren::frontend
