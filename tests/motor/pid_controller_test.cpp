#include "allocation_counter.hpp"

#include <sensorimotor/motor.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <random>

namespace sm = sensorimotor;

TEST(PidController, ProportionalOnAnIntegratorIsGeometric) {
  // Plant q̇ = u (a velocity-controlled joint), Euler at Δt: with K_i = K_d = 0 the error is
  // e_k = e_0 (1 − K_p Δt)^k exactly.
  const double dt = 0.02, kp = 5.0;
  sm::PidController pid(sm::PidController::Params::uniform(2, kp, 0.0, 0.0, 1e9));
  Eigen::Vector2d q(0.0, 1.0);
  const Eigen::Vector2d target(0.5, -0.5);
  const Eigen::Vector2d e0 = target - q;
  for (int k = 1; k <= 200; ++k) {
    q += dt * pid.update(target, q);
    const Eigen::Vector2d e = target - q;
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(e[i], e0[i] * std::pow(1.0 - kp * dt, k), 1e-12) << "k " << k;
  }
}

TEST(PidController, SaturationGivesAConstantSpeedRamp) {
  const double dt = 0.01, vmax = 0.5;
  sm::PidController pid(sm::PidController::Params::uniform(1, 100.0, 0.0, 0.0, vmax));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(1, 1.0);
  for (int k = 1; k <= 150; ++k) {
    const Eigen::VectorXd& u = pid.update(target, q);
    ASSERT_EQ(u[0], vmax);  // K_p e >= 100 · 0.25 > vmax while e >= 0.25
    q += dt * u;
    EXPECT_NEAR(q[0], vmax * dt * k, 1e-12);
  }
  // And symmetric below.
  const Eigen::VectorXd& u = pid.update(-target, q);
  EXPECT_EQ(u[0], -vmax);
}

TEST(PidController, TermsAreEq9WithAWindowedSum) {
  // Random targets and measurements: the command must equal eq. (9) computed from a naive
  // history — plain sum of the last W errors, plain one-step difference — then clamped.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  sm::PidController::Params p;
  p.kp = Eigen::Vector3d(1.5, 0.0, 3.0);
  p.ki = Eigen::Vector3d(0.2, 0.7, 0.0);
  p.kd = Eigen::Vector3d(0.0, 2.0, 0.4);
  p.max_velocity = Eigen::Vector3d(2.0, 0.8, std::numeric_limits<double>::infinity());
  p.integral_window = 4;
  sm::PidController pid(p);
  std::deque<Eigen::Vector3d> history;
  for (int k = 0; k < 300; ++k) {
    if (k == 150) {
      pid.reset();
      history.clear();
    }
    const Eigen::Vector3d target(unit(rng), unit(rng), unit(rng)), measured(unit(rng), unit(rng), unit(rng));
    history.push_back(target - measured);  // eq. (10)
    const Eigen::VectorXd& u = pid.update(target, measured);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t j = history.size() > 4 ? history.size() - 4 : 0; j < history.size(); ++j) sum += history[j];
    const Eigen::Vector3d diff = history.size() >= 2 ? Eigen::Vector3d(history.back() - history[history.size() - 2])
                                                     : Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const double raw = p.kp[i] * history.back()[i] + p.ki[i] * sum[i] + p.kd[i] * diff[i];
      EXPECT_NEAR(u[i], std::clamp(raw, -p.max_velocity[i], p.max_velocity[i]), 1e-12) << "k " << k << " joint " << i;
      EXPECT_NEAR(pid.error_sum()[i], sum[i], 1e-12);
    }
    EXPECT_EQ(pid.command(), u);
  }
}

namespace {

// The joint's speed follows the command through a first-order lag (τ = 50 ms) and the
// position integrates it minus a constant disturbance speed; the controller runs at 000's
// execution interval Δt = 20 ms, the plant by Euler at 1 ms inside it.
struct StepResponse {
  double final_q = 0.0, overshoot = 0.0, settle_time_s = -1.0;
};

StepResponse step_response(sm::PidController& pid, double target, double disturbance, double seconds) {
  const double dt = 0.02, tau = 0.05, sub = 0.001;
  StepResponse r;
  double q = 0.0, v = 0.0;
  Eigen::VectorXd tq = Eigen::VectorXd::Constant(1, target), mq(1);
  for (int k = 0; k < static_cast<int>(seconds / dt + 0.5); ++k) {
    mq[0] = q;
    const double u = pid.update(tq, mq)[0];
    for (int s = 0; s < 20; ++s) {
      v += sub * (u - v) / tau;
      q += sub * (v - disturbance);
    }
    r.overshoot = std::max(r.overshoot, q - target);
    const bool inside = std::abs(q - target) <= 0.02 * std::abs(target);
    if (inside && r.settle_time_s < 0) r.settle_time_s = (k + 1) * dt;
    if (!inside) r.settle_time_s = -1.0;
  }
  r.final_q = q;
  return r;
}

}  // namespace

TEST(PidController, StepResponseSettlesOnAFirstOrderMotor) {
  sm::PidController pid(sm::PidController::Params::uniform(1, 4.0, 0.1, 0.5, 3.0, 5));
  const StepResponse r = step_response(pid, 0.6, 0.0, 10.0);
  EXPECT_GT(r.settle_time_s, 0.0);  // inside ±2 % from then on
  EXPECT_LT(r.settle_time_s, 2.0);
  EXPECT_LT(r.overshoot, 0.1 * 0.6);
  EXPECT_NEAR(r.final_q, 0.6, 1e-6);
}

TEST(PidController, WindowedIntegralLeavesTheClosedFormOffsetUnderDisturbance) {
  // Eq. (9) sums only the last W errors: at a steady error e the command is
  // (K_p + W K_i) e, so a constant disturbance speed d leaves e = d / (K_p + W K_i) — unlike
  // a full integral. The simulated loop must land exactly there.
  const double kp = 4.0, ki = 0.1, d = 0.05;
  const std::size_t w = 5;
  sm::PidController pid(sm::PidController::Params::uniform(1, kp, ki, 0.5, 3.0, w));
  const StepResponse r = step_response(pid, 0.6, d, 20.0);
  EXPECT_NEAR(0.6 - r.final_q, d / (kp + static_cast<double>(w) * ki), 1e-6);
}

TEST(PidController, BadInputThrows) {
  using P = sm::PidController::Params;
  const char* f = "PidController::Params::validate";
  SM_EXPECT_INVALID(sm::PidController(P{}), f, "kp size");
  P p = P::uniform(2, 1, 1, 1, 1);
  p.ki = Eigen::VectorXd::Zero(3);
  SM_EXPECT_INVALID(sm::PidController{p}, f, "ki", "must have 2 elements");
  p = P::uniform(2, 1, 1, 1, 1);
  p.kd = Eigen::VectorXd::Zero(1);
  SM_EXPECT_INVALID(sm::PidController{p}, f, "kd");
  p = P::uniform(2, 1, 1, 1, 1);
  p.max_velocity = Eigen::VectorXd::Zero(1);
  SM_EXPECT_INVALID(sm::PidController{p}, f, "max_velocity");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, -1, 0, 0, 1)), f, "kp[0]");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1, std::nan(""), 0, 1)), f, "ki[0]");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1, 0, -2, 1)), f, "kd[0]");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1, 0, 0, 0)), f, "max_velocity[0]", "must be > 0");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1, 0, 0, std::nan(""))), f, "max_velocity[0]");
  SM_EXPECT_INVALID(sm::PidController(P::uniform(2, 1, 0, 0, 1, 0)), f, "integral_window", "got 0");

  sm::PidController pid(P::uniform(2, 1, 0, 0, 1));
  const Eigen::VectorXd two = Eigen::VectorXd::Zero(2), three = Eigen::VectorXd::Zero(3);
  SM_EXPECT_INVALID(pid.update(three, two), "PidController::update", "target", "must have 2 elements");
  SM_EXPECT_INVALID(pid.update(two, three), "PidController::update", "measured");
  SM_EXPECT_INVALID(pid.update(Eigen::VectorXd::Constant(2, std::nan("")), two), "PidController::update", "target",
                    "finite");
  SM_EXPECT_INVALID(pid.update(two, Eigen::VectorXd::Constant(2, INFINITY)), "PidController::update", "measured");
}

// The command kept by copy or written into caller-owned storage survives the next update, and
// a step allocates nothing.
TEST(PidController, KeptCommandsSurviveAndStepsAllocateNothing) {
  sm::PidController pid(sm::PidController::Params::uniform(2, 2.0, 0.5, 0.1, 10.0));
  Eigen::VectorXd owned(2);
  using sm::test::vec;
  const Eigen::VectorXd target = vec({1.0, -1.0}), measured = vec({0.0, 0.0}), later = vec({0.9, -0.9});
  pid.update(target, measured, owned);
  const Eigen::VectorXd kept = pid.command();
  const Eigen::VectorXd first = owned;
  const std::size_t before = sm::test::allocation_count();
  for (int k = 0; k < 50; ++k) pid.update(target, later, owned);
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_EQ(kept, first);
  EXPECT_NE(owned, first);
  EXPECT_EQ(owned, pid.command());
  // eq. (9) on the first step: K_p e + K_i e (one error summed), no derivative.
  EXPECT_NEAR(first[0], 2.0 * 1.0 + 0.5 * 1.0, 1e-15);
  EXPECT_NEAR(first[1], -(2.0 + 0.5), 1e-15);
}
