// Regression tests of the fuzz findings (tests/fuzz/background_model.cpp, color_gmm.cpp,
// snapshot_segmenter.cpp, segmentation_load.cpp; docs/fuzzing.md).
#include <sensorimotor/segmentation.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdio>
#include <string>

namespace sm = sensorimotor;

// fuzz_background_model: a disparity of 5e19 px was averaged into D̄_u, which save() wrote and
// load() then rejected (D̄_u must be in (0, 1e6]). Disparities above max_disparity now count
// as none, in add(), log_likelihood() and the segmenter's pass.
TEST(FuzzRegression, HugeDisparityIsNoDisparityAndTheModelRoundTrips) {
  sm::BackgroundModel model;
  for (int k = 0; k < 3; ++k) {
    cv::Mat frame(4, 5, CV_8UC3, cv::Scalar(10 + k, 20, 30));
    cv::Mat disparity(4, 5, CV_32F, cv::Scalar(12.0f));
    disparity.at<float>(1, 2) = 5e19f;
    disparity.at<float>(2, 3) = static_cast<float>(sm::BackgroundModel::max_disparity);
    model.add(frame, disparity);
  }
  model.freeze();
  EXPECT_TRUE(std::isnan(model.disparity_mean().at<float>(1, 2)));
  EXPECT_EQ(model.disparity_mean().at<float>(2, 3), static_cast<float>(sm::BackgroundModel::max_disparity));
  EXPECT_EQ(model.disparity_mean().at<float>(0, 0), 12.0f);
  // The disparity term is left out for a frame disparity above the bound.
  const cv::Vec3d c(11, 20, 30);
  EXPECT_EQ(model.log_likelihood(0, 0, c, 2e6), model.log_likelihood(0, 0, c, -1.0));
  EXPECT_NE(model.log_likelihood(0, 0, c, 12.0), model.log_likelihood(0, 0, c, -1.0));
  const std::string path = ::testing::TempDir() + "segmentation_fuzz_regression_background.yml";
  model.save(path);
  const sm::BackgroundModel again = sm::BackgroundModel::load(path);
  std::remove(path.c_str());
  EXPECT_TRUE(std::isnan(again.disparity_mean().at<float>(1, 2)));
  EXPECT_EQ(again.disparity_mean().at<float>(0, 0), 12.0f);
}

// fuzz_color_gmm: max_samples below components cut the samples to fewer than components and
// EM ran on a subset that cannot hold K distinct means. The subset keeps at least K samples.
TEST(FuzzRegression, SubsetKeepsAtLeastOneSamplePerComponent) {
  cv::Mat image(6, 6, CV_8UC3);
  cv::randu(image, 0, 255);
  sm::ColorGmm::Params p;
  p.components = 4;
  p.max_samples = 1;
  const sm::ColorGmm gmm = sm::ColorGmm::fit(image, cv::Mat(), p);
  EXPECT_EQ(gmm.size(), 4);
  EXPECT_EQ(gmm.fit_report().samples, 4U);
  double total = 0.0;
  for (const auto& c : gmm.components()) total += c.weight;
  EXPECT_NEAR(total, 1.0, 1e-9);
}

// fuzz_color_gmm: 45 black pixels and three far colours (one of 1409 grey levels). The M-step
// floored Σ_k through Eigen's closed-form 3x3 solver, which returned a floored eigenvalue of
// 1e-3 under one of 3.6e5 as -2.5e-4, and the model then failed its own constructor's check
// (fit() threw for a valid input). Both the floor and the check use the iterative solver.
TEST(FuzzRegression, FlooredCovarianceOfAnIllConditionedClusterStaysAboveTheFloor) {
  cv::Mat image(3, 16, CV_32FC3, cv::Scalar::all(0));
  const float head[] = {-4.02179339e-08f, 9.76381302e+01f, 1.11614784e+02f, 2.13027237e+02f, -4.87182625e-02f, 1.98951929e-14f,
                        1.17471826e-37f,  -3.97722839e+02f, 0.0f,            1.40914465e+03f, 1.58716440e+00f};
  std::copy(std::begin(head), std::end(head), image.ptr<float>(0));
  sm::ColorGmm::Params p;
  p.components = 2;
  p.max_iterations = 13;
  p.tolerance = 0.0;
  p.variance_floor = 1e-3;
  p.max_samples = 187;
  p.seed = 36438;
  const sm::ColorGmm gmm = sm::ColorGmm::fit(image, cv::Mat(), p);
  ASSERT_EQ(gmm.size(), 2);
  for (const auto& c : gmm.components()) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(c.covariance, Eigen::EigenvaluesOnly);
    EXPECT_GE(eigen.eigenvalues()[0], p.variance_floor * (1.0 - 1e-9));
  }
}

// fuzz_background_model: a colour of -DBL_MAX (finite) made (I − Ī)ᵀ Σ⁻¹ (I − Ī) overflow and
// log_likelihood() return NaN. Colours are grey levels: finite and within ±max_colour.
TEST(FuzzRegression, LogLikelihoodRejectsColoursFarOutsideTheGreyLevels) {
  sm::BackgroundModel model;
  model.add(cv::Mat(3, 4, CV_8UC3, cv::Scalar(100, 150, 120)));
  model.add(cv::Mat(3, 4, CV_8UC3, cv::Scalar(110, 140, 130)));
  model.freeze();
  EXPECT_TRUE(std::isfinite(model.log_likelihood(1, 1, cv::Vec3d(255, 0, -sm::BackgroundModel::max_colour))));
  SM_EXPECT_INVALID((void)model.log_likelihood(1, 1, cv::Vec3d(255, 183.4, -1.7976931348623157e308)),
                    "BackgroundModel::log_likelihood", "bgr", "within ±1e4");
  SM_EXPECT_INVALID((void)model.log_likelihood(1, 1, cv::Vec3d(1.5e4, 0, 0)), "BackgroundModel::log_likelihood", "bgr", "within ±1e4");
}

// fuzz_background_model: with variance_floor = 1e-3, a pixel whose grey colour varies by ~200
// levels between frames had its two unseen directions floored to 1e-3 in double, which the
// float Σ_u lost to rounding: save() wrote a model load() refused ("covariance must be
// symmetric positive definite"). Full-mode eigenvalues are now at least kMinEigenvalueRatio
// of the largest. (This test checks the invariant on near-grey pixels; it does not reproduce
// the fuzzer's smoothed pixel, whose input replays clean with the fix.)
TEST(FuzzRegression, SavedModelWithATinyFloorLoadsBack) {
  sm::BackgroundModel::Params p;
  p.variance_floor = 1e-3;
  p.smoothing_sigma = 0.0;
  sm::BackgroundModel model(p);
  // black, then nearly grey colours (v, v − i, v − j): Σ_u ≈ δ δᵀ with δ near (1, 1, 1) · 90
  // (as in the fuzzer's input: 9721.6, 9715.8, … — one eigenvalue of 29000, two floored).
  cv::Mat black(16, 64, CV_8UC3, cv::Scalar::all(0)), grey(16, 64, CV_8UC3);
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) grey.at<cv::Vec3b>(y, x) = cv::Vec3b(150 + x, 150 + x - y % 4, 150 + x - y / 4);
  }
  model.add(black);
  model.add(grey);
  model.freeze();
  int not_positive_definite = 0;
  for (int y = 0; y < model.size().height; ++y) {
    for (int x = 0; x < model.size().width; ++x) {
      const float* c = model.covariance().ptr<float>(y) + 6 * x;
      Eigen::Matrix3d S;
      S << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S, Eigen::EigenvaluesOnly);
      not_positive_definite += eigen.eigenvalues().minCoeff() < 1e-4;
    }
  }
  EXPECT_EQ(not_positive_definite, 0);
  const std::string path = ::testing::TempDir() + "segmentation_fuzz_regression_tiny_floor.yml";
  model.save(path);
  EXPECT_NO_THROW((void)sm::BackgroundModel::load(path));
  std::remove(path.c_str());
}
