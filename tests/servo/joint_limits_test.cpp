// Joint-limit avoidance (001 eq. 9) against its closed form, its direction, saturation, and
// bad input.
#include "servo_test_support.hpp"

#include <sensorimotor/servo/joint_limits.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace servo = sensorimotor::servo;

namespace {

using sensorimotor::test::vec;

}  // namespace

TEST(JointLimitAvoidance, EqualsTheClosedFormAndPointsTowardMidRange) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> lo(-2.0, 0.0), width(0.2, 3.0), unit(0.0, 1.0);
  const double K = 0.3;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd q_min(7), q_max(7), q(7);
    for (int i = 0; i < 7; ++i) {
      q_min[i] = lo(rng);
      q_max[i] = q_min[i] + width(rng);
      q[i] = q_min[i] + unit(rng) * (q_max[i] - q_min[i]);
    }
    const Eigen::VectorXd q_n = servo::joint_limit_avoidance(q, q_min, q_max, K);
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (q_min[i] + q_max[i]);
      const double expected = -K * std::tan(3.0 * (q[i] - mid) / (q_max[i] - q_min[i]));
      EXPECT_NEAR(q_n[i], expected, 1e-12 * (1.0 + std::abs(expected)));
      EXPECT_GT(q_n[i] * (mid - q[i]), 0.0) << "joint " << i << " is not driven toward mid-range";
    }
  }
  // At mid-range exactly: zero; at the limits: K tan(1.5) pointing inward.
  const Eigen::VectorXd q_min = vec({-1.0, 0.0}), q_max = vec({1.0, 2.0});
  EXPECT_EQ(servo::joint_limit_avoidance(vec({0.0, 1.0}), q_min, q_max, K).norm(), 0.0);
  const Eigen::VectorXd at_max = servo::joint_limit_avoidance(q_max, q_min, q_max, K);
  const Eigen::VectorXd at_min = servo::joint_limit_avoidance(q_min, q_min, q_max, K);
  EXPECT_NEAR(at_max[0], -K * std::tan(1.5), 1e-12);
  EXPECT_NEAR(at_min[1], K * std::tan(1.5), 1e-12);
}

TEST(JointLimitAvoidance, SaturatesBeyondTheLimitsAndNeverGivesInf) {
  const Eigen::VectorXd q_min = vec({-1.0}), q_max = vec({1.0});
  const double K = 1.0;
  const double at_limit = servo::joint_limit_avoidance(q_max, q_min, q_max, K)[0];
  // The printed formula's pole: q − mid = (π/6) range = 1.0472 here, just past the limit.
  for (double q : {1.0 + 1e-9, 1.0471975511965976, 1.05, 2.0, 1e6, 1e300}) {
    const double q_n = servo::joint_limit_avoidance(vec({q}), q_min, q_max, K)[0];
    EXPECT_TRUE(std::isfinite(q_n)) << q;
    EXPECT_EQ(q_n, at_limit) << q;
    EXPECT_LT(q_n, 0.0) << q;
    const double q_n_low = servo::joint_limit_avoidance(vec({-q}), q_min, q_max, K)[0];
    EXPECT_EQ(q_n_low, -at_limit) << -q;
  }
  // Monotone decreasing across the range (no sign change besides mid-range).
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 200; ++k) {
    const double q = -1.0 + 0.01 * k;
    const double q_n = servo::joint_limit_avoidance(vec({q}), q_min, q_max, K)[0];
    EXPECT_LT(q_n, previous);
    previous = q_n;
  }
}

TEST(JointLimitAvoidance, WritesIntoAGivenVector) {
  const Eigen::VectorXd q_min = vec({-1.0, -2.0, 0.0}), q_max = vec({1.0, 2.0, 1.0}), q = vec({0.5, -1.0, 0.9});
  servo::JointVector out(3);
  servo::joint_limit_avoidance(q, q_min, q_max, 0.5, out);
  EXPECT_LE((out - servo::joint_limit_avoidance(q, q_min, q_max, 0.5)).norm(), 0.0);
}

TEST(JointLimitAvoidance, RejectsBadInput) {
  const Eigen::VectorXd q_min = vec({-1.0, -1.0}), q_max = vec({1.0, 1.0}), q = vec({0.0, 0.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(vec({0.0}), q_min, q_max, 1.0), "joint_limit_avoidance", "q_min",
                    "1 elements");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, vec({1.0}), 1.0), "joint_limit_avoidance", "q_max");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(Eigen::VectorXd(), Eigen::VectorXd(), Eigen::VectorXd(), 1.0),
                    "joint_limit_avoidance", "q.size()");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(vec({nan, 0.0}), q_min, q_max, 1.0), "joint_limit_avoidance", "q",
                    "finite");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, vec({-1.0, nan}), q_max, 1.0), "joint_limit_avoidance", "q_min");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, vec({1.0, -1.0}), 1.0), "joint_limit_avoidance",
                    "q_min[1]", "< q_max");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, vec({1.0, -2.0}), 1.0), "joint_limit_avoidance",
                    "q_min[1]");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, q_max, -0.1), "joint_limit_avoidance", "gain");
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, q_max, nan), "joint_limit_avoidance", "gain");
  Eigen::VectorXd out(3);
  SM_EXPECT_INVALID((void)servo::joint_limit_avoidance(q, q_min, q_max, 1.0, out), "joint_limit_avoidance", "q_n");
}
