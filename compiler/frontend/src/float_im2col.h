// The patches of a float HWC activation under a conv's geometry, one row per
// output pixel, in the weights' (ky, kx, c) order, zero where the window
// leaves the input: the float executor's GEMM operand and the patch moments
// of error-feedback rounding.
#pragma once

#include <Eigen/Core>
#include <span>

#include "wren/kernels/conv2d.h"

namespace wren::frontend {

using FloatRowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// out_h * out_w rows of k_h * k_w * in_c_per_group values, for group `group`.
FloatRowMatrix im2col(const kernels::Conv2dParams& p, std::span<const float> in_hwc, int group);

}  // namespace wren::frontend
