#include "wren/perception/local_perception.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_support.h"

namespace wren::perception {
namespace {

using test::set_columns;
using test::set_zone;
using test::uniform_frame;

int32_t weight(const GaussianKernelQ15& w, int dy, int dx) {
  return w[static_cast<size_t>((dy + 2) * 5 + dx + 2)];
}

TEST(GaussianKernel, Q15WeightsSumToOneAndAreSymmetric) {
  for (float sigma : {0.5f, 1.0f, 1.7f, 3.0f}) {
    const auto w = gaussian_kernel_q15(sigma);
    int64_t sum = 0;
    for (int32_t v : w) sum += v;
    EXPECT_EQ(sum, 32768) << "sigma " << sigma;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        EXPECT_EQ(weight(w, dy, dx), weight(w, -dy, dx));
        EXPECT_EQ(weight(w, dy, dx), weight(w, dy, -dx));
        EXPECT_EQ(weight(w, dy, dx), weight(w, dx, dy));
        EXPECT_LE(weight(w, dy, dx), weight(w, 0, 0));
      }
    }
  }
}

TEST(GaussianKernel, Sigma1WeightsAreTheDocumentedOnes) {
  // Computed independently (Python: round(exp(-(dy²+dx²)/2) / Σ · 32768)).
  const GaussianKernelQ15 expected = {97,   436, 719,  436,  97,   436, 1954, 3222, 1954,
                                      436,  719, 3222, 5312, 3222, 719, 436,  1954, 3222,
                                      1954, 436, 97,   436,  719,  436, 97};
  EXPECT_EQ(gaussian_kernel_q15(1.0f), expected);
}

TEST(GaussianKernel, WeightsRoundTheNormalisedGaussian) {
  const double sigma = 1.0;
  double total = 0.0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) total += std::exp(-(dy * dy + dx * dx) / (2 * sigma * sigma));
  }
  const auto w = gaussian_kernel_q15(1.0f);
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const double exact = std::exp(-(dy * dy + dx * dx) / (2 * sigma * sigma)) / total * 32768;
      // Off-centre: rounded to nearest. Centre: also carries the residue (< 25 · 0.5).
      EXPECT_LE(std::abs(weight(w, dy, dx) - exact), (dy == 0 && dx == 0) ? 12.5 : 0.5)
          << dy << "," << dx;
    }
  }
  // Small sigma: all weight at the centre; huge sigma: nearly flat.
  const auto narrow = gaussian_kernel_q15(0.1f);
  EXPECT_EQ(weight(narrow, 0, 0), 32768);
  const auto flat = gaussian_kernel_q15(1000.0f);
  for (size_t i = 0; i < flat.size(); ++i) {
    EXPECT_NEAR(flat[i], 32768 / 25.0, i == 12 ? 12.5 : 0.5) << i;  // 12: the centre
  }
  test::expect_error([] { gaussian_kernel_q15(0.0f); }, ErrorCode::invalid_config, {"sigma"});
  test::expect_error([] { gaussian_kernel_q15(NAN); }, ErrorCode::invalid_config, {"sigma"});
}

// Reference correlation on a map padded to 12x12, independent of the
// boundary tests of the implementation.
std::array<int32_t, 64> reference_filter(const std::array<int32_t, 64>& d,
                                         const GaussianKernelQ15& w) {
  int32_t padded[12][12] = {};
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) padded[r + 2][c + 2] = d[static_cast<size_t>(r * 8 + c)];
  }
  std::array<int32_t, 64> out{};
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      int64_t acc = 0;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx)
          acc += int64_t{weight(w, dy, dx)} * padded[r + 2 + dy][c + 2 + dx];
      }
      out[static_cast<size_t>(r * 8 + c)] = static_cast<int32_t>(acc);
    }
  }
  return out;
}

TEST(LocalPerception, FilterMatchesAPaddedReferenceOnRandomMaps) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> dist(0, 4000);
  const LocalPerceptionParams params = local_perception_params(1.3f);
  for (int trial = 0; trial < 200; ++trial) {
    ToFFrame f;
    for (auto& z : f.zones) z = ToFZone{dist(rng), 1, 5};
    const LocalPerception out = local_perception(f, params);
    EXPECT_EQ(out.filtered_q15, reference_filter(out.distance_mm, params.kernel_q15));
  }
}

TEST(LocalPerception, SingleZoneSpreadsTheKernel) {
  LocalPerceptionParams params;
  params.invalid_zones = InvalidZonePolicy::zero;
  ToFFrame f;  // all invalid → 0 mm
  set_zone(f, 0, 0, 1000);
  const LocalPerception out = local_perception(f, params);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      const int32_t expected = (r <= 2 && c <= 2) ? weight(params.kernel_q15, -r, -c) * 1000 : 0;
      EXPECT_EQ(out.filtered_q15[static_cast<size_t>(r * 8 + c)], expected) << r << "," << c;
    }
  }
  EXPECT_EQ(out.x_dmax, 0);
  EXPECT_EQ(out.y_dmax, 0);
}

TEST(LocalPerception, ZeroPaddingPrefersTheCentreOfAUniformMap) {
  const LocalPerceptionParams params;
  const LocalPerception out = local_perception(uniform_frame(2000), params);
  const int32_t full = 2000 * 32768;
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      const int32_t v = out.filtered_q15[static_cast<size_t>(r * 8 + c)];
      if (r >= 2 && r <= 5 && c >= 2 && c <= 5) {
        EXPECT_EQ(v, full) << r << "," << c;  // the whole kernel is inside
      } else {
        EXPECT_LT(v, full) << r << "," << c;  // padding removes weight
      }
    }
  }
  EXPECT_LT(out.filtered_q15[0], out.filtered_q15[1]);  // the corner loses most
  // docs/perception.md rule (first maximum in row-major order): the tie resolves to (2, 2).
  EXPECT_EQ(out.y_dmax, 2);
  EXPECT_EQ(out.x_dmax, 2);
  EXPECT_EQ(out.x_class, Direction::left);
  EXPECT_EQ(out.d_c_mm, 2000);

  LocalPerceptionParams centre = params;
  centre.tie_break = ArgmaxTieBreak::nearest_centre;
  const LocalPerception c = local_perception(uniform_frame(2000), centre);
  EXPECT_EQ(c.x_dmax, 3);
  EXPECT_EQ(c.y_dmax, 2);
  EXPECT_EQ(c.x_class, Direction::straight);
}

TEST(LocalPerception, ObstacleOnTheLeftTurnsRight) {
  ToFFrame f = uniform_frame(3000);
  set_columns(f, 0, 3, 300);
  const LocalPerception out = local_perception(f, LocalPerceptionParams{});
  EXPECT_GE(out.x_dmax, 5);
  EXPECT_EQ(out.x_class, Direction::right);
  EXPECT_EQ(out.d_c_mm, 1650);  // (300 + 3000 + 300 + 3000) / 4
}

TEST(LocalPerception, ObstacleOnTheRightTurnsLeft) {
  ToFFrame f = uniform_frame(3000);
  set_columns(f, 4, 7, 300);
  const LocalPerception out = local_perception(f, LocalPerceptionParams{});
  EXPECT_LE(out.x_dmax, 2);
  EXPECT_EQ(out.x_class, Direction::left);
}

TEST(LocalPerception, ObstacleInTheCentreTurnsToAFreeSide) {
  ToFFrame f = uniform_frame(3000);
  set_columns(f, 2, 5, 300);
  const LocalPerception sym = local_perception(f, LocalPerceptionParams{});
  EXPECT_NE(sym.x_class, Direction::straight);
  EXPECT_EQ(sym.x_class, Direction::left);  // symmetric: first maximum in row-major order
  EXPECT_EQ(sym.d_c_mm, 300);
  set_columns(f, 6, 7, 3500);  // the right side is farther
  const LocalPerception right = local_perception(f, LocalPerceptionParams{});
  EXPECT_EQ(right.x_class, Direction::right);
}

TEST(LocalPerception, ValidityNeedsATargetAndStatus5Or9) {
  LocalPerceptionParams params;
  params.invalid_zones = InvalidZonePolicy::zero;
  ToFFrame f;
  f.zones[0] = ToFZone{1000, 1, 5};
  f.zones[1] = ToFZone{1000, 2, 9};
  f.zones[2] = ToFZone{1000, 0, 5};   // no target
  f.zones[3] = ToFZone{1000, 1, 4};   // status 4
  f.zones[4] = ToFZone{1000, 1, 10};  // status 10
  f.zones[5] = ToFZone{1000, 1, 255};
  const auto d = policy_distances_mm(f, params);
  EXPECT_EQ(d[0], 1000);
  EXPECT_EQ(d[1], 1000);
  for (size_t i = 2; i < 6; ++i) EXPECT_EQ(d[i], 0) << i;
  EXPECT_EQ(local_perception(f, params).valid_zones, 2);
}

TEST(LocalPerception, InvalidZonePolicies) {
  ToFFrame f;  // all invalid, reported distance 17 mm (as the sensor logs them)
  for (auto& z : f.zones) z = ToFZone{17, 0, 255};
  set_zone(f, 0, 0, 500);
  set_zone(f, 7, 7, 1500);
  LocalPerceptionParams params;

  params.invalid_zones = InvalidZonePolicy::max_range;
  auto d = policy_distances_mm(f, params);
  EXPECT_EQ(d[1], 4000);
  EXPECT_EQ(d[0], 500);

  params.invalid_zones = InvalidZonePolicy::zero;
  d = policy_distances_mm(f, params);
  EXPECT_EQ(d[1], 0);
  EXPECT_EQ(d[63], 1500);

  params.invalid_zones = InvalidZonePolicy::as_reported;
  d = policy_distances_mm(f, params);
  EXPECT_EQ(d[1], 17);

  params.invalid_zones = InvalidZonePolicy::nearest_valid;
  d = policy_distances_mm(f, params);
  EXPECT_EQ(d[1 * 8 + 1], 500);   // next to (0, 0)
  EXPECT_EQ(d[6 * 8 + 6], 1500);  // next to (7, 7)
  EXPECT_EQ(d[3 * 8 + 4], 500);   // equidistant (25): the first in row-major order
  EXPECT_EQ(d[4 * 8 + 4], 1500);  // 32 vs 18

  ToFFrame none;
  d = policy_distances_mm(none, params);
  EXPECT_EQ(d[10], 4000);  // no valid zone at all: max range
}

TEST(LocalPerception, DefaultPolicyTreatsInvalidZonesAsFreeSpace) {
  ToFFrame f = uniform_frame(800);
  for (int r = 0; r < 8; ++r) {
    for (int c = 5; c < 8; ++c) f.zones[static_cast<size_t>(r * 8 + c)] = ToFZone{30, 0, 255};
  }
  const LocalPerception out = local_perception(f, LocalPerceptionParams{});
  EXPECT_EQ(out.x_class, Direction::right);
}

TEST(LocalPerception, ClampsDistancesToTheRange) {
  ToFFrame f = uniform_frame(4852);
  set_zone(f, 0, 1, -20);
  const auto d = policy_distances_mm(f, LocalPerceptionParams{});
  EXPECT_EQ(d[0], 4000);
  EXPECT_EQ(d[1], 0);
}

TEST(LocalPerception, CentralMeanRoundsHalfUp) {
  const auto centre = [](int32_t a, int32_t b, int32_t c, int32_t d) {
    ToFFrame f = uniform_frame(100);
    set_zone(f, 3, 3, a);
    set_zone(f, 3, 4, b);
    set_zone(f, 4, 3, c);
    set_zone(f, 4, 4, d);
    return local_perception(f, LocalPerceptionParams{}).d_c_mm;
  };
  EXPECT_EQ(centre(1000, 1000, 1000, 1001), 1000);  // 1000.25
  EXPECT_EQ(centre(1000, 1000, 1000, 1002), 1001);  // 1000.5
  EXPECT_EQ(centre(1000, 1000, 1001, 1002), 1001);  // 1000.75
  EXPECT_EQ(centre(0, 0, 0, 4000), 1000);
}

TEST(LocalPerception, ValidatesParameters) {
  EXPECT_NO_THROW(validate_local_perception(LocalPerceptionParams{}));
  EXPECT_NO_THROW(validate_local_perception(local_perception_params(2.5f)));
  LocalPerceptionParams p;
  p.max_range_mm = 70000;
  test::expect_error([&] { validate_local_perception(p); }, ErrorCode::invalid_config,
                     {"max_range_mm", "70000"});
  p = LocalPerceptionParams{};
  p.kernel_q15[0] += 1;
  test::expect_error([&] { validate_local_perception(p); }, ErrorCode::invalid_config,
                     {"sum to 32769"});
  p = LocalPerceptionParams{};
  p.sigma = 2.0f;  // kernel still that of sigma 1
  test::expect_error([&] { validate_local_perception(p); }, ErrorCode::invalid_config, {"sigma 2"});
}

}  // namespace
}  // namespace wren::perception
