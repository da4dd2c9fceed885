// The walk law (002 eq. 3) and the look-at law (eq. 4): λ's limits and monotonicity, the
// law's components in its pure regimes, saturation; an ideal walker (exact observation, the
// law's displacements walked exactly) stops within the tolerances from 20 random starts; the
// look-at iterations centre the object in the image; bad input.
#include <sensorimotor/approach/control.hpp>
#include <sensorimotor/approach/deliberation.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace sm = sensorimotor;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST(WalkLaw, LambdaGoesFromHolonomicNearToNonHolonomicFar) {
  const sm::WalkLaw law;
  EXPECT_LT(law.lambda(0.0), 0.01);
  EXPECT_NEAR(law.lambda(law.params().s2), 0.5, 1e-15);
  EXPECT_GT(law.lambda(0.5), 0.99);
  EXPECT_EQ(law.lambda(1e6), 1.0);  // no overflow far away
  double previous = -1.0;
  for (double e = 0.0; e < 2.0; e += 0.001) {
    const double l = law.lambda(e);
    EXPECT_GE(l, previous);
    EXPECT_GE(l, 0.0);
    EXPECT_LE(l, 1.0);
    previous = l;
  }
}

TEST(WalkLaw, PureRegimesMatchTheirTerms) {
  sm::WalkLaw::Params p;
  p.s1 = -1e5;  // a sharp switch at s2
  const sm::WalkLaw law(p);
  // Far: non-holonomic, no lateral motion, ω = k4 sin(ê_θ − ê_φ) + ê_φ.
  const sm::ApproachError far{1.0, 0.3, -0.2};
  const sm::robot::PlanarVelocity vf = law.command(far);
  EXPECT_NEAR(vf.vx, p.k1 * 1.0, 1e-12);
  EXPECT_NEAR(vf.vy, 0.0, 1e-12);
  EXPECT_NEAR(vf.omega, p.k4 * std::sin(0.5) - 0.2, 1e-12);
  // Near: holonomic, independent corrections.
  const sm::ApproachError near{0.05, 0.7, 0.3};
  const sm::robot::PlanarVelocity vn = law.command(near);
  EXPECT_NEAR(vn.vx, p.k2 * std::cos(0.7) * 0.05, 1e-12);
  EXPECT_NEAR(vn.vy, p.k3 * std::sin(0.7) * 0.05, 1e-12);
  EXPECT_NEAR(vn.omega, p.k5 * 0.3, 1e-12);
  // Saturation keeps the direction.
  const sm::robot::PlanarVelocity s = sm::saturate({0.1, 0.02, -0.05}, {0.022, 0.04, 0.106});
  EXPECT_NEAR(s.vx, 0.022, 1e-15);
  EXPECT_NEAR(s.vy / s.vx, 0.2, 1e-12);
  EXPECT_NEAR(s.omega / s.vx, -0.5, 1e-12);
  const sm::robot::PlanarVelocity slow = sm::saturate({0.01, 0.0, 0.0}, {0.022, 0.04, 0.106});
  EXPECT_EQ(slow.vx, 0.01);
}

TEST(WalkLaw, AnIdealWalkerStopsWithinTheTolerancesFromRandomStarts) {
  const sm::WalkLaw law;
  const sm::StopTolerances tol;
  const sm::robot::PlanarVelocity v{0.022, 0.04, 0.106};
  const sm::EgoLocation desired{0.35, 0.0, 0.3, 0.0};
  for (const double delay : {0.3, 1.7}) {  // one step per perception delay (002 §5)
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int start = 0; start < 20; ++start) {
      // The object's face at the world origin, inward normal +x; the walker 0.6 – 1.1 m away.
      double x = -0.85 + 0.25 * u(rng), y = 0.25 * u(rng), yaw = std::atan2(-y, -x) + 0.3 * u(rng);
      bool stopped = false;
      int steps = 0;
      for (; steps < 3000 && !stopped; ++steps) {
        const double c = std::cos(yaw), s = std::sin(yaw);
        const double ox = c * (-x) + s * (-y), oy = -s * (-x) + c * (-y);
        const sm::EgoLocation seen{std::hypot(ox, oy), std::atan2(oy, ox), 0.3, std::remainder(-yaw, 2 * kPi)};
        const sm::ApproachError e = sm::approach_error(seen, desired);
        if (tol.holds(seen, desired)) {
          stopped = true;
          break;
        }
        const sm::PlanarMotion m = law.step(e, v, delay);
        x += c * m.dx - s * m.dy;
        y += s * m.dx + c * m.dy;
        yaw += m.dyaw;
      }
      SCOPED_TRACE(::testing::Message() << "delay " << delay << " start " << start);
      ASSERT_TRUE(stopped);
      EXPECT_LT(steps * delay, 200.0);  // s of walking
      EXPECT_LT(std::abs(x + 0.35), tol.rho);
      EXPECT_LT(std::abs(y), tol.theta * 0.35 + 0.01);
      EXPECT_LT(std::abs(std::remainder(yaw, 2 * kPi)), tol.phi);
    }
  }
}

TEST(WalkLaw, StepsNeverOvershoot) {
  const sm::WalkLaw law;
  const sm::robot::PlanarVelocity v{0.022, 0.04, 0.106};
  // Near the goal a 1.7 s step at the saturated velocity would go 6.8 cm sideways; it goes 3 cm.
  const sm::PlanarMotion d = law.step({0.03, 1.5, 0.02}, v, 1.7);
  EXPECT_NEAR(std::hypot(d.dx, d.dy), 0.03, 1e-12);
  EXPECT_LE(std::abs(d.dyaw), 0.02 + 1e-15);
  // Far away it is the saturated velocity times the duration.
  const sm::PlanarMotion far = law.step({1.0, 0.0, 0.0}, v, 1.0);
  EXPECT_NEAR(far.dx, 0.022, 1e-12);
  EXPECT_NEAR(far.dy, 0.0, 1e-12);
  SM_EXPECT_INVALID((void)law.step({0.1, 0, 0}, v, -1.0), "WalkLaw::step", "duration");
}

TEST(LookAt, IterationsCentreTheObject) {
  const sm::NeckCamera cam;
  const sm::LookAt look;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const sm::EgoLocation object{0.3 + 0.8 * (u(rng) + 1) / 2, 0.6 * u(rng), 0.25 + 0.1 * u(rng), 0.0};
    Eigen::Vector2d neck(0.3 * u(rng), 0.5 * u(rng));
    int iterations = 0;
    for (; iterations < 10; ++iterations) {
      const Eigen::Vector2d c = look.correction(cam, object, neck);
      if (look.converged(c)) break;
      neck += c;
    }
    SCOPED_TRACE(trial);
    EXPECT_LT(iterations, 4);  // 002: "convergence was obtained in few iterations"
    // The object is seen within the tolerance of the image centre, horizontally and vertically.
    const std::optional<cv::Point2d> px = cam.project(object.position(), neck);
    ASSERT_TRUE(px);
    EXPECT_LT(std::abs(std::atan((px->x - cam.cx) / cam.fx)), look.params().tolerance);
    EXPECT_LT(std::abs(std::atan((px->y - cam.cy) / cam.fy)), look.params().tolerance);
  }
  // The yaw correction is exact: an object to the left by 0.2 rad seen from the centre's vertical.
  const sm::EgoLocation ahead{1.0, 0.0, 0.48, 0.0};
  const Eigen::Vector2d c = look.correction(cam, ahead, Eigen::Vector2d(0.0, -0.2));
  EXPECT_NEAR(c[1], 0.2 + std::atan2(-0.05 * std::sin(-0.2), 1.0 - 0.05 * std::cos(-0.2)), 1e-12);
}

TEST(WalkLaw, BadInputThrows) {
  sm::WalkLaw::Params p;
  p.s1 = 10.0;  // the text's non-holonomic-far needs s1 < 0
  SM_EXPECT_INVALID(sm::WalkLaw{p}, "WalkLaw::Params::validate", "s1");
  p = sm::WalkLaw::Params();
  p.k3 = -1.0;
  SM_EXPECT_INVALID(sm::WalkLaw{p}, "WalkLaw::Params::validate", "k");
  const sm::WalkLaw law;
  SM_EXPECT_INVALID((void)law.command({-0.1, 0, 0}), "WalkLaw::command", "e.rho");
  SM_EXPECT_INVALID((void)law.command({0.1, std::nan(""), 0}), "WalkLaw::command", "e.theta");
  SM_EXPECT_INVALID((void)sm::saturate({0, 0, 0}, {0, 1, 1}), "saturate", "limit.vx");
  const sm::LookAt look;
  const sm::NeckCamera cam;
  SM_EXPECT_INVALID((void)look.correction(cam, {0.05, 0.0, 0.3, 0.0}, Eigen::Vector2d::Zero()), "LookAt::correction", "object");
  SM_EXPECT_INVALID((void)look.correction(cam, {1.0, 0.0, 0.3, 0.0}, Eigen::Vector2d(std::nan(""), 0)), "LookAt::correction", "neck");
  sm::LookAt::Params lp;
  lp.tolerance = 0.0;
  SM_EXPECT_INVALID(sm::LookAt{lp}, "LookAt::Params::validate", "tolerance");
  sm::StopTolerances t;
  t.theta = 0.0;
  SM_EXPECT_INVALID(t.validate(), "StopTolerances::validate", "theta");
  sm::DeliberationParams d;
  d.min_p_d = 1.5;
  SM_EXPECT_INVALID(d.validate(), "DeliberationParams::validate", "min_p_d");
}

TEST(Deliberation, ActsOnlyWhenConfident) {
  sm::DeliberationParams p;
  EXPECT_TRUE(sm::confident({0, 0.61, 0.21}, p));
  EXPECT_FALSE(sm::confident({0, 0.6, 0.5}, p));   // p_o must exceed 0.6
  EXPECT_FALSE(sm::confident({0, 0.9, 0.2}, p));   // p_d must exceed 0.2
  p.enabled = false;
  EXPECT_TRUE(sm::confident({0, 0.1, 0.0}, p));
  const sm::StopTolerances tol;
  const sm::EgoLocation goal{0.35, 0.0, 0.3, 0.0};
  EXPECT_TRUE(tol.holds({0.399, -0.039, 0.3, 0.099}, goal));
  EXPECT_FALSE(tol.holds({0.40, 0.0, 0.3, 0.0}, goal));
  EXPECT_FALSE(tol.holds({0.35, 0.04, 0.3, 0.0}, goal));
  EXPECT_FALSE(tol.holds({0.35, 0.0, 0.3, -0.11}, goal));
  EXPECT_TRUE(tol.holds({0.35, 0.0, 0.3, 2 * kPi - 0.05}, goal));  // angles wrap
}
