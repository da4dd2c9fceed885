// Fuzz target: sensorimotor::PidController (motor/pid_controller.hpp).
//
// Fuzzed gains, limits and windows (wrong sizes, negative, NaN, absurd windows), then a
// sequence of update() calls with targets and measurements of any size and value, and
// resets. Contract: construction throws exactly on invalid Params; update throws exactly on a
// wrong size or a non-finite element (and then changes nothing); otherwise the command equals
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
  std::optional<PidController> pid;
  const bool constructed = fz::attempt([&] { pid.emplace(p); }, {"PidController::Params::validate"});
  fz::require(constructed == params_valid(p), "PidController(params) throws exactly on invalid Params");
  if (!constructed) return 0;
  fz::require(pid->joints() == n && pid->command().size() == n && pid->command().isZero(),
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
    const Eigen::VectorXd target = scale * in.vector(in.size_like(n), -1.0, 1.0);
    const Eigen::VectorXd measured = scale * in.vector(in.size_like(n), -1.0, 1.0);
    const bool valid = target.size() == n && measured.size() == n && fz::all_finite(target) && fz::all_finite(measured);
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
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), window_max = Eigen::VectorXd::Zero(n);
    for (const Eigen::VectorXd& x : errors) sum += x, window_max = window_max.cwiseMax(x.cwiseAbs());
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = (*command)[i];
      fz::require(!std::isnan(c), "the command is never NaN");
      fz::require(std::abs(c) <= p.max_velocity[i], "|command| <= max_velocity");
      const double derivative = previous ? e[i] - (*previous)[i] : 0.0;
      const double u = p.kp[i] * e[i] + p.ki[i] * sum[i] + p.kd[i] * derivative;  // eq. (9)
      if (std::isfinite(u) && std::isfinite(sum[i])) {
        const double expected = std::clamp(u, -p.max_velocity[i], p.max_velocity[i]);
        const double spread = static_cast<double>(errors.size()) * window_max[i];
        const double magnitude = std::abs(p.kp[i] * e[i]) + p.ki[i] * spread + std::abs(p.kd[i] * derivative);
        fz::require(std::abs(c - expected) <= 1e-12 * (1.0 + magnitude),
                    "command = clamp(Kp e + Ki sum(e) + Kd (e - e'), +-max_velocity) (eq. 9)");
        fz::require(std::abs(pid->error_sum()[i] - sum[i]) <= 1e-12 * (1.0 + spread), "error_sum() = sum of the last W errors");
      }
    }
    previous = e;
  }
  return 0;
}
