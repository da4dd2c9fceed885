// SnapshotSegmenter on small synthetic scenes: the once-per-frame ratios against a per-pixel
// double evaluation of eq. (12)–(14) on every SIMD path, responsibilities summing to 1, the
// negative log-likelihood of eq. (18) never increasing, the M-step of eq. (20)–(21) with the
// object responsibilities, the warped window cancelling rotation and scale, exclusion,
// tracking, copies and bad input.
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sm = sensorimotor;
using sm::test::SyntheticScene;

namespace {

// A frame of `scene` with the object (textured ellipse) and the hand (skin disk) painted.
struct Frame {
  cv::Mat image, object, hand;
};

Frame make_frame(const SyntheticScene& scene, cv::Point2d centre, double a, double b, double angle, std::uint64_t noise) {
  Frame f;
  f.image = scene.background.clone();
  sm::test::paint_object(f.image, f.object, centre, a, b, angle);
  f.hand = sm::test::paint_hand(f.image, cv::Point(static_cast<int>(centre.x + a + 4), static_cast<int>(centre.y + 6)), 7);
  f.object &= ~f.hand;
  f.image = scene.noisy(f.image, 2.0, noise);
  return f;
}

// L of eq. (18) in double at the parameters of `s`, from the segmenter's own ratios.
double naive_nll(const sm::SnapshotSegmenter& seg, const sm::Segmentation& s) {
  const cv::Mat lb = seg.background_ratio(), lh = seg.hand_ratio();
  const Eigen::Matrix2d inv = s.covariance.inverse();
  const double n_pixels = static_cast<double>(lb.total());
  const double log_k = std::log(n_pixels) - std::log(2 * M_PI) - 0.5 * std::log(s.covariance.determinant());
  double total = 0.0;
  long long n = 0;
  for (int y = 0; y < lb.rows; ++y) {
    for (int x = 0; x < lb.cols; ++x) {
      const double b = lb.at<float>(y, x);
      if (b < 0) continue;
      const Eigen::Vector2d d(x - s.mean.x(), y - s.mean.y());
      const double lo = std::exp(std::max(log_k - 0.5 * d.dot(inv * d), -60.0));
      total += std::log(s.weights.background * b + s.weights.hand * lh.at<float>(y, x) + s.weights.object * lo +
                        s.weights.outlier * seg.params().outlier_density);
      ++n;
    }
  }
  return static_cast<double>(n) * std::log(256.0 * 256.0 * 256.0 * n_pixels) - total;
}

double ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  ga.convertTo(ga, CV_64F);
  gb.convertTo(gb, CV_64F);
  ga -= cv::mean(ga)[0];
  gb -= cv::mean(gb)[0];
  return ga.dot(gb) / std::sqrt(ga.dot(ga) * gb.dot(gb));
}

}  // namespace

TEST(SnapshotSegmenter, RatiosEqualAPerPixelEvaluationOnEveryPath) {
  const SyntheticScene scene({61, 37}, 4);
  cv::Mat disparity(scene.size, CV_32F, cv::Scalar(20));
  const sm::BackgroundModel model = sm::test::learn(scene, 6, {}, disparity);
  Frame f = make_frame(scene, {30, 18}, 12, 8, 20, 5);
  cv::Mat frame_disparity(scene.size, CV_32F, cv::Scalar(20.5));
  frame_disparity.setTo(60, f.object);
  frame_disparity(cv::Rect(0, 0, 9, 9)).setTo(std::numeric_limits<float>::quiet_NaN());
  frame_disparity(cv::Rect(50, 0, 5, 5)).setTo(std::numeric_limits<float>::infinity());
  frame_disparity(cv::Rect(50, 30, 5, 5)).setTo(-1);
  cv::Mat excluded(scene.size, CV_8UC1, cv::Scalar(0));
  excluded(cv::Rect(40, 25, 15, 9)).setTo(7);
  for (const double border : {0.0, 0.25}) {
    sm::SnapshotSegmenter::Params p;
    p.hand_border = border;
    for (const auto path : sm::test::simd_paths()) {
      sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
      seg.set_simd(path);
      for (const bool with : {false, true}) {
        (void)seg.segment(f.image, with ? frame_disparity : cv::Mat(), excluded);
        const sm::test::ReferenceRatios ref =
            sm::test::reference_ratios(seg, f.image, with ? frame_disparity : cv::Mat(), excluded);
        const cv::Mat lb = seg.background_ratio(), lh = seg.hand_ratio();
        double worst_b = 0, worst_h = 0;
        for (int y = 0; y < lb.rows; ++y) {
          for (int x = 0; x < lb.cols; ++x) {
            const double rb = ref.background.at<double>(y, x), rh = ref.hand.at<double>(y, x);
            worst_b = std::max(worst_b, std::abs(lb.at<float>(y, x) - rb) / (std::abs(rb) + 1e-30));
            worst_h = std::max(worst_h, std::abs(lh.at<float>(y, x) - rh) / (std::abs(rh) + 1e-30));
          }
        }
        // Float arithmetic on log-ratios up to ~25: relative 2e-5 covers exp(25 ± 5e-7 · 25).
        EXPECT_LT(worst_b, 2e-4) << "path " << static_cast<int>(path) << " disparity " << with << " border " << border;
        EXPECT_LT(worst_h, 2e-4) << "path " << static_cast<int>(path) << " disparity " << with << " border " << border;
      }
    }
  }
}

TEST(SnapshotSegmenter, PathsAgree) {
  const SyntheticScene scene({80, 60}, 6);
  const sm::BackgroundModel model = sm::test::learn(scene, 5);
  const Frame f = make_frame(scene, {40, 30}, 14, 9, -15, 9);
  std::vector<sm::Segmentation> results;
  for (const auto path : sm::test::simd_paths()) {
    sm::SnapshotSegmenter seg(model, sm::test::skin_model());
    seg.set_simd(path);
    results.push_back(seg.segment(f.image));
  }
  for (std::size_t i = 1; i < results.size(); ++i) {
    EXPECT_LT((results[i].mean - results[0].mean).norm(), 1e-3);
    EXPECT_LT((results[i].covariance - results[0].covariance).norm(), 1e-2);
    EXPECT_LT(cv::norm(results[i].probability, results[0].probability, cv::NORM_INF), 1e-3);
  }
}

TEST(SnapshotSegmenter, ResponsibilitiesSumToOne) {
  const SyntheticScene scene({70, 50}, 8);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  const Frame f = make_frame(scene, {33, 24}, 13, 9, 35, 2);
  cv::Mat excluded(scene.size, CV_8UC1, cv::Scalar(0));
  excluded(cv::Rect(0, 40, 20, 10)).setTo(255);
  sm::SnapshotSegmenter seg(model, sm::test::skin_model());
  const sm::Segmentation& s = seg.segment(f.image, cv::Mat(), excluded);
  cv::Mat r;
  seg.responsibilities(s, r);
  ASSERT_EQ(r.type(), CV_32FC4);
  for (int y = 0; y < r.rows; ++y) {
    for (int x = 0; x < r.cols; ++x) {
      const cv::Vec4f v = r.at<cv::Vec4f>(y, x);
      if (excluded.at<std::uint8_t>(y, x) != 0) {
        EXPECT_EQ(v, cv::Vec4f(0, 0, 0, 0));
        EXPECT_EQ(s.probability.at<float>(y, x), 0.0f);
        continue;
      }
      EXPECT_NEAR(v[0] + v[1] + v[2] + v[3], 1.0, 1e-5) << x << "," << y;
      for (int k = 0; k < 4; ++k) EXPECT_GE(v[k], 0.0f);
      EXPECT_NEAR(v[2], s.probability.at<float>(y, x), 2e-5) << x << "," << y;  // the kernel's P(Θ_o | I_u, u)
    }
  }
  // The labels match the painted parts.
  cv::Mat object_label(r.size(), CV_8UC1), hand_label(r.size(), CV_8UC1);
  for (int y = 0; y < r.rows; ++y) {
    for (int x = 0; x < r.cols; ++x) {
      const cv::Vec4f v = r.at<cv::Vec4f>(y, x);
      object_label.at<std::uint8_t>(y, x) = v[2] > 0.5f ? 255 : 0;
      hand_label.at<std::uint8_t>(y, x) = v[1] > 0.5f ? 255 : 0;
    }
  }
  EXPECT_GT(sm::test::iou(object_label, f.object), 0.75);
  cv::Mat hand_inside;
  cv::erode(f.hand, hand_inside, cv::Mat());
  EXPECT_EQ(cv::countNonZero(hand_inside & ~hand_label), 0);
}

TEST(SnapshotSegmenter, NegativeLogLikelihoodNeverIncreases) {
  const SyntheticScene scene({90, 64}, 12);
  cv::Mat disparity(scene.size, CV_32F, cv::Scalar(20));
  const sm::BackgroundModel model = sm::test::learn(scene, 6, {}, disparity);
  sm::SnapshotSegmenter::Params p;
  p.record_likelihood = true;
  p.max_iterations = 60;
  p.tolerance = 1e-4;
  int checked = 0;
  for (const bool estimate : {true, false}) {
    p.estimate_weights = estimate;
    sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
    for (int k = 0; k < 4; ++k) {
      const Frame f = make_frame(scene, {30.0 + 8 * k, 26.0 + 3 * k}, 14, 8, 25.0 * k, 30 + k);
      std::optional<sm::ObjectPrior> prior;
      if (k == 2) prior = sm::ObjectPrior{Eigen::Vector2d(70, 50), Eigen::Matrix2d::Identity() * 400};  // starts off the object
      cv::Mat d = disparity.clone();
      d.setTo(50, f.object);
      const sm::Segmentation& s = seg.segment(f.image, k % 2 == 0 ? d : cv::Mat(), cv::Mat(), prior);
      ASSERT_EQ(s.negative_log_likelihood.size(), static_cast<std::size_t>(s.iterations) + 1);
      ASSERT_GE(s.iterations, 2);
      for (std::size_t i = 1; i < s.negative_log_likelihood.size(); ++i) {
        // EM never increases L; float sums over n pixels carry about 1e-7 n nats of rounding.
        EXPECT_LE(s.negative_log_likelihood[i], s.negative_log_likelihood[i - 1] + 1e-6 * static_cast<double>(s.pixels))
            << "frame " << k << " iteration " << i;
        ++checked;
      }
      // The last entry is eq. (18) at the returned parameters.
      EXPECT_NEAR(s.negative_log_likelihood.back(), naive_nll(seg, s), 1e-6 * std::abs(s.negative_log_likelihood.back()));
      EXPECT_GT(s.negative_log_likelihood.front() - s.negative_log_likelihood.back(), 0.0);
    }
  }
  EXPECT_GT(checked, 16);
}

TEST(SnapshotSegmenter, MStepUsesTheObjectResponsibilities) {
  // At convergence ū and Σ̄ are the P(Θ_o | I_u, u)-weighted moments of the pixel
  // coordinates (eq. 20–21 read with the object responsibilities).
  const SyntheticScene scene({100, 70}, 14);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  const Frame f = make_frame(scene, {45, 33}, 20, 11, 30, 3);
  sm::SnapshotSegmenter::Params p;
  p.tolerance = 1e-5;
  p.max_iterations = 200;
  p.hand_border = 0.25;  // the painted hand's smoothed outline is a skin/background blend
  sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
  const sm::Segmentation& s = seg.segment(f.image);
  ASSERT_TRUE(s.converged);
  ASSERT_TRUE(s.found);
  double w = 0, mx = 0, my = 0;
  for (int y = 0; y < s.probability.rows; ++y) {
    for (int x = 0; x < s.probability.cols; ++x) {
      const double r = s.probability.at<float>(y, x);
      w += r;
      mx += r * x;
      my += r * y;
    }
  }
  mx /= w;
  my /= w;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (int y = 0; y < s.probability.rows; ++y) {
    for (int x = 0; x < s.probability.cols; ++x) {
      const double r = s.probability.at<float>(y, x);
      const Eigen::Vector2d d(x - mx, y - my);
      S += r * d * d.transpose();
    }
  }
  S /= w;
  EXPECT_NEAR(s.mean.x(), mx, 1e-3);
  EXPECT_NEAR(s.mean.y(), my, 1e-3);
  EXPECT_LT((s.covariance - S).norm(), 1e-3 * S.norm());
  EXPECT_NEAR(s.object_mass, w, 1e-3 * w);
  // The true object's moments are close (the object is a filled ellipse of axes 20 × 11 at 30°).
  EXPECT_LT((s.mean - Eigen::Vector2d(45, 33)).norm(), 1.5);
  EXPECT_NEAR(s.ellipse.angle, 30.0, 4.0);
  EXPECT_NEAR(s.ellipse.size.width, 40.0, 4.0);   // 2k√λ₁ with k = 2: the ellipse's full axes
  EXPECT_NEAR(s.ellipse.size.height, 22.0, 3.0);
  EXPECT_GT(s.fill, 0.8);
}

TEST(SnapshotSegmenter, WindowCancelsInPlaneRotationAndScale) {
  const SyntheticScene scene({200, 160}, 21);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  sm::SnapshotSegmenter::Params p;
  p.track = false;
  sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
  // The same textured object, then rotated in-plane by 30° and scaled by 1.5.
  cv::Mat a = scene.background.clone(), b = scene.background.clone(), ma, mb;
  sm::test::paint_object(a, ma, {100, 80}, 30, 16, 0);
  sm::test::paint_object(b, mb, {96, 83}, 45, 24, 30);
  const sm::Segmentation wa = seg.segment(scene.noisy(a, 2.0, 1));
  const sm::Segmentation wb = seg.segment(scene.noisy(b, 2.0, 2));
  EXPECT_NEAR(wb.ellipse.angle - wa.ellipse.angle, 30.0, 3.0);
  EXPECT_NEAR(wb.ellipse.size.width / wa.ellipse.size.width, 1.5, 0.1);
  const double r = ncc(wa.window, wb.window);
  EXPECT_GE(r, 0.9);
  // A different object (same shape, another colour) does not match as well.
  cv::Mat c = scene.background.clone(), mc;
  sm::test::paint_object(c, mc, {100, 80}, 30, 16, 0);
  c.setTo(cv::Scalar(200, 60, 200), mc);
  const sm::Segmentation wc = seg.segment(scene.noisy(c, 2.0, 3));
  EXPECT_LT(ncc(wa.window, wc.window), r);
}

// The window against the documented warp evaluated in double: window pixel (i, j) samples
// ū + (i − (W − 1)/2) e₁ / s + (j − (H − 1)/2) e₂ / s, e₁ the major axis of Σ̄ (x > 0), e₂ = e₁
// turned by +90°, s = min(W / 2a, H / 2b) for the ellipse's half-axes a ≥ b; bilinear colour
// times bilinear P(Θ_o), 0 outside the frame. An object by the corner puts window pixels
// inside, across and outside the frame's edges (the interior and the edge paths of the warp).
TEST(SnapshotSegmenter, WindowIsTheBilinearWarpOfFrameAndProbability) {
  const SyntheticScene scene({120, 90}, 23);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  for (const auto path : sm::test::simd_paths()) {
    sm::SnapshotSegmenter seg(model, sm::test::skin_model());
    seg.set_simd(path);
    for (const cv::Point2d centre : {cv::Point2d(14, 12), cv::Point2d(60, 45), cv::Point2d(108, 80)}) {
      cv::Mat frame = scene.background.clone(), mask;
      sm::test::paint_object(frame, mask, centre, 16, 10, 25);
      frame = scene.noisy(frame, 2.0, 7);
      seg.reset();
      const sm::Segmentation& r = seg.segment(frame);
      const cv::Mat prob = r.probability;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(r.covariance);
      Eigen::Vector2d e1 = eig.eigenvectors().col(1);
      if (e1.x() < 0 || (e1.x() == 0 && e1.y() < 0)) e1 = -e1;
      const Eigen::Vector2d e2(-e1.y(), e1.x());
      const double k = seg.params().ellipse_scale;
      const double a = k * std::sqrt(eig.eigenvalues()(1)), b = k * std::sqrt(std::max(eig.eigenvalues()(0), 0.0));
      const cv::Size win = seg.params().window_size;
      const double scale = std::min(win.width / (2 * a), win.height / (2 * b));
      const auto at = [&](int x, int y, int c) -> double {
        if (x < 0 || y < 0 || x >= frame.cols || y >= frame.rows) return 0.0;
        return c < 3 ? frame.at<cv::Vec3b>(y, x)[c] : prob.at<float>(y, x);
      };
      int inside = 0, across = 0, outside = 0;
      double worst_colour = 0, worst_prob = 0;
      for (int j = 0; j < win.height; ++j) {
        for (int i = 0; i < win.width; ++i) {
          const Eigen::Vector2d u = r.mean + ((i - 0.5 * (win.width - 1)) * e1 + (j - 0.5 * (win.height - 1)) * e2) / scale;
          const int x0 = static_cast<int>(std::floor(u.x())), y0 = static_cast<int>(std::floor(u.y()));
          const double fx = u.x() - x0, fy = u.y() - y0;
          const int in = (x0 >= 0 && y0 >= 0 && x0 + 1 < frame.cols && y0 + 1 < frame.rows) ? 1 : 0;
          const int out = (x0 + 1 < 0 || y0 + 1 < 0 || x0 >= frame.cols || y0 >= frame.rows) ? 1 : 0;
          inside += in;
          outside += out;
          across += 1 - in - out;
          double v[4];
          for (int c = 0; c < 4; ++c) {
            v[c] = (1 - fx) * (1 - fy) * at(x0, y0, c) + fx * (1 - fy) * at(x0 + 1, y0, c) + (1 - fx) * fy * at(x0, y0 + 1, c) +
                   fx * fy * at(x0 + 1, y0 + 1, c);
          }
          worst_prob = std::max(worst_prob, std::abs(r.window_probability.at<float>(j, i) - v[3]));
          for (int c = 0; c < 3; ++c) {
            const double want = std::clamp(v[c] * v[3], 0.0, 255.0);
            worst_colour = std::max(worst_colour, std::abs(r.window.at<cv::Vec3b>(j, i)[c] - want));
          }
        }
      }
      EXPECT_LE(worst_colour, 0.5 + 1e-3) << "centre " << centre << " path " << static_cast<int>(path);
      EXPECT_LE(worst_prob, 1e-5) << "centre " << centre << " path " << static_cast<int>(path);
      EXPECT_GT(inside, 0) << centre;
      if (centre.x < 20 || centre.x > 100) {
        EXPECT_GT(across, 0) << centre;
        EXPECT_GT(outside, 0) << centre;
      }
    }
  }
}

TEST(SnapshotSegmenter, ExcludedPixelsAreLeftOut) {
  const SyntheticScene scene({90, 60}, 17);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  Frame f = make_frame(scene, {40, 30}, 12, 8, 0, 4);
  // An "arm": a grey bar touching the object.
  cv::Mat arm = cv::Mat::zeros(scene.size, CV_8UC1);
  cv::rectangle(arm, cv::Rect(20, 36, 14, 24), cv::Scalar(255), cv::FILLED);
  arm &= ~f.object;
  f.image.setTo(cv::Scalar(90, 90, 95), arm);
  sm::SnapshotSegmenter::Params p;
  p.track = false;
  p.hand_border = 0.25;  // the painted hand's smoothed outline is a skin/background blend
  sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
  const sm::Segmentation with_arm = seg.segment(f.image);
  cv::Mat excluded;
  cv::dilate(arm, excluded, cv::Mat());
  excluded &= ~f.object;
  const sm::Segmentation without = seg.segment(f.image, cv::Mat(), excluded);
  EXPECT_GT(cv::countNonZero((with_arm.probability > 0.5f) & arm), 50);  // not excluded: taken as object
  EXPECT_EQ(cv::countNonZero((without.probability > 0.0f) & excluded), 0);
  EXPECT_EQ(without.pixels, static_cast<long long>(scene.size.area() - cv::countNonZero(excluded)));
  EXPECT_GT(sm::test::iou(without.probability > 0.5f, f.object), sm::test::iou(with_arm.probability > 0.5f, f.object));
  EXPECT_GT(sm::test::iou(without.probability > 0.5f, f.object), 0.75);
}

TEST(SnapshotSegmenter, TrackingPriorAndReset) {
  const SyntheticScene scene({120, 90}, 23);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  sm::SnapshotSegmenter::Params p;
  p.hand_border = 0.25;  // the painted hand's smoothed outline is a skin/background blend
  sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
  const Frame f1 = make_frame(scene, {92, 24}, 14, 9, 10, 1), f2 = make_frame(scene, {94, 25}, 14, 9, 12, 2);
  const int cold = seg.segment(f1.image).iterations;
  const sm::Segmentation warm = seg.segment(f2.image);
  EXPECT_LT(warm.iterations, cold);
  EXPECT_LT((warm.mean - Eigen::Vector2d(94, 25)).norm(), 1.5);
  seg.reset();
  EXPECT_EQ(seg.segment(f1.image).iterations, cold);  // from the image centre again
  // A prior at the object converges at once; the found object's mean is the same.
  const sm::Segmentation primed = seg.segment(f1.image, cv::Mat(), cv::Mat(),
                                              sm::ObjectPrior{warm.mean, warm.covariance});
  EXPECT_LE(primed.iterations, cold);
  EXPECT_LT((primed.mean - seg.segment(f1.image).mean).norm(), 0.5);
}

TEST(SnapshotSegmenter, NoObjectAndNothingLeft) {
  const SyntheticScene scene({60, 40}, 29);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  sm::SnapshotSegmenter seg(model, sm::test::skin_model());
  const sm::Segmentation& empty = seg.segment(scene.noisy(scene.background, 2.0, 999));
  EXPECT_FALSE(empty.found);
  EXPECT_LT(empty.object_mass, seg.params().min_object_mass);
  EXPECT_TRUE(std::isfinite(empty.mean.x()) && std::isfinite(empty.covariance.norm()));
  const cv::Mat all(scene.size, CV_8UC1, cv::Scalar(1));
  const sm::Segmentation& none = seg.segment(scene.background, cv::Mat(), all);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.pixels, 0);
  EXPECT_EQ(cv::countNonZero(none.probability), 0);
  EXPECT_EQ(none.iterations, 0);
}

TEST(SnapshotSegmenter, KeptResultsSurviveTheNextCall) {
  const SyntheticScene scene({80, 60}, 31);
  const sm::BackgroundModel model = sm::test::learn(scene, 5);
  sm::SnapshotSegmenter seg(model, sm::test::skin_model());
  const Frame f1 = make_frame(scene, {30, 30}, 12, 8, 0, 1), f2 = make_frame(scene, {52, 28}, 10, 9, 60, 2);
  const sm::Segmentation kept = seg.segment(f1.image);  // a copy (DeepMat: deep)
  const cv::Mat prob = kept.probability.clone(), window = kept.window.clone();
  (void)seg.segment(f2.image);
  EXPECT_EQ(cv::norm(kept.probability, prob, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(kept.window, window, cv::NORM_INF), 0.0);
  EXPECT_NE(kept.probability.data, seg.result().probability.data);
  EXPECT_GT((kept.mean - seg.result().mean).norm(), 10.0);
  // The caller-owned overload leaves the segmenter's own result alone, and later calls leave it alone.
  const cv::Mat own = seg.result().probability.clone();
  sm::Segmentation mine;
  seg.segment(f1.image, cv::Mat(), cv::Mat(), std::nullopt, mine);
  EXPECT_EQ(cv::norm(seg.result().probability, own, cv::NORM_INF), 0.0);
  const cv::Mat mine_prob = mine.probability.clone();
  (void)seg.segment(f2.image);
  EXPECT_EQ(cv::norm(mine.probability, mine_prob, cv::NORM_INF), 0.0);
  // Copies of the segmenter are independent.
  sm::SnapshotSegmenter copy = seg;
  (void)copy.segment(f1.image);
  EXPECT_NE(copy.background_ratio().data, seg.background_ratio().data);
  EXPECT_GT(cv::norm(copy.result().probability, seg.result().probability, cv::NORM_INF), 0.5);
}

TEST(SnapshotSegmenter, BadInput) {
  const SyntheticScene scene({40, 30}, 2);
  const sm::BackgroundModel model = sm::test::learn(scene, 3);
  sm::BackgroundModel unfrozen;
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(unfrozen, sm::test::skin_model()), "SnapshotSegmenter", "background", "unfrozen");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::ColorGmm()), "SnapshotSegmenter", "hand", "empty");
  using P = sm::SnapshotSegmenter::Params;
  const auto with = [](auto edit) {
    P p;
    edit(p);
    return p;
  };
  const char* v = "SnapshotSegmenter::Params::validate";
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.initial_weights.object = 0; })), v,
                    "initial_weights.object");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.initial_weights.background = 0.9; })), v,
                    "initial_weights", "sum to 1");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.outlier_density = 0; })), v, "outlier_density");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.hand_border = 1; })), v, "hand_border");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.hand_border_sigma = 0; })), v,
                    "hand_border_sigma");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.outline_radius = 1; })), v, "outline_radius");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.outline_radius = 17; })), v, "outline_radius");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.outline_tolerance = -0.1; })), v,
                    "outline_tolerance");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.outline_tolerance = std::nan(""); })), v,
                    "outline_tolerance");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.initial_extent = std::nan(""); })), v,
                    "initial_extent");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.track_inflation = 0.5; })), v, "track_inflation");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.max_iterations = 0; })), v, "max_iterations");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.em_subsample = 0; })), v, "em_subsample");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.em_subsample = 5; })), v, "em_subsample");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.tolerance = 0; })), v, "tolerance");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.min_object_mass = -1; })), v, "min_object_mass");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.min_extent = 0; })), v, "min_extent");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.ellipse_scale = 20; })), v, "ellipse_scale");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.window_size = {4, 128}; })), v, "window_size");
  SM_EXPECT_INVALID(sm::SnapshotSegmenter(model, sm::test::skin_model(), with([](P& p) { p.window_size = {128, 5000}; })), v, "window_size");

  sm::SnapshotSegmenter seg(model, sm::test::skin_model());
  const char* fn = "SnapshotSegmenter::segment";
  const cv::Mat frame = scene.background;
  SM_EXPECT_INVALID(seg.segment(cv::Mat()), fn, "frame");
  SM_EXPECT_INVALID(seg.segment(cv::Mat(30, 40, CV_8UC1)), fn, "frame", "CV_8UC3");
  SM_EXPECT_INVALID(seg.segment(cv::Mat(31, 40, CV_8UC3)), fn, "frame", "40x30");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(30, 40, CV_32F)), fn, "disparity", "without disparity");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(30, 40, CV_8UC3)), fn, "excluded", "CV_8UC1");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(30, 41, CV_8UC1)), fn, "excluded");
  const auto prior = [](double x, double c00, double c01, double c10) {
    sm::ObjectPrior p;
    p.mean = Eigen::Vector2d(x, 10);
    p.covariance << c00, c01, c10, 100;
    return std::optional<sm::ObjectPrior>(p);
  };
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(std::nan(""), 100, 0, 0)), fn, "prior.mean", "finite");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(1e7, 100, 0, 0)), fn, "prior.mean", "1e6");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(5, std::nan(""), 0, 0)), fn, "prior.covariance");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(5, 100, 1, 2)), fn, "prior.covariance", "symmetric");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(5, -100, 0, 0)), fn, "prior.covariance", "eigenvalues");
  SM_EXPECT_INVALID(seg.segment(frame, cv::Mat(), cv::Mat(), prior(5, 1e13, 0, 0)), fn, "prior.covariance", "eigenvalues");
  for (const auto path : {sm::detail::SegmentationSimd::avx2, sm::detail::SegmentationSimd::avx512}) {
    if (!sm::detail::segmentation_simd_available(path)) SM_EXPECT_INVALID(seg.set_simd(path), "SnapshotSegmenter::set_simd", "path");
  }
  // With disparity: a model learned with it takes CV_32F of the frame's size only.
  const sm::BackgroundModel with_d = sm::test::learn(scene, 3, {}, cv::Mat(30, 40, CV_32F, cv::Scalar(10)));
  sm::SnapshotSegmenter seg_d(with_d, sm::test::skin_model());
  SM_EXPECT_INVALID(seg_d.segment(frame, cv::Mat(30, 40, CV_64F)), fn, "disparity", "CV_32FC1");
  SM_EXPECT_INVALID(seg_d.segment(frame, cv::Mat(29, 40, CV_32F)), fn, "disparity");
  sm::Segmentation s;
  cv::Mat bad_at;
  s.covariance = Eigen::Matrix2d::Zero();
  SM_EXPECT_INVALID(seg.responsibilities(s, bad_at), "SnapshotSegmenter::responsibilities", "at");
}
