// segmentation: SnapshotSegmenter::segment (001 eq. 12–22: smoothing, the background and hand
// ratios once per frame, EM to convergence over the whole frame, ellipse and 128×128 window)
// on testbed frames of the arm rotating a held cup, tracking from frame to frame as at video
// rate (the iterations per frame are reported), against cv::BackgroundSubtractorMOG2::apply
// on the same frames (default parameters, trained on the same 20 background frames, then
// learningRate 0: a frozen background, as ours), and a memcpy of the bytes segment() must
// read (the frame and the background model's 10 float planes) as the floor.
#include "bench_common.hpp"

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

constexpr int kBackgroundFrames = 20;
constexpr int kFrames = 8;

// Background frames, then frames of the cup brought to the centre and rotated in depth (the
// servo's depth rotation at 0.3 rad/s, one frame every 1/15 s), with their exclusion masks and
// ground truth.
struct Scene {
  std::vector<cv::Mat> background, frames, excluded, truth;
  ColorGmm hand;

  explicit Scene(cv::Size size) {
    testbed::DeterministicClock clock;
    testbed::ObjectWorld::Params p;
    p.size = size;
    p.object = testbed::HeldObject::cup;
    testbed::ObjectWorld world(clock, p);
    world.set_robot_visible(false);
    robot::Frame f;
    for (int k = 0; k < kBackgroundFrames; ++k) {
      clock.advance(1.0 / 30);
      world.camera().grab_into(f);
      background.push_back(f.image.clone());
    }
    const testbed::Arm7& arm = world.kinematics();
    Eigen::VectorXd q = arm.home();
    const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
    servo::ViewController::Params cp;
    cp.depth_law = servo::DepthLaw::distance;
    cp.joint_limit_gain = 0.3;
    servo::ViewController controller(cp, lo, hi);
    servo::ViewGoal goal;
    goal.uv = world.pinhole().principal_point();
    goal.depth = 0.22;
    const double dt = 0.01;
    for (int step = 0; step < 600 + kFrames * 7; ++step) {
      if (step >= 600) goal.s_u = 0.3;
      const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
      servo::ViewObservation o;
      o.A = world.pinhole().calibration();
      o.p = arm.position(q);
      o.uv = *world.pinhole().project(o.p);
      q = (q + dt * Eigen::VectorXd(controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q).dq)).cwiseMax(lo).cwiseMin(hi);
      if (step >= 600 && (step - 600) % 7 == 0) {
        testbed::ObjectView v;
        world.render(q, 1.0 + step * dt, 100 + static_cast<std::uint64_t>(step), true, v);
        frames.push_back(v.image);
        truth.push_back(v.object_mask);
        cv::Mat e;
        world.arm_exclusion(q, 4.0, e);
        excluded.push_back(e);
        if (hand.empty()) {
          cv::Mat smooth;
          smooth_bgr(v.image, BackgroundModel::Params{}.smoothing_sigma, smooth);
          hand = ColorGmm::fit(smooth, v.hand_mask);
        }
      }
    }
  }
};

const Scene& scene(cv::Size size) {
  static std::vector<std::pair<cv::Size, std::unique_ptr<Scene>>> cache;  // benchmark set-up only
  for (const auto& [s, sc] : cache) {
    if (s == size) return *sc;
  }
  cache.emplace_back(size, std::make_unique<Scene>(size));
  return *cache.back().second;
}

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
