// SnapshotSegmenter::Params::refine_outline (beyond the paper): the mixed pixels of a blurred
// object's outline that lie nearer the background are given back to it. Checked against a
// naive reference of the documented test (5 × 5 interior, window means, α and ρ in double on
// smooth_bgr's whole image), and against the ground-truth outline of a painted object.
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace sm = sensorimotor;

namespace {

// A textured object painted on the synthetic background, blurred as by optics (σ 0.6 px)
// before the camera noise: its outline mixes object and background colours.
struct BlurredObject {
  sm::test::SyntheticScene scene{{128, 96}, 21};
  sm::BackgroundModel model = sm::test::learn(scene, 8);
  cv::Mat frame, mask;

  explicit BlurredObject(double angle_deg = 20.0) {
    cv::Mat f = scene.background.clone();
    sm::test::paint_object(f, mask, {62.0, 50.0}, 30, 19, angle_deg);
    cv::GaussianBlur(f, f, cv::Size(0, 0), 0.6);
    frame = scene.noisy(f, 2.0, 77);
  }
};

sm::SnapshotSegmenter::Params params(bool refine) {
  sm::SnapshotSegmenter::Params p;
  p.track = false;
  p.refine_outline = refine;
  return p;
}

int count(const cv::Mat& m) { return cv::countNonZero(m); }

}  // namespace

TEST(SnapshotSegmenterOutline, RefutesExactlyThePixelsOfTheReferenceTest) {
  const BlurredObject o;
  sm::SnapshotSegmenter off(o.model, sm::test::skin_model(), params(false));
  sm::SnapshotSegmenter on(o.model, sm::test::skin_model(), params(true));
  const sm::Segmentation a = off.segment(o.frame);
  const sm::Segmentation b = on.segment(o.frame);
  // The EM is the same; only the probability image, the mass and the fill change.
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.covariance, b.covariance);
  EXPECT_EQ(a.iterations, b.iterations);

  const sm::SnapshotSegmenter::Params& p = on.params();
  cv::Mat smooth;
  sm::smooth_bgr(o.frame, o.model.params().smoothing_sigma, smooth);
  const cv::Mat& bg = o.model.mean();
  const int w = o.frame.cols, h = o.frame.rows;
  const auto in_label = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && a.probability.at<float>(y, x) > 0.5f; };
  const auto interior = [&](int x, int y) {
    for (int k = -2; k <= 2; ++k) {
      for (int j = -2; j <= 2; ++j) {
        if (!in_label(x + j, y + k)) return false;
      }
    }
    return true;
  };
  int refuted = 0, kept_ring = 0, borderline = 0;
  double removed = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float pa = a.probability.at<float>(y, x), pb = b.probability.at<float>(y, x);
      if (!in_label(x, y) || interior(x, y)) {
        EXPECT_EQ(pb, pa) << x << "," << y;
        continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (int yy = y - p.outline_radius; yy <= y + p.outline_radius; ++yy) {
        for (int xx = x - p.outline_radius; xx <= x + p.outline_radius; ++xx) {
          if (xx < 0 || yy < 0 || xx >= w || yy >= h || !interior(xx, yy)) continue;
          const cv::Vec3b c = o.frame.at<cv::Vec3b>(yy, xx);
          sum += Eigen::Vector3d(c[0], c[1], c[2]);
          ++n;
        }
      }
      bool expect_refuted = false;
      if (n > 0) {
        const cv::Vec3f m = bg.at<cv::Vec3f>(y, x), s = smooth.at<cv::Vec3f>(y, x);
        const Eigen::Vector3d B(m[0], m[1], m[2]), I(s[0], s[1], s[2]);
        const Eigen::Vector3d d = sum / n - B, e = I - B;
        const double dd = d.squaredNorm();
        if (dd >= 100.0) {
          const double alpha = e.dot(d) / dd, rho2 = (e - alpha * d).squaredNorm();
          const double bound = p.outline_tolerance * p.outline_tolerance * dd + 100.0;
          expect_refuted = alpha < 0.5 && rho2 <= bound;
          // smooth_bgr's vectorised sums and the segmenter's scalar ones differ in the last bits.
          if (std::abs(alpha - 0.5) < 1e-4 || std::abs(rho2 - bound) < 1e-4 * bound) {
            ++borderline;
            continue;
          }
        }
      }
      if (expect_refuted) {
        EXPECT_EQ(pb, 0.0f) << x << "," << y;
        ++refuted;
        removed += pa;
      } else {
        EXPECT_EQ(pb, pa) << x << "," << y;
        ++kept_ring;
      }
    }
  }
  EXPECT_LE(borderline, 2);
  // The test has work to do on both sides: a blurred outline of ~150 px.
  EXPECT_GT(refuted, 60);
  EXPECT_GT(kept_ring, 30);
  EXPECT_NEAR(b.object_mass, a.object_mass - removed, 1e-3 * a.object_mass);
  EXPECT_NEAR(b.object_mass, cv::sum(b.probability)[0], 1e-3 * b.object_mass);
  EXPECT_LE(b.fill, a.fill);
}

TEST(SnapshotSegmenterOutline, BringsTheLabelToTheTrueOutline) {
  for (const double angle : {20.0, 65.0, -40.0}) {
    const BlurredObject o(angle);
    sm::SnapshotSegmenter off(o.model, sm::test::skin_model(), params(false));
    sm::SnapshotSegmenter on(o.model, sm::test::skin_model(), params(true));
    const cv::Mat la = off.segment(o.frame).probability > 0.5f;
    const cv::Mat lb = on.segment(o.frame).probability > 0.5f;
    // Pixels outside the painted object (their centres outside it) but labelled object:
    // the ring the blur adds. Pixels of the object lost: the stripes and dots at its edge stay.
    const int fp_off = count(la & ~o.mask), fp_on = count(lb & ~o.mask);
    const int fn_off = count(~la & o.mask), fn_on = count(~lb & o.mask);
    const double iou_off = sm::test::iou(la, o.mask), iou_on = sm::test::iou(lb, o.mask);
    EXPECT_GT(fp_off, 60) << angle;  // the ring is there without the test
    EXPECT_LE(fp_on, fp_off / 3) << angle;
    EXPECT_LE(fn_on, fn_off + fp_off / 6) << angle;
    EXPECT_GT(iou_on, iou_off + 0.02) << angle;
    EXPECT_GT(iou_on, 0.95) << angle;
  }
}

TEST(SnapshotSegmenterOutline, LeavesAFrameWithoutObjectAndAnEmptyLabelAlone) {
  const sm::test::SyntheticScene scene({64, 48}, 4);
  const sm::BackgroundModel model = sm::test::learn(scene, 6);
  sm::SnapshotSegmenter on(model, sm::test::skin_model(), params(true));
  sm::SnapshotSegmenter off(model, sm::test::skin_model(), params(false));
  const cv::Mat still = scene.noisy(scene.background, 2.0, 5);
  const sm::Segmentation a = off.segment(still), b = on.segment(still);
  EXPECT_EQ(count(a.probability > 0.5f), 0);
  EXPECT_EQ(cv::norm(a.probability, b.probability, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.object_mass, b.object_mass);
  // An object reaching the image's border: pixels beyond it count as outside the label.
  cv::Mat f = scene.background.clone(), mask;
  sm::test::paint_object(f, mask, {4.0, 24.0}, 18, 12, 0.0);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 0.6);
  const cv::Mat frame = scene.noisy(f, 2.0, 6);
  const sm::Segmentation c = on.segment(frame);
  EXPECT_GE(cv::countNonZero(c.probability > 0.5f), 1);
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(c.probability, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
}
