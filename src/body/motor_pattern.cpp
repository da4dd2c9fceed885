#include <sensorimotor/body/motor_pattern.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/motor/joint_range.hpp>

#include <algorithm>
#include <cmath>

namespace sensorimotor {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check_normalised(const Eigen::VectorXd& v, const char* f, const char* name) {
  check::at_least(v.size(), 1, f, std::string(name) + ".size()");
  for (Eigen::Index i = 0; i < v.size(); ++i) check::in_range(v[i], -1.0, 1.0, f, std::string(name) + "[" + std::to_string(i) + "]");
}

void check_limit_pair(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, Eigen::Index n, const char* f, const char* lo_name,
                  const char* hi_name) {
  check::vector_size(lo, n, f, lo_name);
  check::vector_size(hi, n, f, hi_name);
  check::finite(lo, f, lo_name);
  check::finite(hi, f, hi_name);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(lo[i] < hi[i])) {
      check::fail(f, std::string(lo_name) + "[" + std::to_string(i) + "]", "must be < " + std::string(hi_name) + " = " + check::to_text(hi[i]),
                  check::to_text(lo[i]));
    }
  }
}

}  // namespace

void PeriodicPattern::Params::validate() const {
  constexpr const char* f = "PeriodicPattern::Params::validate";
  check::positive(period, f, "period");
  check::positive(amplitude, f, "amplitude");
  check_normalised(head_home, f, "head_home");
  check_normalised(arm_home, f, "arm_home");
  if (!arm_active.empty() && static_cast<Eigen::Index>(arm_active.size()) != arm_home.size()) {
    check::fail(f, "arm_active", "must be empty or have " + std::to_string(arm_home.size()) + " elements",
                std::to_string(arm_active.size()) + " elements");
  }
}

PeriodicPattern::PeriodicPattern(const Params& params) : params_((params.validate(), params)) {}

PostureTargets PeriodicPattern::targets(double t, const VisuomotorMemory& /*memory*/) {
  check::finite(t, "PeriodicPattern::targets", "t");
  const double s = std::sin(2.0 * kPi * t / params_.period);
  const double wave = params_.shape == Shape::sinusoidal ? s : (s >= 0.0 ? 1.0 : -1.0);
  PostureTargets out;
  out.head = params_.head_home;
  out.arm = params_.arm_home;
  for (Eigen::Index j = 0; j < out.arm.size(); ++j) {
    if (params_.arm_active.empty() || params_.arm_active[static_cast<std::size_t>(j)]) {
      out.arm[j] = std::clamp(out.arm[j] + params_.amplitude * wave, -1.0, 1.0);
    }
  }
  return out;
}

void BabblingPattern::Params::validate() const {
  constexpr const char* f = "BabblingPattern::Params::validate";
  babbling.validate();
  check::positive(arm_period, f, "arm_period");
  check::positive(head_period, f, "head_period");
  check_limit_pair(head_lower, head_upper, babbling.head_home.size(), f, "head_lower", "head_upper");
  check_limit_pair(arm_lower, arm_upper, babbling.arm_home.size(), f, "arm_lower", "arm_upper");
}

namespace {
BiasedBabbling::Params with_seed(BiasedBabbling::Params p, std::uint64_t seed) {
  p.seed = seed;
  return p;
}
}  // namespace

BabblingPattern::BabblingPattern(const Params& params)
    : params_((params.validate(), params)),
      arm_babbling_(with_seed(params.babbling, params.babbling.seed)),
      head_babbling_(with_seed(params.babbling, params.babbling.seed * 0x9E3779B97F4A7C15ULL + 1)) {
  current_.head = params_.babbling.head_home;
  current_.arm = params_.babbling.arm_home;
}

PostureTargets BabblingPattern::targets(double t, const VisuomotorMemory& memory) {
  check::finite(t, "BabblingPattern::targets", "t");
  if (params_.move_head && (!head_drawn_ || t - *head_drawn_ >= 0.5 * params_.head_period * (1.0 - 1e-9))) {
    current_.head = head_babbling_.next().head;
    head_drawn_ = t;
  }
  if (!arm_drawn_ || t - *arm_drawn_ >= 0.5 * params_.arm_period * (1.0 - 1e-9)) {
    // Body attraction (eq. 15–17): the arm posture remembered with the head posture nearest
    // the current head target.
    const Eigen::VectorXd head_target = current_.head;
    const BiasedBabbling::Recall recall = [&](const Eigen::VectorXd&) -> std::optional<Eigen::VectorXd> {
      if (memory.empty()) return std::nullopt;
      const auto arm = memory.recall_arm(denormalize(head_target, params_.head_lower, params_.head_upper));
      if (!arm) return std::nullopt;
      return normalize(*arm, params_.arm_lower, params_.arm_upper).cwiseMax(-1.0).cwiseMin(1.0);
    };
    const BabblingTarget drawn = arm_babbling_.next(recall);
    current_.arm = drawn.arm;
    current_.mode = drawn.mode;
    arm_drawn_ = t;
  }
  return current_;
}

}  // namespace sensorimotor
