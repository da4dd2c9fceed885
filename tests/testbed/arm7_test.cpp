// The 7-DOF testbed arm: geometric Jacobian against central differences of its forward
// kinematics, the camera against its own construction, the simulated joints' stops.
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace tb = sensorimotor::testbed;

namespace {

Eigen::VectorXd random_q(const tb::Arm7& arm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  Eigen::VectorXd q(7);
  for (int i = 0; i < 7; ++i) q[i] = lo[i] + unit(rng) * (hi[i] - lo[i]);
  return q;
}

}  // namespace

TEST(Arm7, JacobianMatchesCentralDifferences) {
  const tb::Arm7 arm;
  std::mt19937_64 rng(61);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random_q(arm, rng);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
    ASSERT_EQ(J.cols(), 7);
    Eigen::Matrix<double, 6, 7> J_fd;
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Tp = arm.pose(qp), Tm = arm.pose(qm);
      J_fd.block<3, 1>(0, i) = (Tp.translation() - Tm.translation()) / (2 * h);
      // R(q + h) R(q − h)ᵀ = exp([ω]× 2h) for the angular velocity ω of joint i (base frame).
      const Eigen::AngleAxisd delta(Tp.linear() * Tm.linear().transpose());
      J_fd.block<3, 1>(3, i) = delta.axis() * delta.angle() / (2 * h);
    }
    EXPECT_LE((J.topRows<3>() - J_fd.topRows<3>()).norm(), 1e-7 * J.topRows<3>().norm()) << "trial " << trial;
    EXPECT_LE((J.bottomRows<3>() - J_fd.bottomRows<3>()).norm(), 1e-7 * J.bottomRows<3>().norm()) << "trial " << trial;
    EXPECT_LE((arm.position(q) - arm.skeleton(q)[3]).norm(), 1e-15);
  }
}

TEST(Arm7, HasAnArmLikeGeometry) {
  const tb::Arm7 arm;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  const auto bones = arm.skeleton(zero);
  // Hanging straight down: upper arm 0.30 m, forearm 0.27 m.
  EXPECT_LE((bones[1] - Eigen::Vector3d(0, 0, -0.30)).norm(), 1e-12);
  EXPECT_LE((bones[2] - Eigen::Vector3d(0, 0, -0.57)).norm(), 1e-12);
  EXPECT_NEAR((bones[3] - bones[2]).norm(), std::hypot(0.12, 0.05), 1e-12);
  // Flexion raises the arm forward (+x), abduction sideways (−y for a right arm).
  Eigen::VectorXd q = zero;
  q[0] = 0.5;
  EXPECT_GT(arm.skeleton(q)[1].x(), 0.1);
  q = zero;
  q[1] = 0.5;
  EXPECT_LT(arm.skeleton(q)[1].y(), -0.1);
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits(), home = arm.home();
  for (int i = 0; i < 7; ++i) {
    EXPECT_LT(lo[i], hi[i]);
    EXPECT_GT(home[i], lo[i]);
    EXPECT_LT(home[i], hi[i]);
  }
}

// The model-error arm: every length scaled, since the base is at the shoulder every point
// of the skeleton scales with it; the Jacobian's position rows scale, its rotation rows do
// not; limits and camera are the true arm's.
TEST(Arm7, LinkScaleScalesEveryLength) {
  const tb::Arm7 arm, longer(1.02);
  std::mt19937_64 rng(62);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(arm, rng);
    const auto a = arm.skeleton(q), b = longer.skeleton(q);
    for (int k = 0; k < 4; ++k) EXPECT_LE((b[k] - 1.02 * a[k]).norm(), 1e-12) << "trial " << trial << " point " << k;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q), J_long = longer.jacobian(q);
    EXPECT_LE((J_long.topRows<3>() - 1.02 * J.topRows<3>()).norm(), 1e-12);
    EXPECT_LE((J_long.bottomRows<3>() - J.bottomRows<3>()).norm(), 1e-12);
    EXPECT_LE((longer.pose(q).linear() - arm.pose(q).linear()).norm(), 1e-12);
  }
  EXPECT_EQ(longer.lower_limits(), arm.lower_limits());
  EXPECT_EQ(longer.camera().calibration(), arm.camera().calibration());
  SM_EXPECT_INVALID(tb::Arm7(0.4), "Arm7", "link_scale", "[0.5, 2]");
  SM_EXPECT_INVALID(tb::Arm7(std::nan("")), "Arm7", "link_scale", "");
}

TEST(Arm7, CameraSeesTheBallAtHomeAndMatchesItsCalibration) {
  const tb::Arm7 arm;
  const tb::PinholeCamera& cam = arm.camera();
  const Eigen::Vector3d p = arm.position(arm.home());
  const auto uv = cam.project(p);
  ASSERT_TRUE(uv.has_value());
  EXPECT_GT(uv->x(), 0.0);
  EXPECT_LT(uv->x(), cam.size.width);
  EXPECT_GT(uv->y(), 0.0);
  EXPECT_LT(uv->y(), cam.size.height);
  const Eigen::Vector3d h = cam.calibration() * p.homogeneous();
  EXPECT_LE((h.head<2>() / h.z() - *uv).norm(), 1e-9);
  // The optical centre is the eye given to look_at, and the optical axis hits the principal point.
  EXPECT_LE((cam.centre_base() - Eigen::Vector3d(0.05, 0.17, 0.35)).norm(), 1e-12);
  const Eigen::Vector3d on_axis = cam.centre_base() + 0.5 * (Eigen::Vector3d(0.40, 0.02, -0.02) - cam.centre_base());
  EXPECT_LE((*cam.project(on_axis) - cam.principal_point()).norm(), 1e-9);
  EXPECT_FALSE(cam.project(cam.centre_base() - (on_axis - cam.centre_base())).has_value());
  // Image "up" is base +z: a point above the axis has a smaller v.
  EXPECT_LT(cam.project(on_axis + Eigen::Vector3d(0, 0, 0.05))->y(), cam.principal_point().y());
  const double D = (p - cam.centre_base()).norm();
  EXPECT_NEAR(*arm.ball_image_size(arm.home()), 2 * 500.0 * 0.04 / std::sqrt(D * D - 0.04 * 0.04), 1e-9);
}

TEST(Arm7, RejectsBadJointVectors) {
  const tb::Arm7 arm;
  SM_EXPECT_INVALID((void)arm.pose(Eigen::VectorXd::Zero(6)), "Arm7::pose", "q", "7 elements");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[3] = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)arm.jacobian(q), "Arm7::jacobian", "q", "finite");
  SM_EXPECT_INVALID((void)tb::PinholeCamera::look_at(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                     Eigen::Vector3d::UnitZ(), 500, {640, 480}),
                    "PinholeCamera::look_at", "target");
  SM_EXPECT_INVALID((void)tb::PinholeCamera::look_at(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(),
                                                     Eigen::Vector3d::UnitZ(), 500, {640, 480}),
                    "PinholeCamera::look_at", "up");
}

TEST(SimulatedJoints, IntegratesVelocitiesAndStopsAtTheLimits) {
  Eigen::VectorXd lo(2), hi(2), q0(2), dq(2);
  lo << -1.0, 0.0;
  hi << 1.0, 2.0;
  q0 << 0.0, 1.0;
  tb::SimulatedJoints joints(q0, lo, hi);
  dq << 0.5, -0.25;
  joints.command_velocities(dq);
  joints.advance(1.0);
  EXPECT_NEAR(joints.positions()[0], 0.5, 1e-15);
  EXPECT_NEAR(joints.positions()[1], 0.75, 1e-15);
  EXPECT_LE((joints.velocities() - dq).norm(), 1e-15);
  joints.advance(2.0);  // joint 0 would reach 1.5: stopped at 1.0
  EXPECT_EQ(joints.positions()[0], 1.0);
  EXPECT_TRUE(joints.at_limit(0));
  EXPECT_FALSE(joints.at_limit(1));
  EXPECT_NEAR(joints.velocities()[0], 0.25, 1e-15);
  joints.advance(1.0);
  EXPECT_EQ(joints.velocities()[0], 0.0);

  Eigen::VectorXd bad(2);
  bad << 0.0, 2.5;
  SM_EXPECT_INVALID(joints.command_positions(bad), "SimulatedJoints::command_positions", "q[1]", "in [");
  SM_EXPECT_INVALID(joints.command_velocities(Eigen::VectorXd::Zero(3)), "SimulatedJoints::command_velocities", "dq");
  SM_EXPECT_INVALID(joints.advance(-1.0), "SimulatedJoints::advance", "dt");
  SM_EXPECT_INVALID(tb::SimulatedJoints(q0, hi, lo), "SimulatedJoints", "lower[0]");
  SM_EXPECT_INVALID(tb::SimulatedJoints(bad, lo, hi), "SimulatedJoints", "q0[1]");
}
