// Ego-cylinder geometry of 002 Fig. 1b: the approach error (eq. 2) against world-frame poses
// composed with Eigen, constant-velocity motion against a fine numerical integration and the
// straight-line closed form, anticipation against world-frame transforms, the neck camera's
// projection and rays, the ego-cylinder point; bad input.
#include <sensorimotor/approach/ego.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace sm = sensorimotor;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry2d planar(double x, double y, double yaw) {
  Eigen::Isometry2d T = Eigen::Isometry2d::Identity();
  T.translate(Eigen::Vector2d(x, y));
  T.rotate(yaw);
  return T;
}

// ζ of an object with pose world_T_obj seen from world_T_G (x axis of obj = the face's inward normal).
sm::EgoLocation seen(const Eigen::Isometry2d& world_T_G, const Eigen::Isometry2d& world_T_obj, double iota) {
  const Eigen::Isometry2d G_T_obj = world_T_G.inverse() * world_T_obj;
  sm::EgoLocation z;
  z.rho = G_T_obj.translation().norm();
  z.theta = std::atan2(G_T_obj.translation().y(), G_T_obj.translation().x());
  z.iota = iota;
  z.phi = Eigen::Rotation2Dd(G_T_obj.linear()).angle();
  return z;
}

}  // namespace

TEST(Ego, ApproachErrorIsTheDesiredPoseInTheCurrentFrame) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Isometry2d world_T_obj = planar(u(rng), u(rng), kPi * u(rng));
    const sm::EgoLocation desired{0.3 + 0.2 * (u(rng) + 1), 0.4 * u(rng), 0.3, 0.5 * u(rng)};
    // The goal G* sees the object at `desired`: world_T_G* = world_T_obj · (G*_T_obj)⁻¹.
    const Eigen::Isometry2d Gs_T_obj = planar(desired.rho * std::cos(desired.theta), desired.rho * std::sin(desired.theta), desired.phi);
    const Eigen::Isometry2d world_T_goal = world_T_obj * Gs_T_obj.inverse();
    const Eigen::Isometry2d world_T_G = planar(u(rng) * 2, u(rng) * 2, kPi * u(rng));
    const sm::ApproachError e = sm::approach_error(seen(world_T_G, world_T_obj, 0.3), desired);
    const Eigen::Isometry2d G_T_goal = world_T_G.inverse() * world_T_goal;
    EXPECT_NEAR(e.rho, G_T_goal.translation().norm(), 1e-12);
    EXPECT_NEAR(e.rho * std::cos(e.theta), G_T_goal.translation().x(), 1e-12);
    EXPECT_NEAR(e.rho * std::sin(e.theta), G_T_goal.translation().y(), 1e-12);
    EXPECT_NEAR(std::remainder(e.phi - Eigen::Rotation2Dd(G_T_goal.linear()).angle(), 2 * kPi), 0.0, 1e-12);
  }
  // At the goal the error is zero; straight behind it by d, e = (d, 0, 0).
  const sm::EgoLocation goal{0.35, 0.0, 0.3, 0.0};
  const sm::ApproachError zero = sm::approach_error(goal, goal);
  EXPECT_EQ(zero.rho, 0.0);
  EXPECT_EQ(zero.theta, 0.0);
  EXPECT_EQ(zero.phi, 0.0);
  const sm::ApproachError behind = sm::approach_error({0.55, 0.0, 0.3, 0.0}, goal);
  EXPECT_NEAR(behind.rho, 0.2, 1e-15);
  EXPECT_NEAR(behind.theta, 0.0, 1e-15);
}

TEST(Ego, ConstantVelocityMotionIsTheIntegratedTwist) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const sm::robot::PlanarVelocity v{0.05 * u(rng), 0.05 * u(rng), 0.3 * u(rng)};
    const double dt = 1.0 + u(rng);
    // Euler with 100 000 sub-steps in the world frame.
    double x = 0, y = 0, yaw = 0;
    const int n = 100000;
    for (int k = 0; k < n; ++k) {
      const double h = dt / n, mid = yaw + v.omega * h / 2;
      x += (std::cos(mid) * v.vx - std::sin(mid) * v.vy) * h;
      y += (std::sin(mid) * v.vx + std::cos(mid) * v.vy) * h;
      yaw += v.omega * h;
    }
    const sm::PlanarMotion m = sm::constant_velocity_motion(v, dt);
    EXPECT_NEAR(m.dx, x, 1e-9);
    EXPECT_NEAR(m.dy, y, 1e-9);
    EXPECT_NEAR(m.dyaw, yaw, 1e-12);
  }
  // Without rotation it is 002's m = v Δt.
  const sm::PlanarMotion straight = sm::constant_velocity_motion({0.022, -0.04, 0.0}, 1.7);
  EXPECT_DOUBLE_EQ(straight.dx, 0.022 * 1.7);
  EXPECT_DOUBLE_EQ(straight.dy, -0.04 * 1.7);
  EXPECT_EQ(straight.dyaw, 0.0);
  // Two halves compose to the whole.
  const sm::robot::PlanarVelocity v{0.03, 0.01, 0.2};
  const sm::PlanarMotion half = sm::constant_velocity_motion(v, 0.8), whole = sm::constant_velocity_motion(v, 1.6);
  const sm::PlanarMotion both = sm::compose(half, half);
  EXPECT_NEAR(both.dx, whole.dx, 1e-15);
  EXPECT_NEAR(both.dy, whole.dy, 1e-15);
  EXPECT_NEAR(both.dyaw, whole.dyaw, 1e-15);
}

TEST(Ego, AnticipationMovesTheObjectOppositeToTheMotion) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Isometry2d world_T_obj = planar(u(rng), u(rng), kPi * u(rng));
    const Eigen::Isometry2d world_T_G = planar(u(rng) + 3, u(rng), kPi * u(rng));
    const sm::PlanarMotion m{0.2 * u(rng), 0.2 * u(rng), 0.5 * u(rng)};
    const Eigen::Isometry2d world_T_next = world_T_G * planar(m.dx, m.dy, m.dyaw);
    const sm::EgoLocation before = seen(world_T_G, world_T_obj, 0.25), after = seen(world_T_next, world_T_obj, 0.25);
    const sm::EgoLocation z = sm::anticipate(before, m);
    EXPECT_NEAR(z.rho, after.rho, 1e-12);
    EXPECT_NEAR(std::remainder(z.theta - after.theta, 2 * kPi), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(z.phi - after.phi, 2 * kPi), 0.0, 1e-12);
    EXPECT_EQ(z.iota, 0.25);
  }
  // Walking 0.1 m straight at an object 0.5 m ahead leaves it 0.4 m ahead.
  const sm::EgoLocation z = sm::anticipate({0.5, 0.0, 0.3, 0.0}, {0.1, 0.0, 0.0});
  EXPECT_NEAR(z.rho, 0.4, 1e-15);
  EXPECT_EQ(z.theta, 0.0);
}

TEST(Ego, NeckCameraProjectsOnItsRays) {
  const sm::NeckCamera cam;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d neck(0.5 * u(rng), 1.0 * u(rng));
    const cv::Point2d px(160 + 150 * u(rng), 120 + 110 * u(rng));
    const double t = 0.3 + (u(rng) + 1);
    const Eigen::Vector3d p = cam.centre(neck) + t * cam.ray(px, neck);
    const std::optional<cv::Point2d> back = cam.project(p, neck);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x, px.x, 1e-9);
    EXPECT_NEAR(back->y, px.y, 1e-9);
    EXPECT_NEAR(cam.ray(px, neck).norm(), 1.0, 1e-15);
  }
  // Looking 0.3 rad down and 0.2 rad left, the principal point's ray has those angles.
  const Eigen::Vector3d d = cam.ray({cam.cx, cam.cy}, Eigen::Vector2d(0.3, 0.2));
  EXPECT_NEAR(std::asin(-d.z()), 0.3, 1e-12);
  EXPECT_NEAR(std::atan2(d.y(), d.x()), 0.2, 1e-12);
  // The centre: pivot + Rz(β) Ry(α) camera_in_head.
  const Eigen::Vector3d c = cam.centre(Eigen::Vector2d(0.0, kPi / 2));
  EXPECT_NEAR(c.x(), 0.0, 1e-12);
  EXPECT_NEAR(c.y(), 0.05, 1e-12);
  EXPECT_NEAR(c.z(), 0.48, 1e-12);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(-1.0, 0.0, 0.4), Eigen::Vector2d::Zero()).has_value());
}

TEST(Ego, EgoCylinderPointLiesOnTheRayAndTheCylinder) {
  const sm::NeckCamera cam;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d neck(0.4 * u(rng), 0.8 * u(rng));
    const cv::Point2d px(160 + 150 * u(rng), 120 + 110 * u(rng));
    const double rho = 0.3 + (u(rng) + 1);
    const std::optional<Eigen::Vector3d> z = sm::ego_cylinder_point(cam, px, neck, rho);
    ASSERT_TRUE(z);
    const Eigen::Vector3d p(rho * std::cos((*z)[1]), rho * std::sin((*z)[1]), (*z)[2]);
    const std::optional<cv::Point2d> back = cam.project(p, neck);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x, px.x, 1e-8);
    EXPECT_NEAR(back->y, px.y, 1e-8);
    EXPECT_EQ((*z)[0], rho);
  }
  // A cylinder that does not enclose the camera: no answer.
  EXPECT_FALSE(sm::ego_cylinder_point(cam, {160, 120}, Eigen::Vector2d::Zero(), 0.01).has_value());
}

TEST(Ego, BadInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID(sm::approach_error({nan, 0, 0, 0}, {}), "approach_error", "observed");
  SM_EXPECT_INVALID(sm::approach_error({}, {-1, 0, 0, 0}), "approach_error", "desired", "rho");
  SM_EXPECT_INVALID(sm::anticipate({}, {0, nan, 0}), "anticipate", "m");
  SM_EXPECT_INVALID(sm::constant_velocity_motion({0, 0, 0}, -1.0), "constant_velocity_motion", "dt");
  SM_EXPECT_INVALID(sm::constant_velocity_motion({nan, 0, 0}, 1.0), "constant_velocity_motion", "v");
  const sm::NeckCamera cam;
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {0, 0}, Eigen::Vector2d::Zero(), 0.0), "ego_cylinder_point", "rho");
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {nan, 0}, Eigen::Vector2d::Zero(), 1.0), "ego_cylinder_point", "px");
  sm::NeckCamera bad;
  bad.fx = 0.0;
  SM_EXPECT_INVALID(bad.validate(), "NeckCamera::validate", "fx");
  bad = sm::NeckCamera();
  bad.size = {0, 10};
  SM_EXPECT_INVALID(bad.validate(), "NeckCamera::validate", "size");
}
