// Fuzz target: sensorimotor::ObjectObserver (observe/object_observer.hpp): construction and
// run() (both overloads) through robot interfaces that misbehave.
//
// A small image size, a background learned from two fuzzed frames, a fixed hand mixture; a
// robot of 1–7 joints whose limits, encoder readings (sometimes of another length, or NaN),
// kinematics (a linear model of the tool's pose, sometimes of another joint count or NaN) and
// camera (fuzzed frames, sometimes of another size or type, a stream that ends) come from the
// input; a calibration K [R | t] looking at the tool or an arbitrary 3×4 matrix; fuzzed Params
// and callbacks. Contract: the constructor throws InvalidArgument exactly for invalid Params,
// a kinematics of another joint count, a camera of another size, or a calibration that is
// not finite or singular; run() throws only InvalidArgument, and always when a frame or an
// encoder reading disagrees with the observer; otherwise the report holds at most
// max_snapshots snapshots (full only when that many), frames within the planned count, lost
// frames within frames, reversals within max_reversals, finite placement figures, snapshots
// with windows of the segmenter's window size, fill in [min_fill, 1], unit view directions
// at least snapshot_angle_deg apart, finite angles and n finite joint positions; every
// commanded velocity is finite with n entries and the last one is zero.

#include "fuzz_support.hpp"

#include <sensorimotor/observe/object_observer.hpp>
#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>
#include <sensorimotor/segmentation/snapshot_segmenter.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;
namespace robot = sensorimotor::robot;

namespace {

constexpr double kPi = 3.14159265358979323846;

class FakeClock final : public robot::Clock {
 public:
  [[nodiscard]] double now() const override { return t_; }
  void sleep_until(double t) override { t_ = std::max(t_, t); }

 private:
  double t_ = 0.0;
};

class FakeCamera final : public robot::Camera {
 public:
  FakeCamera(fz::Input& in, cv::Size size, const FakeClock& clock) : in_(in), size_(size), clock_(clock) {
    frames_left_ = in.integer(0, 60);
    faulty_ = in.chance(64);
  }
  bool grab_into(robot::Frame& frame) override {
    if (frames_left_-- <= 0) return false;
    cv::Size s = size_;
    int type = CV_8UC3;
    if (faulty_ && in_.chance(24)) {
      s = cv::Size(in_.integer(1, 30), in_.integer(1, 30));
      bad_ = bad_ || s != size_;
    }
    if (faulty_ && in_.chance(24)) {
      type = in_.pick({CV_8UC1, CV_8UC4, CV_32FC3, CV_16UC3});
      bad_ = true;
    }
    frame.image = in_.image(type, s);
    frame.stamp = clock_.now();
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return size_; }
  bool bad_ = false;  // a frame that disagrees with the camera's size or type was handed over

 private:
  fz::Input& in_;
  cv::Size size_;
  const FakeClock& clock_;
  int frames_left_ = 0;
  bool faulty_ = false;  // hands over frames of another size or type now and then
};

class FakeArm final : public robot::JointGroup {
 public:
  FakeArm(fz::Input& in, Eigen::Index n) : in_(in), q_(n), lo_(n), hi_(n) {
    faulty_ = in.chance(64);
    for (Eigen::Index j = 0; j < n; ++j) {
      lo_[j] = in.number(-3.0, 0.0);
      hi_[j] = in.chance(6) ? lo_[j] - in.number(0.0, 1.0) : lo_[j] + in.number(0.1, 4.0);
      q_[j] = in.boolean() ? 0.5 * (lo_[j] + hi_[j]) : in.number(-3.0, 3.0);
    }
  }
  [[nodiscard]] Eigen::Index size() const override { return q_.size(); }
  void read_positions(Eigen::VectorXd& q) const override {
    if (faulty_ && in_.chance(16)) {
      q = Eigen::VectorXd::Zero(q_.size() + (in_.boolean() ? 1 : -1));
      bad_ = bad_ || q.size() != q_.size();
      return;
    }
    q = q_;
    if (faulty_ && in_.chance(16)) q[0] = std::nan("");  // a broken encoder: the servo refuses it
  }
  void read_velocities(Eigen::VectorXd& dq) const override { dq = Eigen::VectorXd::Zero(q_.size()); }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return lo_; }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return hi_; }
  void command_positions(const Eigen::VectorXd& q) override { q_ = q; }
  void command_velocities(const Eigen::VectorXd& dq) override {
    fz::require(dq.size() == q_.size(), "a commanded velocity has the arm's joint count");
    fz::require(fz::all_finite(dq), "a commanded velocity is finite");
    last_ = dq;
    ++commands_;
    q_ += dt_ * dq;
  }
  fz::Input& in_;
  mutable bool bad_ = false;  // a reading of another length was handed over
  Eigen::VectorXd q_, lo_, hi_, last_;
  double dt_ = 0.0;
  int commands_ = 0;
  bool faulty_ = false;  // hands over readings of another length, or NaN, now and then
};

// Tool pose p(q) = p0 + Jp q, R(q) = exp([Jr q]×) R0: exactly the Jacobian [Jp; Jr] at q = 0.
class FakeKinematics final : public robot::ArmKinematics {
 public:
  FakeKinematics(fz::Input& in, Eigen::Index n, const Eigen::Vector3d& p0) : J_(6, n), p0_(p0) {
    J_ = 0.1 * in.matrix(6, n, -1.0, 1.0);
    if (in.chance(4)) J_(in.integer(0, 5), 0) = std::nan("");
    R0_ = Eigen::AngleAxisd(in.uniform(-kPi, kPi), Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  [[nodiscard]] Eigen::Index dof() const override { return J_.cols(); }
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::VectorXd& q) const override {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d w = J_.bottomRows<3>() * q;
    const double angle = w.norm();
    T.linear() = (angle > 0.0 && std::isfinite(angle) ? Eigen::Matrix3d(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Matrix3d::Identity()) * R0_;
    T.translation() = p0_ + J_.topRows<3>() * q;
    return T;
  }
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd&) const override { return J_; }

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_;
  Eigen::Vector3d p0_;
  Eigen::Matrix3d R0_;
};

bool params_valid(const sm::ObjectObserver::Params& p) {
  try {
    p.validate();
    return true;
  } catch (const sm::InvalidArgument&) {
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size s(in.integer(8, 32), in.integer(8, 24));
  sm::BackgroundModel background;
  for (int k = 0; k < 2; ++k) background.add(in.image(CV_8UC3, s));
  background.freeze();
  sm::ColorGmm::Component skin;
  skin.weight = 1.0;
  skin.mean = Eigen::Vector3d(120, 152, 212);
  skin.covariance = Eigen::Vector3d(80, 80, 80).asDiagonal();
  const sm::ColorGmm hand(std::vector<sm::ColorGmm::Component>{skin});
  sm::SnapshotSegmenter::Params sp;
  sp.window_size = cv::Size(in.integer(8, 24), in.integer(8, 24));
  sp.max_iterations = in.integer(1, 10);
  sm::SnapshotSegmenter segmenter(background, hand, sp);

  // The robot.
  FakeClock clock;
  const Eigen::Index n = in.integer(1, 7);
  FakeArm arm(in, n);
  const double depth = in.number(0.05, 3.0);
  const Eigen::Vector3d p0(in.uniform(-0.2, 0.2), in.uniform(-0.2, 0.2), depth);
  const Eigen::Index kin_n = in.chance(8) ? in.integer(1, 7) : n;
  FakeKinematics kinematics(in, kin_n, p0);
  const cv::Size camera_size = in.chance(8) ? cv::Size(in.integer(1, 40), in.integer(1, 40)) : s;
  FakeCamera camera(in, camera_size, clock);
  sm::servo::Calibration A;
  if (in.chance(200)) {  // K [I | 0]: the base frame is the camera's, the tool in front of it
    const double f = in.number(5.0, 100.0);
    A << f, 0, 0.5 * (s.width - 1), 0, 0, f, 0.5 * (s.height - 1), 0, 0, 0, 1, 0;
  } else {
    A = in.matrix(3, 4, -50.0, 50.0);
  }

  sm::ObjectObserver::Params p;
  const double dt = in.chance(8) ? in.number(-1.0, 1.0) : in.uniform(0.01, 0.2);
  p.frame_interval = dt;
  p.placement_time = in.chance(8) ? in.number(-1.0, 1.0) : dt * in.integer(0, 12);
  p.rotation_time = in.chance(8) ? in.number(-1.0, 1.0) : dt * in.integer(0, 24);
  p.goal_size = in.chance(8) ? in.number(-1.0, 2.0) : in.uniform(0.1, 0.9);
  p.fast_rate = in.chance(8) ? in.number(-1.0, 10.0) : in.uniform(0.01, 2.0);
  p.slow_rate = in.chance(8) ? in.number(-1.0, 10.0) : in.uniform(0.0, 0.5);
  p.max_reversals = in.integer(0, 5);
  p.singular_sigma = in.number(0.0, 0.5);
  p.max_view_angle_deg = in.chance(8) ? in.number(-10.0, 400.0) : in.uniform(1.0, 180.0);
  p.snapshot_angle_deg = in.chance(8) ? in.number(-10.0, 400.0) : in.uniform(0.5, 90.0);
  p.min_fill = in.chance(8) ? in.number(-1.0, 2.0) : in.uniform(0.0, 1.0);
  p.max_snapshots = static_cast<std::size_t>(in.integer(0, 8));
  if (in.chance(16)) p.controller.joint_limit_gain = in.number(-1.0, 1.0);
  const bool valid_params = params_valid(p);
  // Keep runs short: at most ~40 frames.
  if (valid_params && (p.placement_time + p.rotation_time) / p.frame_interval > 40.0) return 0;
  arm.dt_ = std::isfinite(dt) ? dt : 0.0;

  const bool with_mask = in.boolean(), with_disparity = in.boolean();
  sm::ObjectObserver::ArmMask mask;
  if (with_mask) {
    const int x = in.integer(0, 40), y = in.integer(0, 40), w = in.integer(0, 20), h = in.integer(0, 20);
    mask = [=](const Eigen::VectorXd&, cv::Mat& excluded) {
      excluded.setTo(0);
      cv::rectangle(excluded, cv::Rect(x, y, w, h), cv::Scalar(255), cv::FILLED);
    };
  }
  sm::ObjectObserver::Disparity disparity;
  if (with_disparity) {
    const float value = in.chance(64) ? std::nanf("") : in.number_f(-5.0f, 60.0f);
    disparity = [=](const robot::Frame&, cv::Mat& d) { d.setTo(value); };
  }

  const bool centre_ok = fz::all_finite(A) && std::abs(A.leftCols<3>().determinant()) > 1e-12 * std::pow(A.leftCols<3>().norm(), 3) &&
                         fz::all_finite(-A.leftCols<3>().partialPivLu().solve(A.col(3)));
  const bool limits_ok = fz::all_finite(arm.lo_) && fz::all_finite(arm.hi_) && (arm.lo_.array() < arm.hi_.array()).all();
  const bool constructible = valid_params && kin_n == n && camera_size == s && centre_ok && limits_ok;
  std::optional<sm::ObjectObserver> observer;
  std::string message;
  const bool built =
      fz::attempt([&] { observer.emplace(camera, arm, kinematics, clock, segmenter, A, p, mask, disparity); }, {}, &message);
  fz::require(built == constructible, "the constructor throws exactly for invalid Params, joint counts, sizes or calibrations",
              std::string("built ") + (built ? "yes" : "no") + ", expected " + (constructible ? "yes" : "no") + ": " + message);
  if (!built) return 0;

  sm::ObservationReport caller_owned;
  const bool own = in.boolean();
  const sm::ObservationReport* report = nullptr;
  std::vector<Eigen::Vector3d> seen;
  const bool ran = fz::attempt([&] {
    if (own) {
      report = &observer->run([&](const sm::Snapshot& snap, const sm::Segmentation&) { seen.push_back(snap.view_direction); });
    } else {
      observer->run(caller_owned, [&](const sm::Snapshot& snap, const sm::Segmentation&) { seen.push_back(snap.view_direction); });
      report = &caller_owned;
    }
  });
  if (camera.bad_ || arm.bad_) fz::require(!ran, "run() throws on a frame or an encoder reading that disagrees with the observer");
  if (!ran) return 0;
  const sm::ObservationReport& r = *report;
  const std::size_t planned = static_cast<std::size_t>(std::ceil((p.placement_time + p.rotation_time) / p.frame_interval - 1e-9));
  fz::require(r.frames <= planned, "at most the planned frames", fz::text(static_cast<double>(r.frames)) + " of " +
                                                                      fz::text(static_cast<double>(planned)));
  fz::require(r.lost_frames <= r.frames, "lost frames are frames");
  fz::require(r.snapshots.size() <= p.max_snapshots, "at most max_snapshots snapshots");
  fz::require(!r.full || r.snapshots.size() == p.max_snapshots, "full only at max_snapshots");
  fz::require(!r.behind_camera || !r.camera_ended, "one reason to stop early at the most");
  fz::require(r.reversals >= 0 && r.reversals <= p.max_reversals, "reversals within max_reversals");
  fz::require(std::isfinite(r.placement_error_px) && r.placement_error_px >= 0.0 && std::isfinite(r.placement_size_px) &&
                  r.placement_size_px >= 0.0,
              "the placement figures are finite and non-negative",
              fz::text(r.placement_error_px) + " px, size " + fz::text(r.placement_size_px) + " px");
  fz::require(std::isfinite(r.duration_s) && r.duration_s >= 0.0, "the duration is finite and non-negative");
  fz::require(seen.size() == r.snapshots.size(), "the callback sees every snapshot");
  const double cos_step = std::cos(p.snapshot_angle_deg * kPi / 180.0);
  for (std::size_t i = 0; i < r.snapshots.size(); ++i) {
    const sm::Snapshot& snap = r.snapshots[i];
    fz::require(snap.window.type() == CV_8UC3 && snap.window.size() == sp.window_size, "a snapshot window is CV_8UC3 of window_size");
    fz::require(snap.window_probability.type() == CV_32FC1 && snap.window_probability.size() == sp.window_size,
                "a snapshot probability window is CV_32F of window_size");
    fz::require(snap.fill >= p.min_fill && snap.fill <= 1.0 + 1e-6, "a snapshot's fill is in [min_fill, 1]");
    fz::require(std::abs(snap.view_direction.norm() - 1.0) <= 1e-9, "a view direction is a unit vector",
                fz::text(snap.view_direction.x()) + " " + fz::text(snap.view_direction.y()) + " " + fz::text(snap.view_direction.z()));
    fz::require(snap.view_direction == seen[i], "the callback saw the stored snapshot");
    fz::require(std::isfinite(snap.angles.azimuth) && std::isfinite(snap.angles.elevation) && std::isfinite(snap.angles.rotation),
                "the view angles are finite");
    fz::require(snap.q.size() == n && fz::all_finite(snap.q), "a snapshot holds n finite joint positions");
    if (i > 0) {
      fz::require(snap.view_direction.dot(r.snapshots[i - 1].view_direction) <= cos_step + 1e-12,
                  "snapshots are at least snapshot_angle_deg apart");
    }
  }
  if (arm.commands_ > 0) fz::require(arm.last_.isZero(0.0), "the run ends with a zero velocity command");
  return 0;
}
