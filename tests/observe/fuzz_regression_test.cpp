// Regression tests for what the object_observer fuzz target found (docs/fuzzing.md), on a
// robot that never moves: a camera that hands over the frame the background was learned
// from (so the segmenter never finds the object) or that frame with a disc painted in, an arm
// that holds still and a kinematics with one fixed pose. The placement figures of an unseen
// object are then set by the kinematic projection alone, and the view direction by the
// camera centre and p, both computed by the test from A and p.
#include "../segmentation/scene_support.hpp"

#include <sensorimotor/observe.hpp>
#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/testbed/clock.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace sm = sensorimotor;
namespace robot = sensorimotor::robot;

namespace {

class StillCamera final : public robot::Camera {
 public:
  explicit StillCamera(const cv::Mat& image) : image_(image) {}
  bool grab_into(robot::Frame& frame) override {
    image_.copyTo(frame.image);
    frame.stamp = 0.0;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return image_.size(); }

 private:
  cv::Mat image_;
};

class StillArm final : public robot::JointGroup {
 public:
  explicit StillArm(Eigen::Index n) : q_(Eigen::VectorXd::Zero(n)) {}
  [[nodiscard]] Eigen::Index size() const override { return q_.size(); }
  void read_positions(Eigen::VectorXd& q) const override { q = q_; }
  void read_velocities(Eigen::VectorXd& dq) const override { dq = Eigen::VectorXd::Zero(q_.size()); }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return Eigen::VectorXd::Constant(q_.size(), -1.0); }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return Eigen::VectorXd::Constant(q_.size(), 1.0); }
  void command_positions(const Eigen::VectorXd&) override {}
  void command_velocities(const Eigen::VectorXd&) override {}

 private:
  Eigen::VectorXd q_;
};

class FixedKinematics final : public robot::ArmKinematics {
 public:
  FixedKinematics(Eigen::Index n, const Eigen::Vector3d& p) : n_(n), p_(p) {}
  [[nodiscard]] Eigen::Index dof() const override { return n_; }
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::VectorXd&) const override {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = p_;
    return T;
  }
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd&) const override {
    Eigen::Matrix<double, 6, Eigen::Dynamic> J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n_);
    J.topRows<3>().setIdentity();
    return J;
  }

 private:
  Eigen::Index n_;
  Eigen::Vector3d p_;
};

// Runs the observer with the object at p before a camera A. The camera shows the background
// (the object is never seen), or with `seen` a green disc of radius 5 px at the image centre.
sm::ObservationReport observe(const sm::servo::Calibration& A, const Eigen::Vector3d& p, bool seen = false,
                              double rotation_time = 0.0) {
  const cv::Size size(24, 16);
  cv::Mat background_frame(size, CV_8UC3);
  cv::randu(background_frame, cv::Scalar::all(60), cv::Scalar::all(200));
  cv::Mat shown = background_frame.clone();
  if (seen) cv::circle(shown, cv::Point(12, 8), 5, cv::Scalar(20, 240, 20), cv::FILLED);
  sm::BackgroundModel background;
  background.add(background_frame);
  background.add(background_frame);
  background.freeze();
  sm::SnapshotSegmenter::Params sp;
  sp.window_size = cv::Size(8, 8);
  sm::SnapshotSegmenter segmenter(background, sm::test::skin_model(), sp);

  sm::testbed::DeterministicClock clock;
  StillCamera camera(shown);
  StillArm arm(3);
  FixedKinematics kinematics(3, p);
  sm::ObjectObserver::Params params;
  params.frame_interval = 0.1;
  params.placement_time = 0.5;
  params.rotation_time = rotation_time;
  params.min_fill = 0.0;
  params.max_reversals = 1000;
  sm::ObjectObserver observer(camera, arm, kinematics, clock, segmenter, A, params);
  return observer.run();
}

}  // namespace

// Finding 69: the object lost at the last placement frame while the kinematics projects it to
// −2.5e290 px. |uv − goal| was computed from that projection and overflowed to ∞; a projection
// beyond 1e6 px is no estimate, and uv keeps the last one (here the goal: the object was never
// seen). Before the fix placement_error_px was inf.
TEST(FuzzRegression, PlacementErrorIsFiniteWhenTheProjectionIsBeyondRange) {
  sm::servo::Calibration A;
  A << 20, 0, 11.5, -2.5e290,  // the camera 1.25e289 m along x: finite, but u = 2.5e290 / s
      0, 20, 7.5, 0,           //
      0, 0, 1, 0;
  const sm::ObservationReport r = observe(A, Eigen::Vector3d(0.02, 0.02, 1.0));
  ASSERT_EQ(r.frames, 5U);
  EXPECT_EQ(r.lost_frames, 5U);
  EXPECT_TRUE(std::isfinite(r.placement_error_px));
  EXPECT_EQ(r.placement_error_px, 0.0);
}

// The same run with a calibration that projects the object into range: the lost frames take
// the kinematic projection, and the placement error is its distance to the image centre.
TEST(FuzzRegression, PlacementErrorOfAnUnseenObjectIsThatOfItsProjection) {
  sm::servo::Calibration A;
  A << 20, 0, 11.5, 0,  //
      0, 20, 7.5, 0,    //
      0, 0, 1, 0;
  const Eigen::Vector3d p(0.1, -0.05, 1.0);
  const sm::ObservationReport r = observe(A, p);
  EXPECT_EQ(r.lost_frames, r.frames);
  const double du = 20 * p.x() / p.z(), dv = 20 * p.y() / p.z();  // goal (11.5, 7.5) = the principal point
  EXPECT_NEAR(r.placement_error_px, std::hypot(du, dv), 1e-9);
}

// Finding 70: a camera centre 1.25e289 m away (A's translation column, finite) and an object
// the segmenter finds: |c − p|² overflowed, normalized() returned 0 and every snapshot's view
// direction was (0, 0, 0). The direction is (c − p) / |c − p| in the object's frame (here the
// base frame): (1, 0, 0) to double precision.
TEST(FuzzRegression, ViewDirectionIsAUnitVectorForACameraFarAway) {
  sm::servo::Calibration A;
  A << 20, 0, 11.5, -2.5e290,  //
      0, 20, 7.5, 0,           //
      0, 0, 1, 0;
  const sm::ObservationReport r = observe(A, Eigen::Vector3d(0.02, 0.02, 1.0), true, 0.5);
  ASSERT_FALSE(r.snapshots.empty());
  for (const sm::Snapshot& s : r.snapshots) {
    EXPECT_NEAR(s.view_direction.norm(), 1.0, 1e-12);
    EXPECT_NEAR(s.view_direction.x(), 1.0, 1e-12);
  }
}
