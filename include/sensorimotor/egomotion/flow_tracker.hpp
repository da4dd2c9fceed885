#pragma once
/// \file
/// Sparse Lucas–Kanade image flow inside the mirror's ring, forward–backward checked (003 §2).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/egomotion/spherical_flow.hpp>
#include <sensorimotor/egomotion/unified_camera.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace sensorimotor::egomotion {

/// Pyramidal Lucas–Kanade flow (cv::calcOpticalFlowPyrLK, as the paper's Lucas & Kanade 1981)
/// between two grey frames, on a grid or on good features inside the camera's valid ring.
///
/// Each point is tracked prev → next and back next → prev; it is kept when both succeed, the
/// round trip returns within fb_threshold px of the start, and the end lies in the ring and
/// the image. The pyramids of both frames are built once (cv::buildOpticalFlowPyramid) and
/// serve both directions. Output: ImageFlow with the start points and the flows, px/frame.
/// The tracker's own buffers (grid, pyramids, status, output) are reused from call to call;
/// OpenCV's LK still allocates its per-level derivative buffers inside each call.
class FlowTracker {
 public:
  struct Params {
    int grid_step = 8;            ///< px between grid points (when good_features is false)
    bool good_features = false;   ///< track cv::goodFeaturesToTrack corners instead of a grid
    int max_features = 1000;      ///< corners at most
    double quality_level = 0.01;  ///< goodFeaturesToTrack's quality level
    double min_distance = 6.0;    ///< px between corners
    int window = 21;              ///< LK window side, px (odd)
    int levels = 3;               ///< pyramid levels above the image
    int max_count = 30;           ///< LK iterations per level
    double epsilon = 0.01;        ///< LK stopping step, px
    double fb_threshold = 0.5;    ///< forward–backward round-trip error allowed, px
    double min_eigen = 1e-4;      ///< LK's minimum eigenvalue threshold
    /// \throws InvalidArgument when a value is out of range (grid_step in [1, 1024], odd
    ///         window in [5, 101], levels in [0, 8], positive counts and thresholds).
    void validate() const;
  };

  explicit FlowTracker(const UnifiedCamera& camera) : FlowTracker(camera, Params{}) {}
  FlowTracker(const UnifiedCamera& camera, const Params& params) : camera_(camera), p_(params) { p_.validate(); }

  [[nodiscard]] const Params& params() const { return p_; }
  [[nodiscard]] const UnifiedCamera& camera() const { return camera_; }

  /// Flow from `prev` to `next` (CV_8UC1, equal sizes, at least window + 2 px a side and at
  /// most 16384). The result is valid until the next call.
  /// \throws InvalidArgument on an empty, non-CV_8UC1, too small or mismatched image.
  const ImageFlow& track(const cv::Mat& prev, const cv::Mat& next) {
    track(prev, next, result_);
    return result_;
  }
  /// The same into a caller-owned result.
  void track(const cv::Mat& prev, const cv::Mat& next, ImageFlow& out);

 private:
  void seed_points(const cv::Mat& prev);

  UnifiedCamera camera_;
  Params p_;
  ImageFlow result_;
  cv::Size grid_size_;
  std::vector<cv::Point2f> grid_, start_, forward_, backward_;
  std::vector<unsigned char> status_forward_, status_backward_;
  std::vector<float> error_;
  std::vector<cv::Mat> pyramid_prev_, pyramid_next_;
  cv::Mat mask_;
};

/// One-shot convenience: FlowTracker(camera, params).track(prev, next) as a new ImageFlow.
/// \throws InvalidArgument as FlowTracker.
[[nodiscard]] inline ImageFlow track_flow(const cv::Mat& prev, const cv::Mat& next, const UnifiedCamera& camera,
                                          const FlowTracker::Params& params = {}) {
  FlowTracker tracker(camera, params);
  ImageFlow out;
  tracker.track(prev, next, out);
  return out;
}

// ---- implementation ----

inline void FlowTracker::Params::validate() const {
  constexpr const char* fn = "FlowTracker::Params::validate";
  check::in_range(grid_step, 1, 1024, fn, "grid_step");
  check::in_range(max_features, 1, 1000000, fn, "max_features");
  check::positive(quality_level, fn, "quality_level");
  check::in_range(quality_level, 0.0, 1.0, fn, "quality_level");
  check::non_negative(min_distance, fn, "min_distance");
  check::in_range(window, 5, 101, fn, "window");
  if (window % 2 == 0) check::fail(fn, "window", "must be odd", std::to_string(window));
  check::in_range(levels, 0, 8, fn, "levels");
  check::in_range(max_count, 1, 10000, fn, "max_count");
  check::positive(epsilon, fn, "epsilon");
  check::positive(fb_threshold, fn, "fb_threshold");
  check::positive(min_eigen, fn, "min_eigen");
}

inline void FlowTracker::seed_points(const cv::Mat& prev) {
  if (p_.good_features) {
    if (mask_.size() != prev.size()) mask_ = camera_.ring_mask(prev.size());
    cv::goodFeaturesToTrack(prev, start_, p_.max_features, p_.quality_level, p_.min_distance, mask_);
    return;
  }
  if (grid_size_ != prev.size()) {
    grid_.clear();
    const int half = p_.grid_step / 2;
    for (int v = half; v < prev.rows; v += p_.grid_step) {
      for (int u = half; u < prev.cols; u += p_.grid_step) {
        if (camera_.in_ring(u, v)) grid_.emplace_back(static_cast<float>(u), static_cast<float>(v));
      }
    }
    grid_size_ = prev.size();
  }
  start_ = grid_;
}

inline void FlowTracker::track(const cv::Mat& prev, const cv::Mat& next, ImageFlow& out) {
  constexpr const char* fn = "FlowTracker::track";
  check::image_type(prev, CV_8UC1, fn, "prev");
  check::image_type(next, CV_8UC1, fn, "next");
  const int min_side = p_.window + 2;
  if (prev.cols < min_side || prev.rows < min_side || prev.cols > 16384 || prev.rows > 16384) {
    check::fail(fn, "prev", "must be between " + std::to_string(min_side) + " and 16384 px a side", check::to_text(prev.size()));
  }
  check::image_size(next, prev.size(), fn, "next");
  out.clear();
  seed_points(prev);
  if (start_.empty()) return;
  const cv::Size window(p_.window, p_.window);
  const int levels_prev = cv::buildOpticalFlowPyramid(prev, pyramid_prev_, window, p_.levels);
  const int levels_next = cv::buildOpticalFlowPyramid(next, pyramid_next_, window, p_.levels);
  const int levels = std::min(levels_prev, levels_next);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, p_.max_count, p_.epsilon);
  cv::calcOpticalFlowPyrLK(pyramid_prev_, pyramid_next_, start_, forward_, status_forward_, error_, window, levels,
                           criteria, 0, p_.min_eigen);
  backward_ = start_;
  cv::calcOpticalFlowPyrLK(pyramid_next_, pyramid_prev_, forward_, backward_, status_backward_, error_, window, levels,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW, p_.min_eigen);
  const double fb2 = p_.fb_threshold * p_.fb_threshold;
  for (std::size_t i = 0; i < start_.size(); ++i) {
    if (!status_forward_[i] || !status_backward_[i]) continue;
    const cv::Point2f& a = start_[i];
    const cv::Point2f& b = forward_[i];
    const cv::Point2f d = backward_[i] - a;
    if (!(static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y <= fb2)) continue;
    if (!(b.x >= 0.0f && b.y >= 0.0f && b.x <= static_cast<float>(prev.cols - 1) && b.y <= static_cast<float>(prev.rows - 1))) continue;
    if (!camera_.in_ring(b.x, b.y) || !camera_.in_ring(a.x, a.y)) continue;
    out.points.push_back(a);
    out.flows.push_back(b - a);
  }
}

}  // namespace sensorimotor::egomotion
