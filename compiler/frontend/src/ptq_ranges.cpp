#include "ptq_ranges.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wren/base/error.h"

namespace wren::frontend {

uint64_t MagnitudeHistogram::nonzeros() const {
  uint64_t n = 0;
  for (uint64_t c : counts_) n += c;
  return n;
}

void MagnitudeHistogram::grow_to(double value) {
  if (range_ == 0.0) {
    range_ = value * 1.0001;  // first non-zero batch: the max lands inside the last bin
    return;
  }
  while (value >= range_) {
    const std::size_t n = counts_.size();
    for (std::size_t i = 0; i < n / 2; ++i) counts_[i] = counts_[2 * i] + counts_[2 * i + 1];
    std::fill(counts_.begin() + static_cast<std::ptrdiff_t>(n / 2), counts_.end(), 0);
    range_ *= 2.0;
  }
}

void MagnitudeHistogram::add(std::span<const float> values) {
  double m = 0.0;
  for (float v : values) m = std::max(m, static_cast<double>(std::fabs(v)));
  if (m > 0.0 && m >= range_) grow_to(m);
  max_abs_ = std::max(max_abs_, m);
  const double per_bin = range_ > 0.0 ? static_cast<double>(counts_.size()) / range_ : 0.0;
  const std::size_t last = counts_.size() - 1;
  for (float v : values) {
    const double a = std::fabs(static_cast<double>(v));
    if (a == 0.0) {
      ++zeros_;
      continue;
    }
    counts_[std::min(last, static_cast<std::size_t>(a * per_bin))] += 1;
  }
}

double estimate_threshold(const MagnitudeHistogram& h, RangeEstimator estimator, int levels,
                          double percentile) {
  WREN_ASSERT(estimator != RangeEstimator::best && levels > 0);
  if (h.max_abs() == 0.0) return 0.0;
  const auto& counts = h.counts();
  const std::size_t bins = counts.size();
  const double width = h.range() / static_cast<double>(bins);
  switch (estimator) {
    case RangeEstimator::minmax: return h.max_abs();
    case RangeEstimator::percentile: {
      const double target = static_cast<double>(h.nonzeros()) * percentile / 100.0;
      double seen = 0.0;
      for (std::size_t b = 0; b < bins; ++b) {
        seen += static_cast<double>(counts[b]);
        if (seen >= target) return std::min(h.max_abs(), width * static_cast<double>(b + 1));
      }
      return h.max_abs();
    }
    case RangeEstimator::mse: {
      // Candidates: every bin edge up to the max.
      const std::size_t last =
          std::min(bins, static_cast<std::size_t>(std::ceil(h.max_abs() / width)));
      double best_t = h.max_abs(), best_err = std::numeric_limits<double>::infinity();
      for (std::size_t e = 1; e <= last; ++e) {
        const double t = std::min(h.max_abs(), width * static_cast<double>(e));
        const double step = t / levels;
        double err = 0.0, inside = 0.0;
        for (std::size_t b = 0; b < bins; ++b) {
          if (counts[b] == 0) continue;
          const double centre = width * (static_cast<double>(b) + 0.5);
          if (centre > t) {
            err += static_cast<double>(counts[b]) * (centre - t) * (centre - t);
          } else {
            inside += static_cast<double>(counts[b]);
          }
        }
        err += inside * step * step / 12.0;
        if (err < best_err) {
          best_err = err;
          best_t = t;
        }
      }
      return best_t;
    }
    case RangeEstimator::best: break;
  }
  return h.max_abs();
}

}  // namespace wren::frontend
