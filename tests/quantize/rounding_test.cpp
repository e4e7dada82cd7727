// Error-feedback (GPTQ) weight rounding against rounding to nearest.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ptq_rounding.h"

namespace wren::frontend {
namespace {

std::vector<int8_t> nearest(const std::vector<double>& w, const std::vector<double>& s,
                            std::size_t k) {
  std::vector<int8_t> q(w.size());
  for (std::size_t i = 0; i < w.size(); ++i)
    q[i] = static_cast<int8_t>(std::clamp(std::nearbyint(w[i] / s[i / k]), -127.0, 127.0));
  return q;
}

// sum over the samples of ||(W - Q s) x||^2
double output_error(const std::vector<double>& w, const std::vector<int8_t>& q,
                    const std::vector<double>& s, const Eigen::MatrixXd& x) {
  const auto k = static_cast<std::size_t>(x.rows());
  double e = 0.0;
  for (Eigen::Index n = 0; n < x.cols(); ++n)
    for (std::size_t r = 0; r < s.size(); ++r) {
      double d = 0.0;
      for (std::size_t j = 0; j < k; ++j)
        d += (w[r * k + j] - q[r * k + j] * s[r]) * x(static_cast<Eigen::Index>(j), n);
      e += d * d;
    }
  return e;
}

struct Layer {
  std::vector<double> w, s;
  Eigen::MatrixXd x;  // k x samples
};

// Correlated, all-positive inputs as in an image (a common brightness plus
// small detail), so that nearest-rounding errors add up coherently.
Layer random_layer(std::mt19937& rng, int rows, int k, int samples) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Layer l;
  l.x.resize(k, samples);
  for (int i = 0; i < samples; ++i) {
    const double base = u(rng);
    for (int j = 0; j < k; ++j) l.x(j, i) = base + 0.05 * n(rng);
  }
  l.w.resize(static_cast<std::size_t>(rows * k));
  for (double& v : l.w) v = n(rng) * 0.2;
  for (int r = 0; r < rows; ++r) {
    double m = 0.0;
    for (int j = 0; j < k; ++j)
      m = std::max(m, std::fabs(l.w[static_cast<std::size_t>(r * k + j)]));
    l.s.push_back(m / 127.0);
  }
  return l;
}

TEST(ErrorFeedbackRounding, CutsTheOutputErrorOfCorrelatedInputs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const int rows = 4 + trial, k = 9 * (trial + 1);
    const Layer l = random_layer(rng, rows, k, 400);
    const Eigen::MatrixXd h = l.x * l.x.transpose();
    const auto q = round_with_error_feedback(l.w, l.s, h);
    ASSERT_EQ(q.size(), l.w.size());
    for (int8_t v : q) {
      EXPECT_GE(v, -127);
      EXPECT_LE(v, 127);
    }
    const double e_fb = output_error(l.w, q, l.s, l.x);
    const double e_near =
        output_error(l.w, nearest(l.w, l.s, static_cast<std::size_t>(k)), l.s, l.x);
    EXPECT_LT(e_fb, 0.5 * e_near) << "trial " << trial << ": " << e_fb << " vs " << e_near;
  }
}

TEST(ErrorFeedbackRounding, UncorrelatedInputsRoundToNearest) {
  // With H diagonal no error can be compensated elsewhere: the result is
  // rounding to nearest, code for code.
  std::mt19937 rng(3);
  const Layer l = random_layer(rng, 6, 25, 10);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(25, 25);
  for (int j = 0; j < 25; ++j) h(j, j) = 1.0 + j;
  EXPECT_EQ(round_with_error_feedback(l.w, l.s, h), nearest(l.w, l.s, 25));
}

TEST(ErrorFeedbackRounding, InputsThatNeverOccurLeaveTheRestExact) {
  // Input 2 is always zero (its row and column of H are 0): it is rounded to
  // nearest, and the others exactly as in the problem without it.
  std::mt19937 rng(5);
  const Layer l = random_layer(rng, 3, 4, 50);
  Eigen::MatrixXd x = l.x;
  x.row(2).setZero();
  const Eigen::MatrixXd h = x * x.transpose();
  const auto q = round_with_error_feedback(l.w, l.s, h, 0.0);
  const std::vector<int> kept{0, 1, 3};
  Eigen::MatrixXd h3(3, 3);
  std::vector<double> w3;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) h3(i, j) = h(kept[i], kept[j]);
  for (std::size_t r = 0; r < 3; ++r)
    for (int c : kept) w3.push_back(l.w[r * 4 + c]);
  const auto q3 = round_with_error_feedback(w3, l.s, h3, 0.0);
  const auto n = nearest(l.w, l.s, 4);
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_EQ(q[r * 4 + 2], n[r * 4 + 2]) << "row " << r;
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_EQ(q[r * 4 + kept[i]], q3[r * 3 + i]) << "row " << r << " input " << kept[i];
  }
  EXPECT_NE(q3, nearest(w3, l.s, 3)) << "the kept inputs are correlated: feedback changes codes";
}

TEST(ConvPatchMoments, SumsThePatchProductsWithZeroPadding) {
  kernels::Conv2dParams p;
  p.in_h = p.in_w = 2, p.in_c = 1, p.out_c = 1;
  p.out_h = p.out_w = 2, p.k_h = p.k_w = 3, p.pad_top = p.pad_left = p.pad_bottom = p.pad_right = 1;
  ConvPatchMoments m(p);
  const std::vector<float> in{1, 2, 3, 4};
  m.add(in);
  // The centre tap sees every pixel once: sum of squares; the centre and its
  // right neighbour meet on the left column of pixels: 1*2 + 3*4.
  EXPECT_DOUBLE_EQ(m.matrix()(4, 4), 1 + 4 + 9 + 16);
  EXPECT_DOUBLE_EQ(m.matrix()(4, 5), 1 * 2 + 3 * 4);
  EXPECT_DOUBLE_EQ(m.matrix()(0, 0), 1.0)
      << "the top-left tap sees only pixel (0,0), from output (1,1)";
}

}  // namespace
}  // namespace wren::frontend
