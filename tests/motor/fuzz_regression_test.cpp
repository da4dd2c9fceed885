// Regression tests of what tests/fuzz found in the motor module (docs/fuzzing.md).

#include <sensorimotor/motor.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>

namespace sm = sensorimotor;
using sm::test::vec;

// fuzz_pid_controller: integral_window = 2^40 passed validate() and failed to allocate its
// error ring (std::bad_alloc); SIZE_MAX was reported as "-1".
TEST(FuzzRegression, PidIntegralWindowIsBounded) {
  using P = sm::PidController::Params;
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1.0, 0.1, 0.0, 1.0, std::size_t{1} << 40)),
                    "PidController::Params::validate", "integral_window", "5000000");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1.0, 0.1, 0.0, 1.0, std::numeric_limits<std::size_t>::max())),
                    "PidController::Params::validate", "integral_window", "got 18446744073709551615");
  EXPECT_NO_THROW(sm::PidController(P::uniform(2, 1.0, 0.1, 0.0, 1.0, 5000000)));
}

// fuzz_pid_controller: finite errors near 1e308 made K_p e = +Inf and K_d Δe = −Inf in double,
// so the command was NaN (clamp passes NaN through).
TEST(FuzzRegression, PidCommandIsNeverNaN) {
  sm::PidController pid(sm::PidController::Params::uniform(1, 10.0, 0.0, 10.0, 1.0));
  (void)pid.update(vec({1.7e308}), vec({0.0}));
  const Eigen::VectorXd& u = pid.update(vec({1e308}), vec({0.0}));  // 10 · 1e308 − 10 · 7e307 = 3e308 > 1
  EXPECT_EQ(u[0], 1.0);
  sm::PidController pi(sm::PidController::Params::uniform(1, 0.0, 0.0, 0.0, 1.0));
  (void)pi.update(vec({1.7e308}), vec({0.0}));
  EXPECT_EQ(pi.update(vec({1.7e308}), vec({0.0}))[0], 0.0);  // K_i = 0 times an infinite sum was NaN
}

// fuzz_pid_controller: target − measured of finite values overflowed to Inf and was stored.
TEST(FuzzRegression, PidRejectsAnOverflowingError) {
  sm::PidController pid(sm::PidController::Params::uniform(1, 1.0, 0.0, 0.0, 1.0));
  SM_EXPECT_INVALID((void)pid.update(vec({1.7e308}), vec({-1.7e308})), "PidController::update", "target - measured");
  EXPECT_EQ(pid.command()[0], 0.0);
}

// fuzz_joint_range: limits near ±1e308 have a range that overflows in double: normalize gave
// −1 for mid-range and denormalize Inf.
TEST(FuzzRegression, JointRangeNearTheLimitsOfDouble) {
  EXPECT_EQ(sm::normalize(vec({0.0}), vec({-1.5e308}), vec({1.5e308}))[0], 0.0);
  EXPECT_EQ(sm::denormalize(vec({0.5}), vec({-1.5e308}), vec({1.5e308}))[0], 0.75e308);
  // A result beyond double's range is an error, not Inf.
  SM_EXPECT_INVALID((void)sm::normalize(vec({1e308}), vec({0.0}), vec({1e-300})), "normalize", "q", "finite");
  SM_EXPECT_INVALID((void)sm::denormalize(vec({1e300}), vec({0.0}), vec({1e300})), "denormalize", "n", "finite");
}

// fuzz_biased_babbling: after a recall wrote an arm posture of the wrong size (rejected), the
// next recall received that wrong-sized vector instead of one of arm_home's size.
TEST(FuzzRegression, BabblingRecallAlwaysGetsAnArmSizedVector) {
  sm::BiasedBabbling::Params p;
  p.head_home = vec({0.0, 0.0});
  p.arm_home = vec({0.1, 0.2, 0.3});
  p.attraction_rate = 1.0;
  sm::BiasedBabbling babbling(p);
  const sm::BiasedBabbling::Recall wrong = [](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm.resize(1);
    return true;
  };
  SM_EXPECT_INVALID((void)babbling.next(wrong), "BiasedBabbling::next", "recall result");
  Eigen::Index seen = -1;
  const sm::BiasedBabbling::Recall right = [&](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    seen = arm.size();
    arm.setConstant(0.5);
    return true;
  };
  const sm::BabblingTarget& t = babbling.next(right);
  EXPECT_EQ(seen, 3);
  EXPECT_EQ(t.mode, sm::BabblingMode::local);
}
