#pragma once
// Scenes for the segmentation tests: small synthetic frames with known parts, testbed views
// with the object placed at the image centre, and independent (double, per-pixel) references
// of the ratios ℓ_b, ℓ_h of SnapshotSegmenter.

#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>
#include <sensorimotor/testbed/texture.hpp>
#include <sensorimotor_test.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace sensorimotor::test {

// Gaussian draws from mt19937_64 (Box–Muller of our own: same numbers on every library).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (have_) {
      have_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * (1.0 / 9007199254740993.0);
    const double u2 = static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(6.283185307179586 * u2);
    have_ = true;
    return r * std::cos(6.283185307179586 * u2);
  }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool have_ = false;
};

// The segmentation's SIMD paths this CPU has (baseline always).
inline std::vector<detail::SegmentationSimd> simd_paths() {
  std::vector<detail::SegmentationSimd> out;
  for (auto p : {detail::SegmentationSimd::baseline, detail::SegmentationSimd::avx2, detail::SegmentationSimd::avx512}) {
    if (detail::segmentation_simd_available(p)) out.push_back(p);
  }
  return out;
}

// A textured still background and noisy frames of it.
struct SyntheticScene {
  cv::Size size{96, 72};
  cv::Mat background;  // CV_8UC3
  explicit SyntheticScene(cv::Size s = {96, 72}, std::uint64_t seed = 3) : size(s) {
    background = testbed::textured_background(size, seed, 6.0);
  }
  // The background with per-pixel Gaussian noise of `sigma` grey levels.
  cv::Mat noisy(const cv::Mat& image, double sigma, std::uint64_t seed) const {
    cv::Mat noise(image.size(), CV_32FC3), f;
    cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    image.convertTo(f, CV_32FC3);
    f += noise;
    cv::Mat out;
    f.convertTo(out, CV_8UC3);
    return out;
  }
};

// A learned model of `scene`'s background from `frames` noisy frames.
inline BackgroundModel learn(const SyntheticScene& scene, int frames, const BackgroundModel::Params& p = {},
                             const cv::Mat& disparity = cv::Mat()) {
  BackgroundModel model(p);
  for (int k = 0; k < frames; ++k) model.add(scene.noisy(scene.background, 2.0, 100 + k), disparity);
  model.freeze();
  return model;
}

// A skin-coloured hand model (two components).
inline ColorGmm skin_model() {
  ColorGmm::Component a, b;
  a.weight = 0.6;
  a.mean = Eigen::Vector3d(120, 152, 212);
  a.covariance << 40, 10, 5, 10, 50, 8, 5, 8, 60;
  b.weight = 0.4;
  b.mean = Eigen::Vector3d(90, 115, 165);
  b.covariance << 30, 4, 2, 4, 35, 3, 2, 3, 45;
  return ColorGmm({a, b});
}

// Paints a textured, filled ellipse (the "object") of axes (a, b) px at `centre`, angle deg,
// into `frame`, with a texture of its own (stripes in the ellipse's own axes), and the mask.
inline void paint_object(cv::Mat& frame, cv::Mat& mask, cv::Point2d centre, double a, double b, double angle_deg) {
  mask = cv::Mat::zeros(frame.size(), CV_8UC1);
  const double c = std::cos(angle_deg * 3.14159265358979323846 / 180.0), s = std::sin(angle_deg * 3.14159265358979323846 / 180.0);
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const double dx = x - centre.x, dy = y - centre.y;
      const double u = (c * dx + s * dy) / a, v = (-s * dx + c * dy) / b;  // ellipse coordinates in [−1, 1]
      if (u * u + v * v > 1.0) continue;
      mask.at<std::uint8_t>(y, x) = 255;
      const bool stripe = std::fmod(u * 4.0 + 8.0, 1.0) < 0.5;
      const bool dot = v > 0.3;
      frame.at<cv::Vec3b>(y, x) = stripe ? cv::Vec3b(40, 40, 200) : (dot ? cv::Vec3b(200, 200, 60) : cv::Vec3b(30, 180, 40));
    }
  }
}

// Paints a skin-coloured disk (the "hand") and returns its mask.
inline cv::Mat paint_hand(cv::Mat& frame, cv::Point centre, int radius) {
  cv::Mat mask = cv::Mat::zeros(frame.size(), CV_8UC1);
  cv::circle(mask, centre, radius, cv::Scalar(255), cv::FILLED);
  frame.setTo(cv::Scalar(120, 152, 212), mask);
  return mask;
}

inline double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

// The reference ratios of SnapshotSegmenter in double, pixel by pixel, from the model's own
// reference evaluation (BackgroundModel::log_likelihood, ColorGmm components) of the frame
// smoothed by smooth_bgr (itself checked against cv::sepFilter2D).
struct ReferenceRatios {
  cv::Mat background, hand;  // CV_64F; −1 in background at excluded pixels
};

inline double clamp_log(double v) { return std::clamp(v, -60.0, 60.0); }

inline ReferenceRatios reference_ratios(const SnapshotSegmenter& seg, const cv::Mat& frame, const cv::Mat& disparity,
                                        const cv::Mat& excluded) {
  const BackgroundModel& bg = seg.background();
  const ColorGmm& hand = seg.hand();
  const SnapshotSegmenter::Params& p = seg.params();
  cv::Mat smooth;
  smooth_bgr(frame, bg.params().smoothing_sigma, smooth);
  ReferenceRatios out;
  out.background.create(frame.size(), CV_64F);
  out.hand.create(frame.size(), CV_64F);
  const double log_volume = std::log(256.0 * 256.0 * 256.0);
  const double pi = 3.14159265358979323846;
  Eigen::Vector3d h_mean = Eigen::Vector3d::Zero();
  for (const ColorGmm::Component& c : hand.components()) h_mean += c.weight * c.mean;
  const double sm2 = p.hand_border_sigma * p.hand_border_sigma;
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const cv::Vec3f s = smooth.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d I(s[0], s[1], s[2]);
      const double d = disparity.empty() ? -1.0 : disparity.at<float>(y, x);
      double lb = std::exp(clamp_log(log_volume + bg.log_likelihood(x, y, cv::Vec3d(s[0], s[1], s[2]), d) +
                                     (bg.has_disparity() && d > 0.0 && d <= BackgroundModel::max_disparity &&
                                              std::isfinite(bg.disparity_mean().at<float>(y, x))
                                          ? std::log(bg.params().disparity_range)
                                          : 0.0)));
      if (!excluded.empty() && excluded.at<std::uint8_t>(y, x) != 0) lb = -1.0;
      out.background.at<double>(y, x) = lb;
      double lh = 0.0;
      for (const ColorGmm::Component& c : hand.components()) {
        const Eigen::Vector3d e = I - c.mean;
        const double log_n = -1.5 * std::log(2.0 * pi) - 0.5 * std::log(c.covariance.determinant()) -
                             0.5 * e.dot(c.covariance.inverse() * e);
        lh += std::exp(clamp_log(log_volume + std::log1p(-p.hand_border) + std::log(c.weight) + log_n));
      }
      if (p.hand_border > 0.0) {
        const float* m = bg.mean().ptr<float>(y) + 3 * x;
        const Eigen::Vector3d mean(m[0], m[1], m[2]);
        const Eigen::Vector3d seg_dir = h_mean - mean, dd = I - mean;
        const double ss = std::max(seg_dir.squaredNorm(), sm2);
        const double alpha = std::clamp(dd.dot(seg_dir) / ss, 0.0, 1.0);
        const double r2 = (dd - alpha * seg_dir).squaredNorm();
        const double arg = std::max(-r2 / (2.0 * sm2), -60.0);
        if (arg > -60.0) lh += p.hand_border * std::exp(log_volume) / (2.0 * pi * sm2) / std::sqrt(ss) * std::exp(arg);
      }
      out.hand.at<double>(y, x) = lh;
    }
  }
  return out;
}

// A testbed scene ready to segment: the background learned from `frames` frames (with and
// without disparity), the hand model fitted on the smoothed hand pixels of a training view.
struct TestbedScene {
  testbed::DeterministicClock clock;
  testbed::ObjectWorld world;
  BackgroundModel colour, with_disparity;
  ColorGmm hand;

  TestbedScene(testbed::HeldObject object, std::uint64_t seed, cv::Size size = {320, 240}, int frames = 20)
      : world(clock, [&] {
          testbed::ObjectWorld::Params p;
          p.object = object;
          p.seed = seed;
          p.size = size;
          return p;
        }()) {
    world.set_robot_visible(false);
    robot::Frame f;
    for (int k = 0; k < frames; ++k) {
      clock.advance(1.0 / 30);
      world.camera().grab_into(f);
      colour.add(f.image);
      with_disparity.add(f.image, world.last_view().disparity);
    }
    colour.freeze();
    with_disparity.freeze();
    world.set_robot_visible(true);
    hand = testbed::fit_hand_model(world, colour.params().smoothing_sigma);
  }
};

// Writes `text` to the file `path`, expects `load(path)` to throw InvalidArgument naming
// `function` and `needle`, and removes the file.
template <class Load>
void expect_load_rejected(const std::string& path, const std::string& text, Load load, const char* function, const char* needle) {
  std::ofstream(path) << text;
  SM_EXPECT_INVALID((void)load(path), function, needle);
  std::remove(path.c_str());
}

}  // namespace sensorimotor::test
