// Range estimators on histograms with known contents.
#include <gtest/gtest.h>

#include <vector>

#include "ptq_ranges.h"

namespace wren::frontend {
namespace {

// 10000 values spread over [0, 1) plus one outlier at 50.
MagnitudeHistogram with_outlier() {
  MagnitudeHistogram h;
  std::vector<float> v;
  for (int i = 0; i < 10000; ++i) v.push_back(static_cast<float>(i) / 10000.0f);
  h.add(v);
  const std::vector<float> outlier{-50.0f};
  h.add(outlier);
  return h;
}

TEST(RangeEstimator, MinMaxIsTheLargestMagnitude) {
  const auto h = with_outlier();
  EXPECT_DOUBLE_EQ(estimate_threshold(h, RangeEstimator::minmax, 255, 99.99), 50.0);
}

TEST(RangeEstimator, PercentileIgnoresTheOutlier) {
  const auto h = with_outlier();
  const double t = estimate_threshold(h, RangeEstimator::percentile, 255, 99.9);
  EXPECT_GT(t, 0.95);
  EXPECT_LT(t, 1.2);  // bins are 50 / 2048 wide after the range grew
}

TEST(RangeEstimator, MseTradesClippingAgainstRounding) {
  // 10^6 values uniform in [0, 1) and one at 50: the error (50 - t)^2 +
  // 10^6 (t / 255)^2 / 12 is smallest at t = 50 / (1 + 10^6 / (12 * 255^2)) = 21.9.
  MagnitudeHistogram h;
  std::vector<float> v;
  for (int i = 0; i < 1000000; ++i) v.push_back((static_cast<float>(i) + 0.5f) / 1e6f);
  h.add(v);
  const std::vector<float> outlier{50.0f};
  h.add(outlier);
  const double expected = 50.0 / (1.0 + 1e6 / (12.0 * 255.0 * 255.0));
  EXPECT_NEAR(estimate_threshold(h, RangeEstimator::mse, 255, 99.99), expected, 0.3);
}

TEST(RangeEstimator, ZerosCostNothing) {
  // Mostly exact zeros (ReLU) and a uniform tail: mse keeps the whole tail.
  MagnitudeHistogram h;
  std::vector<float> v(100000, 0.0f);
  for (int i = 0; i < 1000; ++i) v.push_back(6.0f * static_cast<float>(i + 1) / 1000.0f);
  h.add(v);
  EXPECT_EQ(h.zeros(), 100000u);
  EXPECT_EQ(h.nonzeros(), 1000u);
  EXPECT_GT(estimate_threshold(h, RangeEstimator::mse, 255, 99.99), 5.5);
}

TEST(RangeEstimator, AllZeroTensorHasNoRange) {
  MagnitudeHistogram h;
  const std::vector<float> v(64, 0.0f);
  h.add(v);
  for (auto e : {RangeEstimator::minmax, RangeEstimator::percentile, RangeEstimator::mse}) {
    EXPECT_EQ(estimate_threshold(h, e, 127, 99.99), 0.0);
  }
}

TEST(MagnitudeHistogram, GrowingKeepsEveryCount) {
  MagnitudeHistogram h(16);
  const std::vector<float> a{0.5f, 1.0f}, b{7.0f, -30.0f};
  h.add(a);
  h.add(b);
  EXPECT_EQ(h.nonzeros(), 4u);
  EXPECT_GT(h.range(), 30.0);
  EXPECT_DOUBLE_EQ(h.max_abs(), 30.0);
}

}  // namespace
}  // namespace wren::frontend
