// SnapshotSegmenter::Params::track_gain (beyond the paper): the lighting gain g is estimated
// after each frame by least squares over the pixels that fit eq. (12) at the current g.
// Checked against a naive double reference of the documented estimate (smooth_bgr's image,
// the model's mean and covariance), against the known gain of a relit synthetic scene, and
// by the label of a painted object under a light 6 % brighter than the model's.
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace sm = sensorimotor;

namespace {

sm::SnapshotSegmenter::Params params(bool track_gain) {
  sm::SnapshotSegmenter::Params p;
  p.track_gain = track_gain;
  return p;
}

// The scene's background under a light of gain g (rounded to grey levels, saturating).
cv::Mat relit(const cv::Mat& image, double g) {
  cv::Mat out;
  image.convertTo(out, CV_8UC3, g);
  return out;
}

// The documented estimate in double: Σ I·Ī / Σ Ī·Ī over the pixels with
// |L⁻¹ (I − g Ī)|² <= 16, I the smoothed frame; `count` the pixels used.
double reference_gain(const sm::BackgroundModel& model, const cv::Mat& frame, const cv::Mat& excluded, double g,
                      double& count) {
  cv::Mat smooth;
  sm::smooth_bgr(frame, model.params().smoothing_sigma, smooth);
  double num = 0.0, den = 0.0;
  count = 0.0;
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      if (!excluded.empty() && excluded.at<std::uint8_t>(y, x) != 0) continue;
      const cv::Vec3f I = smooth.at<cv::Vec3f>(y, x);
      const cv::Vec3f M = model.mean().at<cv::Vec3f>(y, x);
      const cv::Vec6f c = model.covariance().at<cv::Vec6f>(y, x);
      Eigen::Matrix3d S;
      S << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
      const Eigen::Vector3d d(I[0] - g * M[0], I[1] - g * M[1], I[2] - g * M[2]);
      const double m = d.dot(S.ldlt().solve(d));
      if (m > 16.0) continue;
      num += I[0] * M[0] + I[1] * M[1] + I[2] * M[2];
      den += M[0] * M[0] + M[1] * M[1] + M[2] * M[2];
      count += 1.0;
    }
  }
  return num / den;
}

}  // namespace

TEST(SnapshotSegmenterGain, EstimateEqualsTheNaiveReference) {
  const sm::test::SyntheticScene scene({96, 72}, 8);
  const sm::BackgroundModel model = sm::test::learn(scene, 8);
  cv::Mat f = relit(scene.background, 1.03), mask;
  sm::test::paint_object(f, mask, {50.0, 36.0}, 20, 14, 30.0);
  const cv::Mat frame = scene.noisy(f, 2.0, 9);
  cv::Mat excluded = cv::Mat::zeros(frame.size(), CV_8UC1);
  cv::rectangle(excluded, cv::Rect(0, 0, 20, 72), cv::Scalar(255), cv::FILLED);
  sm::SnapshotSegmenter on(model, sm::test::skin_model(), params(true));
  EXPECT_EQ(on.gain(), 1.0);
  on.segment(frame, cv::Mat(), excluded);
  double count = 0.0;
  const double g1 = reference_gain(model, frame, excluded, 1.0, count);
  EXPECT_GT(count, 1000.0);
  EXPECT_NEAR(on.gain(), g1, 2e-4);
  // The next frame is read at g1, and its estimate uses the pixels that fit at g1.
  on.segment(frame, cv::Mat(), excluded);
  const double g2 = reference_gain(model, frame, excluded, g1, count);
  EXPECT_NEAR(on.gain(), g2, 2e-4);
  // Without track_gain, or after reset(), g is 1.
  sm::SnapshotSegmenter off(model, sm::test::skin_model(), params(false));
  off.segment(frame);
  EXPECT_EQ(off.gain(), 1.0);
  on.reset();
  EXPECT_EQ(on.gain(), 1.0);
}

TEST(SnapshotSegmenterGain, ConvergesToTheLightsGain) {
  const sm::test::SyntheticScene scene({96, 72}, 8);
  const sm::BackgroundModel model = sm::test::learn(scene, 8);
  for (const double g : {0.94, 1.0, 1.05}) {
    sm::SnapshotSegmenter on(model, sm::test::skin_model(), params(true));
    for (int k = 0; k < 6; ++k) on.segment(scene.noisy(relit(scene.background, g), 2.0, 200 + k));
    // The texture's mean brightness is well inside [0, 255]: no saturation, and the rounding
    // to grey levels and the noise average out.
    EXPECT_NEAR(on.gain(), g, 0.004) << g;
  }
}

// A light 6 % brighter than the model's: the bright background about the object leaves eq.
// (12) and, inside the object's Gaussian, is labelled object; with the gain tracked, from the
// second frame the label is as good as under the model's own light.
TEST(SnapshotSegmenterGain, KeepsTheBackgroundUnderABrighterLight) {
  const sm::test::SyntheticScene scene({128, 96}, 21);
  const sm::BackgroundModel model = sm::test::learn(scene, 8);
  cv::Mat lit = scene.background.clone(), mask;
  sm::test::paint_object(lit, mask, {62.0, 50.0}, 30, 19, 20.0);
  cv::Mat bright = relit(scene.background, 1.06);
  sm::test::paint_object(bright, mask, {62.0, 50.0}, 30, 19, 20.0);
  sm::SnapshotSegmenter base(model, sm::test::skin_model(), params(false));
  sm::SnapshotSegmenter off(model, sm::test::skin_model(), params(false));
  sm::SnapshotSegmenter on(model, sm::test::skin_model(), params(true));
  for (int k = 0; k < 5; ++k) {
    const cv::Mat l0 = base.segment(scene.noisy(lit, 2.0, 300 + k)).probability > 0.5f;
    const cv::Mat frame = scene.noisy(bright, 2.0, 300 + k);
    const cv::Mat la = off.segment(frame).probability > 0.5f;
    const cv::Mat lb = on.segment(frame).probability > 0.5f;
    if (k == 0) continue;  // the first frame is read at g = 1
    const int wrong0 = cv::countNonZero(l0 & ~mask), wrong_off = cv::countNonZero(la & ~mask),
              wrong_on = cv::countNonZero(lb & ~mask);
    EXPECT_GT(wrong_off, wrong0 + 150) << k;  // the relit background taken for the object
    EXPECT_LE(wrong_on, wrong0 + 10) << k;
    EXPECT_GT(sm::test::iou(lb, mask), sm::test::iou(l0, mask) - 0.005) << k;
    EXPECT_GT(sm::test::iou(lb, mask), sm::test::iou(la, mask) + 0.05) << k;
  }
  EXPECT_NEAR(on.gain(), 1.06, 0.003);
}
