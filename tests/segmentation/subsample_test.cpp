// SnapshotSegmenter::Params::em_subsample (beyond the paper): the EM iterations read the grid of
// every s-th pixel of every s-th row, the final E-step every pixel. Checked against a naive
// double EM of eq. (19)–(22) over that grid on the reference ratios (scene_support.hpp), with
// the final probability against eq. (19) at every pixel, and against the full EM (s = 1) on
// a painted object; a grid with no valid pixel falls back to every pixel.
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace sm = sensorimotor;

namespace {

// The object (textured ellipse) and the hand (skin disk) painted on a noisy frame of `scene`.
cv::Mat scene_frame(const sm::test::SyntheticScene& scene, cv::Point2d centre, double a, double b, double angle, cv::Mat& object) {
  cv::Mat image = scene.background.clone();
  sm::test::paint_object(image, object, centre, a, b, angle);
  const cv::Mat hand = sm::test::paint_hand(image, cv::Point(static_cast<int>(centre.x + a + 4), static_cast<int>(centre.y + 6)), 7);
  object &= ~hand;
  return scene.noisy(image, 2.0, 17);
}

struct EmState {
  Eigen::Vector2d mean;
  Eigen::Matrix2d cov;
  sm::MixtureWeights w;
};

// `iterations` EM iterations of eq. (19)–(22) in double over the pixels (x, y) with x and y
// multiples of s, from the segmenter's documented start (image centre, σ = initial_extent ×
// size, initial weights); ℓ_o = N p(u | Θ_o) with N the frame's pixels.
EmState naive_grid_em(const sm::test::ReferenceRatios& ref, const sm::SnapshotSegmenter::Params& p, int s, int iterations) {
  const int w = ref.background.cols, h = ref.background.rows;
  EmState st;
  st.mean = Eigen::Vector2d((w - 1) * 0.5, (h - 1) * 0.5);
  st.cov = Eigen::Vector2d(std::pow(p.initial_extent * w, 2), std::pow(p.initial_extent * h, 2)).asDiagonal();
  st.w = p.initial_weights;
  const double pixels = static_cast<double>(w) * h;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Matrix2d inv = st.cov.inverse();
    const double log_k = std::log(pixels) - std::log(2 * M_PI) - 0.5 * std::log(st.cov.determinant());
    double s0 = 0, sb = 0, sh = 0, st_ = 0, n = 0;
    Eigen::Vector2d m1 = Eigen::Vector2d::Zero();
    Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
    for (int y = 0; y < h; y += s) {
      for (int x = 0; x < w; x += s) {
        const double lb = ref.background.at<double>(y, x);
        if (lb < 0) continue;
        const double lh = ref.hand.at<double>(y, x);
        const Eigen::Vector2d u(x, y);
        const Eigen::Vector2d d = u - st.mean;
        const double lo = std::exp(std::max(log_k - 0.5 * d.dot(inv * d), -60.0));
        const double tb = st.w.background * lb, th = st.w.hand * lh, to = st.w.object * lo,
                     tt = st.w.outlier * p.outlier_density;
        const double den = tb + th + to + tt;
        s0 += to / den;
        sb += tb / den;
        sh += th / den;
        st_ += tt / den;
        m1 += (to / den) * u;
        m2 += (to / den) * u * u.transpose();
        n += 1;
      }
    }
    st.mean = m1 / s0;
    st.cov = m2 / s0 - st.mean * st.mean.transpose();
    st.w.object = s0 / n;
    st.w.background = sb / n;
    st.w.hand = sh / n;
    st.w.outlier = st_ / n;
  }
  return st;
}

}  // namespace

TEST(SnapshotSegmenterSubsample, IterationsAreTheEmOfTheGrid) {
  // Odd sizes (the grid's last column and row), an excluded block and a hand; every SIMD path.
  const sm::test::SyntheticScene scene({101, 77}, 8);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  cv::Mat object;
  const cv::Mat frame = scene_frame(scene, {47, 36}, 21, 13, 25, object);
  cv::Mat excluded(scene.size, CV_8UC1, cv::Scalar(0));
  excluded(cv::Rect(70, 5, 20, 15)).setTo(255);
  for (const int s : {2, 3, 4}) {
    sm::SnapshotSegmenter::Params p;
    p.em_subsample = s;
    p.max_iterations = 7;
    p.tolerance = 1e-6;  // all seven iterations run
    for (const auto path : sm::test::simd_paths()) {
      sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
      seg.set_simd(path);
      const sm::Segmentation& out = seg.segment(frame, cv::Mat(), excluded);
      ASSERT_EQ(out.iterations, 7);
      const sm::test::ReferenceRatios ref = sm::test::reference_ratios(seg, frame, cv::Mat(), excluded);
      const EmState want = naive_grid_em(ref, p, s, 7);
      const std::string at = "s " + std::to_string(s) + " path " + std::to_string(static_cast<int>(path));
      EXPECT_LT((out.mean - want.mean).norm(), 1e-3) << at;
      EXPECT_LT((out.covariance - want.cov).norm(), 1e-3 * want.cov.norm()) << at;
      EXPECT_NEAR(out.weights.object, want.w.object, 1e-4) << at;
      EXPECT_NEAR(out.weights.background, want.w.background, 1e-4) << at;
      EXPECT_NEAR(out.weights.hand, want.w.hand, 1e-4) << at;
      EXPECT_NEAR(out.weights.outlier, want.w.outlier, 1e-4) << at;
      // The final E-step reads every pixel: eq. (19) at the returned parameters.
      const Eigen::Matrix2d inv = out.covariance.inverse();
      const double log_k = std::log(static_cast<double>(frame.total())) - std::log(2 * M_PI) - 0.5 * std::log(out.covariance.determinant());
      double worst = 0, mass = 0;
      for (int y = 0; y < frame.rows; ++y) {
        for (int x = 0; x < frame.cols; ++x) {
          const double lb = ref.background.at<double>(y, x);
          double r = 0;
          if (lb >= 0) {
            const Eigen::Vector2d d(x - out.mean.x(), y - out.mean.y());
            const double to = out.weights.object * std::exp(std::max(log_k - 0.5 * d.dot(inv * d), -60.0));
            r = to / (out.weights.background * lb + out.weights.hand * ref.hand.at<double>(y, x) + to +
                      out.weights.outlier * p.outlier_density);
          }
          worst = std::max(worst, std::abs(out.probability.at<float>(y, x) - r));
          mass += r;
        }
      }
      EXPECT_LT(worst, 1e-3) << at;
      EXPECT_NEAR(out.object_mass, mass, 1e-3 * mass) << at;
    }
  }
}

TEST(SnapshotSegmenterSubsample, AgreesWithTheFullEmOnAnObject) {
  // Tracked over frames of a moving object of about 1200 px: the grid's EM finds the label of
  // the full EM (s = 1) and its Gaussian within a fraction of a pixel (s = 2: 0.3 px and 3 % of
  // Σ̄; s = 3, 136 grid pixels on the object: 0.6 px and 8 %).
  const sm::test::SyntheticScene scene({160, 120}, 5);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  for (const int s : {2, 3}) {
    const double mean_px = s == 2 ? 0.3 : 0.6, cov_share = s == 2 ? 0.03 : 0.08;
    sm::SnapshotSegmenter::Params full, grid;
    grid.em_subsample = s;
    sm::SnapshotSegmenter a(model, sm::test::skin_model(), full), b(model, sm::test::skin_model(), grid);
    for (int k = 0; k < 5; ++k) {
      cv::Mat object;
      const cv::Mat frame = scene_frame(scene, {70.0 + 3 * k, 55.0 + 2 * k}, 26, 15, 10.0 * k, object);
      const sm::Segmentation& ra = a.segment(frame);
      const sm::Segmentation& rb = b.segment(frame);
      ASSERT_TRUE(ra.found);
      ASSERT_TRUE(rb.found);
      const std::string at = "s " + std::to_string(s) + " frame " + std::to_string(k);
      EXPECT_LT((ra.mean - rb.mean).norm(), mean_px) << at;
      EXPECT_LT((ra.covariance - rb.covariance).norm(), cov_share * ra.covariance.norm()) << at;
      EXPECT_GT(sm::test::iou(ra.probability > 0.5f, rb.probability > 0.5f), 0.99) << at;
      EXPECT_GT(sm::test::iou(rb.probability > 0.5f, object), 0.85) << at;
    }
  }
}

TEST(SnapshotSegmenterSubsample, AnEmptyGridFallsBackToEveryPixel) {
  // Every grid pixel (x, y even) excluded, the others kept: s = 2 runs the iterations on every
  // pixel, so its result is that of s = 1 with the same mask.
  const sm::test::SyntheticScene scene({64, 48}, 9);
  const sm::BackgroundModel model = sm::test::learn(scene, 5);
  cv::Mat object;
  const cv::Mat frame = scene_frame(scene, {30, 22}, 12, 8, 15, object);
  cv::Mat excluded(scene.size, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < excluded.rows; y += 2) {
    for (int x = 0; x < excluded.cols; x += 2) excluded.at<std::uint8_t>(y, x) = 1;
  }
  sm::SnapshotSegmenter::Params full, grid;
  grid.em_subsample = 2;
  sm::SnapshotSegmenter a(model, sm::test::skin_model(), full), b(model, sm::test::skin_model(), grid);
  const sm::Segmentation& ra = a.segment(frame, cv::Mat(), excluded);
  const sm::Segmentation& rb = b.segment(frame, cv::Mat(), excluded);
  ASSERT_TRUE(ra.found);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(ra.mean, rb.mean);
  EXPECT_EQ(ra.covariance, rb.covariance);
  EXPECT_EQ(cv::norm(ra.probability, rb.probability, cv::NORM_INF), 0.0);
}
