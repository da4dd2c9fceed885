// segmentation: SnapshotSegmenter::segment (001 eq. 12–22: smoothing, the background and hand
// ratios once per frame, EM to convergence over the whole frame, ellipse and 128×128 window)
// on testbed frames of the arm rotating a held cup, tracking from frame to frame as at video
// rate (the iterations per frame are reported), against cv::BackgroundSubtractorMOG2::apply
// on the same frames (default parameters, trained on the same 20 background frames, then
// learningRate 0: a frozen background, as ours), and a memcpy of the bytes segment() must
// read (the frame and the background model's 10 float planes) as the floor.
#include "bench_common.hpp"
#include "object_scene.hpp"

#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace sensorimotor::bench {
namespace {

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

void run_ours(benchmark::State& state, cv::Size size) {
  const Scene& s = scene(size);
  BackgroundModel model;
  for (const cv::Mat& f : s.background) model.add(f);
  model.freeze();
  SnapshotSegmenter seg(model, s.hand);
  const Segmentation& first = seg.segment(s.frames[0], cv::Mat(), s.excluded[0]);
  if (!check(state, first.found && iou(first.probability > 0.5f, s.truth[0]) > 0.85,
             "segment(): object IoU <= 0.85 on the first frame")) {
    return;
  }
  std::size_t k = 1;
  long long iterations = 0, calls = 0;
  for (auto _ : state) {
    const Segmentation& r = seg.segment(s.frames[k % s.frames.size()], cv::Mat(), s.excluded[k % s.frames.size()]);
    benchmark::DoNotOptimize(&r);
    iterations += r.iterations;
    ++calls;
    ++k;
  }
  // A label, not a user counter: Google Benchmark's CSV reporter aborts when a counter is not in
  // every run (ctest bench.formats).
  char label[48];
  std::snprintf(label, sizeof label, "em_iterations=%.2f", static_cast<double>(iterations) / static_cast<double>(std::max(1LL, calls)));
  state.SetLabel(label);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void run_peer(benchmark::State& state, cv::Size size) {
  const Scene& s = scene(size);
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat foreground;
  for (const cv::Mat& f : s.background) mog2->apply(f, foreground);
  mog2->apply(s.frames[0], foreground, 0.0);
  if (!check(state, cv::countNonZero(foreground & s.truth[0]) > 0.5 * cv::countNonZero(s.truth[0]),
             "MOG2: less than half the object in its foreground")) {
    return;
  }
  std::size_t k = 1;
  for (auto _ : state) {
    mog2->apply(s.frames[k % s.frames.size()], foreground, 0.0);
    benchmark::DoNotOptimize(foreground.data);
    ++k;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// segment() must read the frame (3 bytes a pixel) and the model's 10 float planes.
void run_floor(benchmark::State& state, cv::Size size) {
  memcpy_floor(state, static_cast<std::size_t>(size.area()) * (3 + 10 * sizeof(float)));
}

const bool registered = [] {
  for (const ImageSize& s : image_sizes()) {
    if (s.size.width > 640) continue;
    const cv::Size size = s.size;
    add(std::string("BM_SnapshotSegment/") + s.name, [size](benchmark::State& state) { run_ours(state, size); });
    // Peer: BackgroundSubtractorMOG2::apply with a frozen background, OpenCV's per-pixel figure/ground model.
    add(std::string("BM_SnapshotSegment_Peer/") + s.name, [size](benchmark::State& state) { run_peer(state, size); });
    add(std::string("BM_SnapshotSegment_Floor/") + s.name, [size](benchmark::State& state) { run_floor(state, size); });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
