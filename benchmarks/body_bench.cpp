// body: one BodyDefinition::observe() per frame at 320×240 (saliency, per-region
// correlation, and the log-polar cut and memory record when a sample stores) on 4 recorded
// seconds of the testbed arm moving, against the OpenCV path a user would write for the same
// per-frame vision (cvtColor + absdiff + moments every frame, warpPolar around the centre of
// mass on the frames where ours stores).
#include "bench_common.hpp"

#include <sensorimotor/body.hpp>
#include <sensorimotor/testbed.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace sensorimotor::bench {
namespace {

struct Recording {
  std::vector<cv::Mat> frames, truth;
  std::vector<Eigen::VectorXd> head, arm;
};

// 4 s at 30 Hz of the shoulder moving back and forth in view, head still.
Recording record() {
  testbed::DeterministicClock clock;
  testbed::ArmWorld world(clock, testbed::ArmWorld::Params{});
  Recording r;
  for (int i = 1; i <= 120; ++i) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(3);
    dq[0] = (i / 15) % 2 == 0 ? 0.9 : -0.9;
    world.arm().command_velocities(dq);
    clock.sleep_until(i / 30.0);
    r.frames.push_back(world.camera().grab()->image.clone());
    r.truth.push_back(world.body_mask().clone());
    r.head.push_back(world.head().positions());
    r.arm.push_back(world.arm().positions());
  }
  return r;
}

BodyDefinition::Params params() {
  BodyDefinition::Params p;
  p.memory.head_joints = testbed::ArmWorld::kHeadJoints;
  p.memory.arm_joints = testbed::ArmWorld::kArmJoints;
  return p;
}

// One pass of ours over the recording: which frames stored a record, and whether every record
// is mostly arm in the ground truth.
struct Pass {
  std::vector<bool> stored;
  int records = 0, on_arm = 0;
};
Pass one_pass(const Recording& r) {
  BodyDefinition body(params());
  Pass p;
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    const BodyObservation& o = body.observe(r.frames[k], (k + 1) / 30.0, r.head[k], r.arm[k]);
    p.stored.push_back(o.stored);
    if (!o.stored) continue;
    ++p.records;
    p.on_arm += 2 * cv::countNonZero(o.blob_mask & r.truth[k]) >= cv::countNonZero(o.blob_mask);
  }
  return p;
}

const bool registered = [] {
  add("BM_BodyDefinitionStep/320x240", [](benchmark::State& state) {
    const Recording r = record();
    const Pass pass = one_pass(r);  // output check: records are stored, each mostly arm
    if (!check(state, pass.records > 0 && pass.on_arm == pass.records, "BodyDefinition stored no record, or one off the arm")) return;
    BodyDefinition body(params());
    std::size_t k = 0;
    for (auto _ : state) {
      const std::size_t i = k % r.frames.size();
      const BodyObservation& o = body.observe(r.frames[i], (k + 1) / 30.0, r.head[i], r.arm[i]);
      benchmark::DoNotOptimize(&o);
      ++k;
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(r.frames[0].total() * 3));
  });
  // The peer: the OpenCV path a user would write for the same per-frame vision — cvtColor,
  // absdiff with the previous frame and moments for the moving point every frame — and a
  // log-polar warpPolar around it on the frames where ours stored a record (ours cuts its blob
  // only then), so that both do the same work on the same frames.
  add("BM_BodyDefinitionStep_Peer/320x240", [](benchmark::State& state) {
    const Recording r = record();
    const Pass pass = one_pass(r);
    cv::Mat gray[2], diff, polar(128, 64, CV_8UC3);
    cv::cvtColor(r.frames[0], gray[0], cv::COLOR_BGR2GRAY);
    cv::cvtColor(r.frames[1], gray[1], cv::COLOR_BGR2GRAY);
    cv::absdiff(gray[1], gray[0], diff);
    if (!check(state, cv::moments(diff, false).m00 > 0, "peer: no motion between the first frames")) return;
    std::size_t k = 2;
    int current = 0;
    for (auto _ : state) {
      const cv::Mat& frame = r.frames[k % r.frames.size()];
      cv::cvtColor(frame, gray[current], cv::COLOR_BGR2GRAY);
      cv::absdiff(gray[current], gray[1 - current], diff);
      const cv::Moments m = cv::moments(diff, false);
      const cv::Point2f centre = m.m00 > 0 ? cv::Point2f(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00))
                                           : cv::Point2f(160.f, 120.f);
      if (pass.stored[k % r.frames.size()]) {
        cv::warpPolar(frame, polar, cv::Size(64, 128), centre, 64.0, cv::WARP_POLAR_LOG | cv::INTER_LINEAR);
      }
      benchmark::DoNotOptimize(polar.data);
      current = 1 - current;
      ++k;
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(r.frames[0].total() * 3));
  });
  add("BM_BodyDefinitionStep_Floor/320x240", [](benchmark::State& state) { memcpy_floor(state, 320 * 240 * 3); });

  // One kept pair of the view-shift estimator in a stream of frames (its cost on a head-moving
  // sample): two frames of the testbed 100 ms apart while the head and the arm move, against
  // cv::phaseCorrelate on the same pair (one peak, no vote: what a user would write).
  struct HeadPair {
    cv::Mat gray[2];
    Eigen::VectorXd q[2];
  };
  const auto head_pair = [] {
    testbed::DeterministicClock clock;
    testbed::ArmWorld world(clock, testbed::ArmWorld::Params{});
    Eigen::VectorXd vh(2), va = Eigen::VectorXd::Zero(3);
    vh << 0.4, 0.25;
    va[0] = 0.8;
    world.head().command_velocities(vh);
    world.arm().command_velocities(va);
    HeadPair p;
    for (int i = 0; i < 2; ++i) {
      clock.sleep_until(0.5 + 0.1 * i);
      cv::cvtColor(world.camera().grab()->image, p.gray[i], cv::COLOR_BGR2GRAY);
      p.q[i] = world.head().positions();
    }
    return p;
  };
  add("BM_ViewShiftPair/320x240", [head_pair](benchmark::State& state) {
    const HeadPair p = head_pair();
    ViewShiftEstimator est(2);
    est.observe(p.gray[0], p.q[0]);
    // Output check: the pair is kept and measures the testbed's shift (−400 Δpan, 400 Δtilt).
    const Eigen::VectorXd dq = p.q[1] - p.q[0];
    if (!check(state, est.observe(p.gray[1], p.q[1]) && std::hypot(est.last_shift().x + 400 * dq[0], est.last_shift().y - 400 * dq[1]) < 0.5,
               "ViewShiftEstimator missed the testbed's view shift")) {
      return;
    }
    // A stream of frames, each closing a pair with the one before (the frames alternate, so
    // the shift alternates sign): what observe() costs a frame while the head turns.
    int i = 0;
    for (auto _ : state) {
      benchmark::DoNotOptimize(est.observe(p.gray[i], p.q[i]));
      i = 1 - i;
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * 320 * 240);
  });
  // Peer: cv::phaseCorrelate on the same pair, OpenCV's image-shift estimator (one peak, no vote).
  add("BM_ViewShiftPair_Peer/320x240", [head_pair](benchmark::State& state) {
    const HeadPair p = head_pair();
    cv::Mat f[2], window;
    p.gray[0].convertTo(f[0], CV_32F);
    p.gray[1].convertTo(f[1], CV_32F);
    cv::createHanningWindow(window, f[0].size(), CV_32F);
    if (!check(state, std::abs(cv::phaseCorrelate(f[0], f[1], window).x) > 1.0, "peer: no shift between the frames")) return;
    int i = 0;
    for (auto _ : state) {
      p.gray[i].convertTo(f[0], CV_32F);
      p.gray[1 - i].convertTo(f[1], CV_32F);
      benchmark::DoNotOptimize(cv::phaseCorrelate(f[0], f[1], window));
      i = 1 - i;
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * 320 * 240);
  });
  add("BM_ViewShiftPair_Floor/320x240", [](benchmark::State& state) { memcpy_floor(state, 2 * 320 * 240); });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
