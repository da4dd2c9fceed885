#include <sensorimotor/motor/joint_range.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sm = sensorimotor;

TEST(JointRange, LimitsMapToMinusOneAndOne) {
  const Eigen::Vector3d lo(-1.5, 0.0, -0.2), hi(0.5, 2.0, 0.2);
  EXPECT_TRUE(sm::normalize(lo, lo, hi).isApprox(Eigen::Vector3d::Constant(-1.0)));
  EXPECT_TRUE(sm::normalize(hi, lo, hi).isApprox(Eigen::Vector3d::Constant(1.0)));
  EXPECT_TRUE(sm::normalize(0.5 * (lo + hi), lo, hi).isZero(1e-15));
  // A quarter of the way: −0.5; outside the limits: outside [−1, 1], no clamping.
  const Eigen::Vector3d quarter = lo + 0.25 * (hi - lo), beyond = hi + 0.5 * (hi - lo);
  EXPECT_TRUE(sm::normalize(quarter, lo, hi).isApprox(Eigen::Vector3d::Constant(-0.5)));
  EXPECT_TRUE(sm::normalize(beyond, lo, hi).isApprox(Eigen::Vector3d::Constant(2.0)));
  EXPECT_TRUE(sm::denormalize(Eigen::Vector3d::Constant(-1.0), lo, hi).isApprox(lo));
  EXPECT_TRUE(sm::denormalize(Eigen::Vector3d::Constant(1.0), lo, hi).isApprox(hi));
}

TEST(JointRange, RoundTrip) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(-3.0, 3.0);
  for (int k = 0; k < 1000; ++k) {
    Eigen::VectorXd lo(4), hi(4), q(4);
    for (int i = 0; i < 4; ++i) {
      lo[i] = unit(rng);
      hi[i] = lo[i] + 0.01 + std::abs(unit(rng));
      q[i] = unit(rng);
    }
    EXPECT_TRUE(sm::denormalize(sm::normalize(q, lo, hi), lo, hi).isApprox(q, 1e-12));
  }
}

TEST(JointRange, BadInputThrows) {
  const Eigen::Vector2d lo(-1, -1), hi(1, 1), q(0, 0);
  SM_EXPECT_INVALID(sm::normalize(Eigen::Vector3d::Zero(), lo, hi), "normalize", "q_min", "must have 3 elements");
  SM_EXPECT_INVALID(sm::normalize(q, lo, Eigen::Vector3d::Ones()), "normalize", "q_max");
  SM_EXPECT_INVALID(sm::normalize(Eigen::Vector2d(NAN, 0), lo, hi), "normalize", "q must be finite");
  SM_EXPECT_INVALID(sm::normalize(q, Eigen::Vector2d(-1, INFINITY), hi), "normalize", "q_min");
  SM_EXPECT_INVALID(sm::normalize(q, Eigen::Vector2d(-1, 1), hi), "normalize", "q_min", "must be < q_max",
                    "at index 1");
  SM_EXPECT_INVALID(sm::denormalize(q, hi, lo), "denormalize", "q_min");
  SM_EXPECT_INVALID(sm::denormalize(Eigen::Vector2d(0, NAN), lo, hi), "denormalize", "n must be finite");
  SM_EXPECT_INVALID(sm::denormalize(q, lo, Eigen::Vector2d(1, NAN)), "denormalize", "q_max");
}
