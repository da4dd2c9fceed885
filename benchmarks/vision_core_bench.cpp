// The 30 Hz vision core end to end: one frame through MotionSaliency::update, a
// LogPolarSegmenter::segment at the salient point (R = 120 px, 64 × 128) and the EM
// SnapshotSegmenter::segment (tracking from frame to frame), on the frames of the arm rotating
// a held cup (object_scene.hpp). Peer: the OpenCV path a user would write for the same
// outputs: cvtColor(BGR2GRAY) + absdiff + moments for the salient point, cv::warpPolar there,
// and BackgroundSubtractorMOG2::apply with a frozen background (learningRate 0) for the
// figure/ground mask. Floor: memcpy of what the core must read, the frame, the previous grey
// image and the background model's 10 float planes.
#include "bench_common.hpp"
#include "object_scene.hpp"

#include <sensorimotor/logpolar.hpp>
#include <sensorimotor/saliency.hpp>
#include <sensorimotor/segmentation.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <algorithm>
#include <string>

namespace sensorimotor::bench {
namespace {

constexpr double kRadius = 120.0;
constexpr double kDt = 1.0 / 15;  // the scene's frame interval, s

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

LogPolarSegmenter::Params polar_params() {
  LogPolarSegmenter::Params p;
  p.radius = kRadius;
  p.rho_bins = 64;
  p.theta_bins = 128;
  return p;
}

void run_ours(benchmark::State& state, cv::Size size) {
  const Scene& s = scene(size);
  BackgroundModel model;
  for (const cv::Mat& f : s.background) model.add(f);
  model.freeze();
  MotionSaliency saliency;
  LogPolarSegmenter polar(polar_params());
  SnapshotSegmenter::Params sp;
  sp.em_subsample = 2;  // the EM iterations on every other pixel of every other row
  SnapshotSegmenter snapshot(model, s.hand, sp);
  const cv::Point2d centre(size.width / 2.0, size.height / 2.0);
  // One frame of the core: the salient point (the frame centre until one is found), the blob
  // there, the snapshot.
  double t = 0.0;
  const auto step = [&](std::size_t k) {
    const cv::Mat& frame = s.frames[k % s.frames.size()];
    const SaliencyResult& r = saliency.update(frame, t);
    t += kDt;
    const cv::Point2d at = r.valid ? r.position : centre;
    const LogPolarBlob& blob = polar.segment(frame, at);
    const Segmentation& seg = snapshot.segment(frame, cv::Mat(), s.excluded[k % s.frames.size()]);
    return std::make_pair(blob.area, &seg);
  };
  (void)step(0);
  const auto [area, seg] = step(1);
  // Output check: the cup moved between the frames, the blob around the salient point is not
  // empty, and the snapshot's object matches the ground truth.
  const bool ok = saliency.result().fresh && area > 0 && seg->found && iou(seg->probability > 0.5f, s.truth[1]) > 0.85;
  if (!check(state, ok, "vision core: no motion, an empty blob or a snapshot IoU <= 0.85")) return;
  std::size_t k = 2;
  for (auto _ : state) {
    const auto out = step(k++);
    benchmark::DoNotOptimize(out.second);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void run_peer(benchmark::State& state, cv::Size size) {
  const Scene& s = scene(size);
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat foreground, gray[2], diff, polar;
  for (const cv::Mat& f : s.background) mog2->apply(f, foreground);
  const cv::Point2f centre(size.width / 2.0f, size.height / 2.0f);
  int current = 0;
  const auto step = [&](std::size_t k) {
    const cv::Mat& frame = s.frames[k % s.frames.size()];
    cv::cvtColor(frame, gray[current], cv::COLOR_BGR2GRAY);
    cv::Point2f at = centre;
    if (!gray[1 - current].empty()) {
      cv::absdiff(gray[current], gray[1 - current], diff);
      const cv::Moments m = cv::moments(diff, false);
      if (m.m00 > 0) at = cv::Point2f(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00));
    }
    current = 1 - current;
    cv::warpPolar(frame, polar, cv::Size(64, 128), at, kRadius, cv::INTER_LINEAR | cv::WARP_POLAR_LOG);
    mog2->apply(frame, foreground, 0.0);
  };
  step(0);
  step(1);
  if (!check(state, cv::countNonZero(foreground & s.truth[1]) > 0.5 * cv::countNonZero(s.truth[1]) && !polar.empty(),
             "peer: MOG2 has less than half the object in its foreground")) {
    return;
  }
  std::size_t k = 2;
  for (auto _ : state) {
    step(k++);
    benchmark::DoNotOptimize(foreground.data);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void run_floor(benchmark::State& state, cv::Size size) {
  memcpy_floor(state, static_cast<std::size_t>(size.area()) * (3 + 1 + 10 * sizeof(float)));
}

const bool registered = [] {
  for (const ImageSize& s : image_sizes()) {
    if (s.size != cv::Size(640, 480)) continue;
    const cv::Size size = s.size;
    add(std::string("BM_VisionCore/") + s.name, [size](benchmark::State& state) { run_ours(state, size); });
    // Peer: cvtColor + absdiff + moments, warpPolar at the centroid, MOG2 (frozen background).
    add(std::string("BM_VisionCore_Peer/") + s.name, [size](benchmark::State& state) { run_peer(state, size); });
    add(std::string("BM_VisionCore_Floor/") + s.name, [size](benchmark::State& state) { run_floor(state, size); });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
