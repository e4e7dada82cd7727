// The accuracy goals, on held-out images only (Himax frames and the
// flights' camera frames cropped to 200x200; never the calibration images):
// steering RMSE <= 0.02, collision MAE <= 0.02 against the float model (OpenCV
// DNN), CNN class (eta = 0.1) identical on >= 99 % of the images. Every 6th
// flight frame keeps the test short (on the reference graph); the CLI test
// quantize_cli_issue_goal measures the whole set with the compiled plan.
#include <gtest/gtest.h>

#include <cmath>

#include "shared_graph.h"
#include "wren/evaluation/ptq_accuracy.h"

namespace wren::evaluation {
namespace {

TEST(Accuracy, HeldOutImagesMeetTheGoals) {
  const auto images = test::held_out_images(6);
  for (const auto& calib : formats::list_image_files(test::calibration_dir())) {
    for (const auto& img : images) ASSERT_NE(img.filename(), calib.filename());
  }
  AccuracyOptions o;
  o.per_layer = true;
  const AccuracyReport r =
      measure_accuracy(test::quantized_dronet(), test::float_model(), images, o);
  EXPECT_EQ(r.images, static_cast<int>(images.size()));
  EXPECT_GT(r.images, 140);
  EXPECT_LE(r.steering_rmse, 0.02);
  EXPECT_LE(r.collision_mae, 0.02);
  EXPECT_GE(r.decision_agreement, 0.99);  // 149 of 149 agree
  ASSERT_EQ(r.layers.size(), 14u);
  for (const auto& l : r.layers) {
    // 8-bit activations: anything under ~15 dB means a broken layer.
    EXPECT_GT(l.sqnr_db, 15.0) << l.name;
  }
  std::printf(
      "held-out %d images: steering MAE %.5f RMSE %.5f, collision MAE %.5f, agreement %.4f\n",
      r.images, r.steering_mae, r.steering_rmse, r.collision_mae, r.decision_agreement);
}

TEST(AccuracyMeter, SweepCountsFlipsAtEachEta) {
  AccuracyMeter m(0.1f);
  m.add_heads({0.09, 0.5}, {0.11, 0.5});    // differs only at 0.1 (0.08: both left)
  m.add_heads({-0.22, 0.5}, {-0.26, 0.5});  // differs at 0.25 only
  m.add_heads({0.5, 0.5}, {0.5, 0.5});      // never
  const AccuracyReport r = m.report();
  ASSERT_EQ(r.eta_sweep.size(), std::size(kEtaSweep));
  double sum = 0.0;
  for (const EtaAgreement& e : r.eta_sweep) {
    const int expected = (e.eta == 0.1f || e.eta == 0.25f) ? 1 : 0;
    EXPECT_EQ(e.decisions_differ, expected) << "eta " << e.eta;
    EXPECT_DOUBLE_EQ(e.decision_agreement, 1.0 - expected / 3.0);
    sum += e.decision_agreement;
  }
  EXPECT_DOUBLE_EQ(r.mean_sweep_agreement, sum / static_cast<double>(r.eta_sweep.size()));
  EXPECT_EQ(r.decisions_differ, 1) << "the meter's own eta";
}

TEST(AccuracyMeter, CountsDecisionFlipsAtEta) {
  AccuracyMeter m(0.1f);
  m.add_heads({0.05, 0.5}, {0.15, 0.5});   // straight vs left
  m.add_heads({-0.5, 0.2}, {-0.45, 0.3});  // right vs right
  const AccuracyReport r = m.report();
  EXPECT_EQ(r.images, 2);
  EXPECT_EQ(r.decisions_differ, 1);
  EXPECT_DOUBLE_EQ(r.decision_agreement, 0.5);
  EXPECT_NEAR(r.steering_mae, (0.1 + 0.05) / 2, 1e-12);
  EXPECT_NEAR(r.steering_rmse, std::sqrt((0.01 + 0.0025) / 2), 1e-12);
  EXPECT_NEAR(r.collision_mae, 0.05, 1e-12);
}

}  // namespace
}  // namespace wren::evaluation
