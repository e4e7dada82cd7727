#include "ptq_rounding.h"

#include <algorithm>
#include <cmath>

#include "float_im2col.h"
#include "wren/base/error.h"

namespace wren::frontend {

ConvPatchMoments::ConvPatchMoments(const kernels::Conv2dParams& p) : p_(p) {
  WREN_ASSERT(p.groups == 1);
  const int k = p.k_h * p.k_w * p.in_c;
  h_ = Eigen::MatrixXd::Zero(k, k);
}

void ConvPatchMoments::add(std::span<const float> in) {
  const auto& p = p_;
  WREN_ASSERT(static_cast<long long>(in.size()) ==
              static_cast<long long>(p.in_h) * p.in_w * p.in_c);
  const FloatRowMatrix cols = im2col(p, in, 0);
  // Float products per image, double accumulation across images.
  const Eigen::MatrixXf h = cols.transpose() * cols;
  h_ += h.cast<double>();
}

std::vector<int8_t> round_with_error_feedback(std::span<const double> weights,
                                              std::span<const double> row_scales,
                                              const Eigen::MatrixXd& moments, double damping) {
  const auto rows = static_cast<Eigen::Index>(row_scales.size());
  const Eigen::Index k = moments.rows();
  WREN_ASSERT(rows > 0 && moments.cols() == k &&
              static_cast<Eigen::Index>(weights.size()) == rows * k);
  Eigen::MatrixXd h = moments;
  const double lambda = std::max(damping * h.diagonal().mean(), 1e-12);
  for (Eigen::Index i = 0; i < k; ++i) {
    if (h(i, i) == 0.0) h(i, i) = 1.0;  // an input that is always zero: isolated
    h(i, i) += lambda;
  }
  // The upper Cholesky factor U of H^-1 (H^-1 = U^T U): row j of U gives the
  // update that keeps the remaining positions optimal after rounding j.
  const Eigen::LLT<Eigen::MatrixXd> h_llt(h);
  if (h_llt.info() != Eigen::Success)
    fail(ErrorCode::internal, "input moments are not positive definite");
  const Eigen::MatrixXd h_inv = h_llt.solve(Eigen::MatrixXd::Identity(k, k));
  const Eigen::LLT<Eigen::MatrixXd> llt(h_inv);
  if (llt.info() != Eigen::Success)
    fail(ErrorCode::internal, "inverse input moments are not positive definite");
  const Eigen::MatrixXd u = llt.matrixU();
  Eigen::MatrixXd w =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          weights.data(), rows, k);
  std::vector<int8_t> codes(weights.size());
  for (Eigen::Index j = 0; j < k; ++j) {
    for (Eigen::Index r = 0; r < rows; ++r) {
      const double s = row_scales[static_cast<std::size_t>(r)];
      const double q = std::clamp(std::nearbyint(w(r, j) / s), -127.0, 127.0);
      codes[static_cast<std::size_t>(r * k + j)] = static_cast<int8_t>(q);
      const double err = (w(r, j) - q * s) / u(j, j);
      w.row(r).tail(k - j) -= err * u.row(j).tail(k - j);
    }
  }
  return codes;
}

}  // namespace wren::frontend
