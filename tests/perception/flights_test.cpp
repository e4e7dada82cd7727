// The perception chain on every ToF frame of the four recorded flights, and
// the fixed-point Gaussian against a double-precision one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "test_support.h"
#include "wren/formats/tof_csv.h"
#include "wren/perception/perceive.h"

namespace wren::perception {
namespace {

const char* const kFlights[] = {"O0", "O9", "A0", "R0"};

struct FloatArgmax {
  double filtered[64] = {};
  int column = 0;
  double best = 0.0;
  double runner_up_gap = 0.0;  // best minus the largest value in another column
  bool tie = false;            // another zone equals the maximum exactly
};

// First maximum in row-major order of the map filtered with the unrounded
// normalised Gaussian, in double precision.
FloatArgmax float_argmax(const std::array<int32_t, 64>& d, double sigma, double& value_at_fixed,
                         int fixed_zone) {
  double g[5][5];
  double total = 0.0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      g[dy + 2][dx + 2] = std::exp(-(dy * dy + dx * dx) / (2 * sigma * sigma));
      total += g[dy + 2][dx + 2];
    }
  }
  FloatArgmax out;
  double* filtered = out.filtered;
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      double acc = 0.0;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int y = r + dy;
          const int x = c + dx;
          if (y >= 0 && y < 8 && x >= 0 && x < 8)
            acc += g[dy + 2][dx + 2] / total * d[static_cast<size_t>(y * 8 + x)];
        }
      }
      filtered[r * 8 + c] = acc;
    }
  }
  int best = 0;
  for (int i = 1; i < 64; ++i) {
    if (filtered[i] > filtered[best]) best = i;
  }
  out.column = best % 8;
  out.best = filtered[best];
  for (int i = 0; i < 64; ++i) {
    if (i != best && filtered[i] == filtered[best]) out.tie = true;
  }
  value_at_fixed = filtered[fixed_zone];
  return out;
}

TEST(Flights, FixedPointGaussianAgreesWithDoubleOnTheArgmaxColumn) {
  const LocalPerceptionParams params;  // sigma 1, max range, row-major ties
  // Worst-case difference between the Q15 and the exact filter at one zone.
  double weight_error = 0.0;
  {
    double total = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) total += std::exp(-(dy * dy + dx * dx) / 2.0);
    }
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        weight_error +=
            std::abs(params.kernel_q15[static_cast<size_t>((dy + 2) * 5 + dx + 2)] / 32768.0 -
                     std::exp(-(dy * dy + dx * dx) / 2.0) / total);
      }
    }
  }
  const double bound_mm = 2.0 * weight_error * params.max_range_mm;
  size_t frames = 0;
  size_t differ = 0;
  size_t ties = 0;
  double max_error_mm = 0.0;
  size_t centre_differs = 0;  // frames whose class the tie-break rule decides
  LocalPerceptionParams centre_ties = params;
  centre_ties.tie_break = ArgmaxTieBreak::nearest_centre;
  for (const char* flight : kFlights) {
    const auto tof = formats::read_tof_csv(test::flight_tof(flight));
    size_t flight_differ = 0;
    for (const auto& frame : tof) {
      const LocalPerception fixed = local_perception(frame, params);
      centre_differs += local_perception(frame, centre_ties).x_class != fixed.x_class ? 1 : 0;
      double value_at_fixed = 0.0;
      const FloatArgmax f =
          float_argmax(fixed.distance_mm, 1.0, value_at_fixed, fixed.y_dmax * 8 + fixed.x_dmax);
      ++frames;
      ties += f.tie ? 1 : 0;
      for (size_t z = 0; z < 64; ++z) {
        const double error_mm = std::abs(fixed.filtered_q15[z] / 32768.0 - f.filtered[z]);
        max_error_mm = std::max(max_error_mm, error_mm);
        ASSERT_LE(error_mm, bound_mm / 2) << flight << " t=" << frame.timestamp_ms << " zone " << z;
      }
      if (f.column != fixed.x_dmax) {
        ++flight_differ;
        // Only a near-tie can flip: the two maxima are within the rounding bound.
        EXPECT_LE(f.best - value_at_fixed, bound_mm)
            << flight << " t=" << frame.timestamp_ms << ": double column " << f.column
            << ", fixed column " << fixed.x_dmax;
      }
    }
    differ += flight_differ;
    std::printf("[ flight %s ] %zu frames, argmax column differs on %zu\n", flight, tof.size(),
                flight_differ);
  }
  std::printf(
      "[ all ] %zu frames: %zu with another column than double precision (bound %.3f mm), "
      "%zu with exact ties in the double map\n",
      frames, differ, bound_mm, ties);
  std::printf("[ all ] largest |Q15 filter - double filter| = %.4f mm\n", max_error_mm);
  EXPECT_EQ(differ, 0u);  // measured: no frame of the four flights flips
  std::printf("[ all ] %zu frames change x_dmax class with the nearest_centre tie-break\n",
              centre_differs);
  EXPECT_GT(frames, 0u);
}

TEST(Flights, EveryFrameRunsInEveryMode) {
  for (const char* flight : kFlights) {
    SCOPED_TRACE(flight);
    const auto tof = formats::read_tof_csv(test::flight_tof(flight));
    for (auto mode : {PerceptionMode::fused, PerceptionMode::global, PerceptionMode::local}) {
      PerceptionParams params;
      params.mode = mode;
      params.filter.low_pass = true;
      PerceptionState state;
      for (const auto& frame : tof) {
        const auto out = perceive(params, state, CnnOutputs{0.3f, 0.2f}, &frame);
        ASSERT_GE(out.x_dmax, 0);
        ASSERT_LE(out.x_dmax, 7);
        ASSERT_GE(out.d_c_mm, 0);
        ASSERT_LE(out.d_c_mm, 4000);
        ASSERT_TRUE(std::isfinite(out.forward_mps) && out.forward_mps >= 0.0f &&
                    out.forward_mps <= 1.5f);
        ASSERT_TRUE(std::isfinite(out.yaw_rate_dps) && std::abs(out.yaw_rate_dps) <= 60.0f);
      }
    }
  }
}

}  // namespace
}  // namespace wren::perception
