// View angles of 001 §IV-A: R = rot(z, rotation) rot(y, azimuth) rot(x, elevation).
#include "servo_test_support.hpp"

#include <sensorimotor/servo/view_angles.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace servo = sensorimotor::servo;

namespace {

constexpr double kPi = 3.14159265358979323846;

// rot(axis, angle) written out by hand, independent of Eigen's AngleAxis.
Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

}  // namespace

TEST(ViewAngles, RoundTripOnRandomRotations) {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Matrix3d R = servo::test::random_rotation(rng);
    const servo::ViewAngles a = servo::view_angles(R);
    EXPECT_LE((servo::view_rotation(a) - R).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_LE((rot_z(a.rotation) * rot_y(a.azimuth) * rot_x(a.elevation) - R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE(std::abs(a.azimuth), kPi / 2);
    EXPECT_LE(std::abs(a.elevation), kPi);
    EXPECT_LE(std::abs(a.rotation), kPi);
  }
}

TEST(ViewAngles, RecoversTheAnglesThatBuiltR) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> az(-1.5, 1.5), el(-3.1, 3.1), ro(-3.1, 3.1);
  for (int trial = 0; trial < 1000; ++trial) {
    const double a = az(rng), e = el(rng), r = ro(rng);
    const servo::ViewAngles got = servo::view_angles(rot_z(r) * rot_y(a) * rot_x(e));
    EXPECT_NEAR(got.azimuth, a, 1e-12);
    EXPECT_NEAR(got.elevation, e, 1e-12);
    EXPECT_NEAR(got.rotation, r, 1e-12);
  }
}

TEST(ViewAngles, DirectionOfViewIgnoresTheRotationAboutTheRay) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    const servo::ViewAngles a{angle(rng), angle(rng), angle(rng)};
    const Eigen::Vector3d d = servo::view_direction(a);
    EXPECT_LE((d - servo::view_rotation(a).transpose() * Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    servo::ViewAngles spun = a;
    spun.rotation += 1.0;
    EXPECT_LE((servo::view_direction(spun) - d).norm(), 1e-15);
  }
  // Single-axis rotations: about x is elevation, about y azimuth, about z (the ray) rotation.
  EXPECT_NEAR(servo::view_angles(rot_x(0.4)).elevation, 0.4, 1e-15);
  EXPECT_NEAR(servo::view_angles(rot_y(0.4)).azimuth, 0.4, 1e-15);
  EXPECT_NEAR(servo::view_angles(rot_z(0.4)).rotation, 0.4, 1e-15);
  EXPECT_NEAR(servo::view_angles(rot_z(0.4)).azimuth, 0.0, 1e-15);
}

TEST(ViewAngles, GimbalLockStillRoundTrips) {
  for (double az : {kPi / 2, -kPi / 2}) {
    const Eigen::Matrix3d R = rot_z(0.3) * rot_y(az) * rot_x(-0.7);
    const servo::ViewAngles a = servo::view_angles(R);
    EXPECT_NEAR(a.azimuth, az, 1e-9);
    EXPECT_EQ(a.rotation, 0.0);
    EXPECT_LE((servo::view_rotation(a) - R).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(ViewAngles, RejectsNonRotations) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(0, 1) = 0.01;
  SM_EXPECT_INVALID((void)servo::view_angles(R), "view_angles", "R", "orthonormal");
  SM_EXPECT_INVALID((void)servo::view_angles(-Eigen::Matrix3d::Identity()), "view_angles", "R", "det 1");
  R = Eigen::Matrix3d::Identity();
  R(2, 2) = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)servo::view_angles(R), "view_angles", "R", "finite");
  SM_EXPECT_INVALID((void)servo::view_rotation({std::numeric_limits<double>::infinity(), 0, 0}), "view_rotation",
                    "azimuth");
  SM_EXPECT_INVALID((void)servo::view_direction({0, std::numeric_limits<double>::quiet_NaN(), 0}), "view_direction",
                    "elevation");
}
