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

PeriodicPattern::PeriodicPattern(const Params& params) : params_((params.validate(), params)) {
  current_.head = params_.head_home;
  current_.arm = params_.arm_home;
}

const PostureTargets& PeriodicPattern::targets(double t, const VisuomotorMemory& /*memory*/) {
  check::finite(t, "PeriodicPattern::targets", "t");
  // The phase by fmod (exact): t / T itself overflows to Inf (sin: NaN) for a huge t or tiny T.
  const double s = std::sin(2.0 * kPi * (std::fmod(t, params_.period) / params_.period));
  const double wave = params_.shape == Shape::sinusoidal ? s : (s >= 0.0 ? 1.0 : -1.0);
  PostureTargets& out = current_;
  out.head = params_.head_home;  // same sizes: no allocation
  out.arm = params_.arm_home;
  for (Eigen::Index j = 0; j < out.arm.size(); ++j) {
    if (params_.arm_active.empty() || params_.arm_active[static_cast<std::size_t>(j)]) {
      out.arm[j] = std::clamp(out.arm[j] + params_.amplitude * wave, -1.0, 1.0);
    }
  }
  return current_;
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
      head_babbling_(with_seed(params.babbling, params.babbling.seed * 0x9E3779B97F4A7C15ULL + 1)),
      head_q_(params_.babbling.head_home.size()),
      arm_q_(params_.babbling.arm_home.size()),
      recall_([this](const Eigen::VectorXd&, Eigen::VectorXd& arm_mean) { return recall(arm_mean); }) {
  current_.head = params_.babbling.head_home;
  current_.arm = params_.babbling.arm_home;
}

// The recall captures `this`: a copy gets one of its own.
BabblingPattern::BabblingPattern(const BabblingPattern& other)
    : params_(other.params_),
      arm_babbling_(other.arm_babbling_),
      head_babbling_(other.head_babbling_),
      arm_drawn_(other.arm_drawn_),
      head_drawn_(other.head_drawn_),
      current_(other.current_),
      head_q_(other.head_q_),
      arm_q_(other.arm_q_),
      recall_([this](const Eigen::VectorXd&, Eigen::VectorXd& arm_mean) { return recall(arm_mean); }) {}

BabblingPattern& BabblingPattern::operator=(const BabblingPattern& other) {
  if (this != &other) {
    params_ = other.params_;
    arm_babbling_ = other.arm_babbling_;
    head_babbling_ = other.head_babbling_;
    arm_drawn_ = other.arm_drawn_;
    head_drawn_ = other.head_drawn_;
    current_ = other.current_;
    head_q_ = other.head_q_;
    arm_q_ = other.arm_q_;
  }
  return *this;
}

// The head target is the head babbling's current one (current_.head), not the arm
// generator's own head draw that BiasedBabbling passes in.
bool BabblingPattern::recall(Eigen::VectorXd& arm_mean) {
  if (memory_ == nullptr || memory_->empty()) return false;
  denormalize(current_.head, params_.head_lower, params_.head_upper, head_q_);
  if (!memory_->recall_arm(head_q_, arm_q_)) return false;
  normalize(arm_q_, params_.arm_lower, params_.arm_upper, arm_mean);
  arm_mean = arm_mean.cwiseMax(-1.0).cwiseMin(1.0);
  return true;
}

const PostureTargets& BabblingPattern::targets(double t, const VisuomotorMemory& memory) {
  check::finite(t, "BabblingPattern::targets", "t");
  if (params_.move_head && (!head_drawn_ || t - *head_drawn_ >= 0.5 * params_.head_period * (1.0 - 1e-9))) {
    current_.head = head_babbling_.next().head;
    head_drawn_ = t;
  }
  if (!arm_drawn_ || t - *arm_drawn_ >= 0.5 * params_.arm_period * (1.0 - 1e-9)) {
    // Body attraction (eq. 15–17) through recall().
    memory_ = &memory;
    const BabblingTarget& drawn = arm_babbling_.next(recall_);
    memory_ = nullptr;
    current_.arm = drawn.arm;
    current_.mode = drawn.mode;
    arm_drawn_ = t;
  }
  return current_;
}

}  // namespace sensorimotor
