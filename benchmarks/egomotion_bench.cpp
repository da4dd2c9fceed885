// egomotion: Bruss–Horn egomotion (003 eq. 5, general and planar modes) on 1000 spherical flow
// vectors of a rendered combined move (testbed OmniArena, Lucas–Kanade flow), against what a
// user would otherwise do — cv::findEssentialMat (RANSAC, 5-point) + cv::recoverPose on the
// same tracks seen through a virtual pinhole of the forward hemisphere — with the floor a
// memcpy of the 6000 doubles read; and FlowTracker::track (grid, forward–backward) on the
// 320 × 320 frames against the same two cv::calcOpticalFlowPyrLK calls (forward, then
// backward) on the images, with the floor a memcpy of both frames. Each estimator benchmark
// reports the translation-direction error (deg) of its estimate in its label, t_err_deg=…
// (a label, not a user counter: Google Benchmark's CSV output needs every run to have the
// same counters).
#include "bench_common.hpp"

#include <cstdio>

#include <sensorimotor/egomotion.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <vector>

namespace sensorimotor::bench {
namespace {

namespace ego = egomotion;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// One combined move (forward 0.1 m/s, turning 4 °/s) of the default 320 × 320 arena.
struct Flows {
  testbed::OmniArena arena;
  cv::Mat prev, next;
  ego::ImageFlow image;   // the first 1000 tracks
  ego::SphereFlow sphere;
  Flows() {
    const testbed::GroundPose start{4.0, 3.0, 0.3};
    const testbed::GroundVelocity velocity{0.1, 4.0 / kDeg};
    arena.render(start, velocity, 11, prev);
    arena.render(testbed::advance(start, velocity, 1.0), velocity, 12, next);
    ego::FlowTracker::Params p;
    p.grid_step = 7;
    ego::FlowTracker tracker(arena.camera(), p);
    image = tracker.track(prev, next);
    image.points.resize(std::min<std::size_t>(image.size(), 1000));
    image.flows.resize(image.points.size());
    ego::to_sphere(arena.camera(), image.points, image.flows, sphere);
  }
};

const Flows& flows() {
  static const Flows f;
  return f;
}

// Translation error (deg) of a planar direction against the nominal (0, 1).
double forward_error(double x, double y) { return std::abs(std::atan2(x, y)) * kDeg; }

// The peer's inputs: normalised pinhole coordinates (axis +Y, x_p = X, y_p = −Z) of the
// tracks whose both rays lie within 75° of the axis.
struct PinholeTracks {
  std::vector<cv::Point2d> a, b;
  explicit PinholeTracks(const Flows& f) {
    const double min_cos = std::cos(75.0 / kDeg);
    for (std::size_t i = 0; i < f.image.size(); ++i) {
      const Eigen::Vector2d x(f.image.points[i].x, f.image.points[i].y), d(f.image.flows[i].x, f.image.flows[i].y);
      const Eigen::Vector3d P0 = f.arena.camera().back_project(x), P1 = f.arena.camera().back_project(x + d);
      if (P0.y() < min_cos || P1.y() < min_cos) continue;
      a.emplace_back(P0.x() / P0.y(), -P0.z() / P0.y());
      b.emplace_back(P1.x() / P1.y(), -P1.z() / P1.y());
    }
  }
};

// findEssentialMat + recoverPose; returns the translation error (deg) of the chord turned
// into the mid frame, or 180 when OpenCV finds no pose.
double peer_error(const PinholeTracks& t, cv::Mat& mask, cv::Mat& R, cv::Mat& tr) {
  const cv::Mat E = cv::findEssentialMat(t.a, t.b, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999, 0.004, mask);
  if (E.rows != 3 || E.cols != 3) return 180.0;
  if (cv::recoverPose(E, t.a, t.b, R, tr, 1.0, cv::Point2d(0, 0), mask) <= 0) return 180.0;
  const cv::Matx33d M(1, 0, 0, 0, 0, 1, 0, -1, 0);
  const cv::Matx33d Rr = M * cv::Matx33d(R) * M.t();
  const cv::Vec3d c = M * (-(cv::Matx33d(R).t() * cv::Vec3d(tr)));
  const double psi = -std::atan2(Rr(1, 0), Rr(0, 0)), cs = std::cos(-psi / 2), sn = std::sin(-psi / 2);
  return forward_error(cs * c[0] - sn * c[1], sn * c[0] + cs * c[1]);
}

void estimator_bench(benchmark::State& state, ego::EgomotionEstimator::Mode mode) {
  const Flows& f = flows();
  ego::EgomotionEstimator::Params p;
  p.mode = mode;
  ego::EgomotionEstimator estimator(p);
  ego::Egomotion r;
  estimator.estimate(f.sphere, r);
  const double error = forward_error(r.T.x(), r.T.y());
  if (!check(state, f.sphere.size() == 1000 && r.status == ego::EgomotionStatus::ok && error < 2.0 &&
                        std::abs(r.Omega.z() * kDeg - 4.0) < 0.5,
             "egomotion of the rendered move is off: T error " + std::to_string(error) + " deg")) {
    return;
  }
  for (auto _ : state) {
    estimator.estimate(f.sphere, r);
    benchmark::DoNotOptimize(r.T.data());
    benchmark::ClobberMemory();
  }
  char label[96];
  std::snprintf(label, sizeof label, "t_err_deg=%.3f w_err_deg_s=%.4f", error, std::abs(r.Omega.z() * kDeg - 4.0));
  state.SetLabel(label);
}

const bool registered = [] {
  add("BM_Egomotion/1000vectors", [](benchmark::State& state) { estimator_bench(state, ego::EgomotionEstimator::Mode::general); });
  add("BM_EgomotionPlanar/1000vectors", [](benchmark::State& state) { estimator_bench(state, ego::EgomotionEstimator::Mode::planar); });
  // Peer: findEssentialMat (RANSAC, 5-point) + recoverPose on the same tracks through a virtual pinhole,
  // OpenCV's egomotion from correspondences.
  add("BM_Egomotion_Peer/1000vectors", [](benchmark::State& state) {
    const Flows& f = flows();
    const PinholeTracks tracks(f);
    cv::Mat mask, R, t;
    cv::setNumThreads(1);
    const double error = peer_error(tracks, mask, R, t);
    if (!check(state, tracks.a.size() > 100 && error < 20.0, "the essential-matrix peer found no pose")) return;
    for (auto _ : state) {
      benchmark::DoNotOptimize(peer_error(tracks, mask, R, t));
      benchmark::ClobberMemory();
    }
    char label[96];
    std::snprintf(label, sizeof label, "t_err_deg=%.3f vectors=%zu", error, tracks.a.size());
    state.SetLabel(label);
  });
  add("BM_Egomotion_Floor/1000vectors", [](benchmark::State& state) { memcpy_floor(state, 1000 * 6 * sizeof(double)); });

  add("BM_TrackFlow/320x320", [](benchmark::State& state) {
    const Flows& f = flows();
    ego::FlowTracker tracker(f.arena.camera());
    ego::ImageFlow out;
    cv::setNumThreads(1);
    tracker.track(f.prev, f.next, out);
    if (!check(state, out.size() > 800, "FlowTracker kept " + std::to_string(out.size()) + " tracks")) return;
    for (auto _ : state) {
      tracker.track(f.prev, f.next, out);
      benchmark::DoNotOptimize(out.flows.data());
      benchmark::ClobberMemory();
    }
    state.SetLabel("tracks=" + std::to_string(out.size()));
  });
  // Peer: the same two calcOpticalFlowPyrLK calls (forward, backward) on the same grid, OpenCV's sparse flow.
  add("BM_TrackFlow_Peer/320x320", [](benchmark::State& state) {
    const Flows& f = flows();
    std::vector<cv::Point2f> start;
    for (int v = 4; v < 320; v += 8) {
      for (int u = 4; u < 320; u += 8) {
        if (f.arena.camera().in_ring(u, v)) start.emplace_back(static_cast<float>(u), static_cast<float>(v));
      }
    }
    std::vector<cv::Point2f> forward, backward;
    std::vector<unsigned char> s1, s2;
    std::vector<float> err;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
    cv::setNumThreads(1);
    const auto run = [&] {
      cv::calcOpticalFlowPyrLK(f.prev, f.next, start, forward, s1, err, cv::Size(21, 21), 3, criteria, 0, 1e-4);
      backward = start;
      cv::calcOpticalFlowPyrLK(f.next, f.prev, forward, backward, s2, err, cv::Size(21, 21), 3, criteria,
                               cv::OPTFLOW_USE_INITIAL_FLOW, 1e-4);
    };
    run();
    std::size_t good = 0;
    for (std::size_t i = 0; i < start.size(); ++i) good += s1[i] && s2[i] && cv::norm(backward[i] - start[i]) < 0.5;
    if (!check(state, good > 800, "the bare LK calls kept " + std::to_string(good) + " tracks")) return;
    for (auto _ : state) {
      run();
      benchmark::DoNotOptimize(backward.data());
      benchmark::ClobberMemory();
    }
  });
  add("BM_TrackFlow_Floor/320x320", [](benchmark::State& state) { memcpy_floor(state, 2 * 320 * 320); });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
