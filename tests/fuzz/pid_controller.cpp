// Fuzz target: sensorimotor::PidController (motor/pid_controller.hpp).
//
// Fuzzed gains, limits and windows (wrong sizes, negative, NaN, absurd windows), then a
// sequence of update() calls with targets and measurements of any size and value, and
// resets. Contract: construction throws exactly on invalid Params; update throws exactly on a
// wrong size, a non-finite element or an overflowing target − measured (and then changes
// nothing); otherwise the command equals
// eq. (9)-(10) recomputed from a model of the last W errors, clamped to ±max_velocity, and is
// never NaN; error_sum() is the sum of the window.

#include "fuzz_support.hpp"

#include <sensorimotor/motor/pid_controller.hpp>

#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>

namespace fz = sensorimotor::fuzz;
using sensorimotor::PidController;

namespace {

bool params_valid(const PidController::Params& p) {
  const Eigen::Index n = p.kp.size();
  if (n < 1 || p.ki.size() != n || p.kd.size() != n || p.max_velocity.size() != n || p.integral_window < 1) return false;
  if (p.integral_window > PidController::Params::max_window_elements / static_cast<std::size_t>(n)) return false;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (double g : {p.kp[i], p.ki[i], p.kd[i]}) {
      if (!std::isfinite(g) || g < 0.0) return false;
    }
    if (!(p.max_velocity[i] > 0.0)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const Eigen::Index n = in.integer(0, 6);
  PidController::Params p;
  p.kp = in.vector(in.size_like(n), 0.0, 5.0);
  p.ki = in.vector(in.size_like(n), 0.0, 1.0);
  p.kd = in.vector(in.size_like(n), 0.0, 2.0);
  p.max_velocity = in.vector(in.size_like(n), 0.0, 3.0);
  if (in.chance(32)) p.max_velocity.setConstant(std::numeric_limits<double>::infinity());
  p.integral_window = in.count_size(1, 8);
  if (params_valid(p) && p.integral_window > 4096) {
    // Valid but slow to build (a ring of up to 1e7 errors): validate() only, to keep exec/s high.
    fz::require(fz::attempt([&] { p.validate(); }), "Params::validate accepts valid Params");
    return 0;
  }
  std::optional<PidController> pid;
  const bool constructed = fz::attempt([&] { pid.emplace(p); }, {"PidController::Params::validate"});
  fz::require(constructed == params_valid(p), "PidController(params) throws exactly on invalid Params");
  if (!constructed) return 0;
  const Eigen::Index joints = p.kp.size();  // (size_like() may have given every vector another size)
  fz::require(pid->joints() == joints && pid->command().size() == joints && pid->command().isZero(),
              "a new controller has a zero command of the joints' size");

  std::deque<Eigen::VectorXd> errors;  // the model: the last W errors, oldest first
  std::optional<Eigen::VectorXd> previous;
  const int steps = in.integer(1, 40);
  const double scale = in.pick<double>({1.0, 1e-3, 1e3, 1e150, 1e300});
  for (int k = 0; k < steps && !in.empty(); ++k) {
    if (in.chance(6)) {
      pid->reset();
      errors.clear();
      previous.reset();
      fz::require(pid->command().isZero() && pid->error_sum().isZero(), "reset() zeroes the command and the sum");
      continue;
    }
    const Eigen::VectorXd target = scale * in.vector(in.size_like(joints), -1.0, 1.0);
    const Eigen::VectorXd measured = scale * in.vector(in.size_like(joints), -1.0, 1.0);
    const bool valid = target.size() == joints && measured.size() == joints && fz::all_finite(target) && fz::all_finite(measured) &&
                       fz::all_finite(target - measured);
    if (fz::verbose()) {
      for (Eigen::Index i = 0; i < target.size() && i < measured.size(); ++i) {
        std::fprintf(stderr, "update %d joint %ld: target %.17g measured %.17g\n", k, static_cast<long>(i), target[i], measured[i]);
      }
    }
    const Eigen::VectorXd before = pid->command();
    const Eigen::VectorXd* command = nullptr;
    const bool ok = fz::attempt([&] { command = &pid->update(target, measured); }, {"PidController::update"});
    fz::require(ok == valid, "update throws exactly on a wrong size or a non-finite element");
    if (!ok) {
      fz::require(pid->command() == before, "a rejected update changes nothing");
      continue;
    }
    fz::require(command == &pid->command(), "update returns command()");
    const Eigen::VectorXd e = target - measured;  // eq. (10)
    errors.push_back(e);
    if (errors.size() > p.integral_window) errors.pop_front();
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(joints), window_max = Eigen::VectorXd::Zero(joints);
    for (const Eigen::VectorXd& x : errors) sum += x, window_max = window_max.cwiseMax(x.cwiseAbs());
    for (Eigen::Index i = 0; i < joints; ++i) {
      const double c = (*command)[i];
      fz::require(!std::isnan(c), "the command is never NaN");
      fz::require(std::abs(c) <= p.max_velocity[i], "|command| <= max_velocity");
      // eq. (9) in long double (no overflow of finite terms), clamped.
      long double window_sum = 0.0L;
      for (const Eigen::VectorXd& x : errors) window_sum += x[i];
      const long double previous_e = previous ? (*previous)[i] : 0.0L;
      const long double derivative = previous ? e[i] - previous_e : 0.0L;
      const long double u = p.kp[i] * static_cast<long double>(e[i]) + p.ki[i] * window_sum + p.kd[i] * derivative;
      const long double limit = p.max_velocity[i];
      const long double expected = std::clamp(u, -limit, limit);
      const long double spread = static_cast<long double>(errors.size()) * window_max[i];
      const long double magnitude = std::abs(p.kp[i] * static_cast<long double>(e[i])) + p.ki[i] * spread +
                                    p.kd[i] * (std::abs(static_cast<long double>(e[i])) + std::abs(previous_e));
      // (Where the terms reach beyond double's range, their cancellation is rounding noise there.)
      if (std::isfinite(static_cast<double>(expected)) && magnitude < 1e300L) {
        fz::require(std::abs(static_cast<long double>(c) - expected) <= 1e-12L * (1.0L + magnitude),
                    "command = clamp(Kp e + Ki sum(e) + Kd (e - e'), +-max_velocity) (eq. 9)",
                    "command " + fz::text(c) + ", expected " + fz::text(static_cast<double>(expected)) + ", e " + fz::text(e[i]) +
                        ", kp " + fz::text(p.kp[i]) + ", ki " + fz::text(p.ki[i]) + ", kd " + fz::text(p.kd[i]) + ", W " +
                        std::to_string(errors.size()) + ", joint " + std::to_string(i) + ", lib sum " + fz::text(pid->error_sum()[i]) + ", sum " + fz::text(static_cast<double>(window_sum)) + ", derivative " + fz::text(static_cast<double>(derivative)) + ", vmax " + fz::text(p.max_velocity[i]));
      }
      if (std::isfinite(sum[i])) {
        fz::require(std::abs(pid->error_sum()[i] - sum[i]) <= 1e-12 * (1.0 + spread), "error_sum() = sum of the last W errors");
      }
    }
    previous = e;
  }
  return 0;
}
