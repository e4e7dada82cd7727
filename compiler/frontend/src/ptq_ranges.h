// Activation range estimation for post-training quantization. Each tensor's
// magnitudes |x| over all calibration images go into a histogram; an
// estimator picks the clipping threshold t, and the tensor's scale is
// t / levels (levels = 255 for uint8, 127 for int8; symmetric, zero point 0).
//
// Estimators:
//  - minmax:     t = the largest |x| seen. Never clips; wastes levels on outliers.
//  - percentile: t = the `percentile`-th percentile of the non-zero |x|.
//  - mse:        t minimising the expected squared quantization error over the
//                histogram: clipped values cost (|x| - t)^2, the others the
//                rounding noise step^2 / 12 (step = t / levels); exact zeros
//                (ReLU / Clip outputs) cost nothing at any t.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "wren/frontend/quantize.h"

namespace wren::frontend {

// Histogram of |x| over [0, range), `bins` equal bins; the range doubles
// (merging bins pairwise) when a larger value arrives, so one pass suffices.
class MagnitudeHistogram {
 public:
  explicit MagnitudeHistogram(int bins = 2048) : counts_(static_cast<std::size_t>(bins), 0) {}

  void add(std::span<const float> values);

  double max_abs() const { return max_abs_; }
  double range() const { return range_; }
  uint64_t zeros() const { return zeros_; }
  uint64_t nonzeros() const;
  const std::vector<uint64_t>& counts() const { return counts_; }

 private:
  void grow_to(double value);

  std::vector<uint64_t> counts_;
  double range_ = 0.0;
  double max_abs_ = 0.0;
  uint64_t zeros_ = 0;
};

// The clipping threshold for a tensor quantized to `levels` positive levels.
// 0 when the histogram saw only zeros. `estimator` must not be best.
double estimate_threshold(const MagnitudeHistogram& h, RangeEstimator estimator, int levels,
                          double percentile);

}  // namespace wren::frontend
