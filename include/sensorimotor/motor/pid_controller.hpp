#pragma once
/// \file
/// PID velocity command from a position target (000 eq. 9-10).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace sensorimotor {

/// Per-joint PID that turns a position target into a saturated velocity command.
///
/// q̇^c(t) = K_p e(t) + K_i Σ_{τ=t−T_e}^{t} e(τ) + K_d (e(t) − e(t − Δt))   000 eq. (9)
/// e(t) = q^c(t) − q(t)                                                      000 eq. (10)
/// then each joint is clamped to ±max_velocity. As in eq. (9) the integral term is a plain sum
/// of the last W = integral_window errors, the current one included (T_e = W Δt, like
/// T_c = N_c Δt_c in Table II), NOT multiplied by Δt, and the derivative term is a plain
/// difference over one update, NOT divided by Δt. With positions in rad (or normalised
/// units) and velocities in rad/s, K_p, K_i and K_d are all in 1/s, and K_i, K_d depend on
/// the update period Δt: textbook continuous gains K_i^c, K_d^c give K_i = K_i^c Δt,
/// K_d = K_d^c / Δt. The first update after construction or reset() has no previous error:
/// its derivative term is zero. Element-wise over joints; allocates nothing after construction.
class PidController {
 public:
  /// Gains and limits, one element per joint. 000 gives no gain values: there are no
  /// defaults for them (use uniform() or fill the vectors).
  struct Params {
    Eigen::VectorXd kp;            ///< K_p, 1/s (>= 0).
    Eigen::VectorXd ki;            ///< K_i, 1/s per summed error (>= 0).
    Eigen::VectorXd kd;            ///< K_d, 1/s per error difference (>= 0).
    Eigen::VectorXd max_velocity;  ///< |q̇^c| bound per joint (> 0; +inf = none), rad/s.
    std::size_t integral_window = 5;  ///< W, errors summed (>= 1): 100 ms (Δt_mc) at Δt_mx = 20 ms, 000 Table II.

    /// Largest error ring, joints × W elements (80 MB).
    static constexpr std::size_t max_window_elements = 10000000;

    /// Every joint the same gains.
    static Params uniform(Eigen::Index joints, double kp, double ki, double kd, double max_velocity,
                          std::size_t integral_window = 5) {
      Params p;
      p.kp = Eigen::VectorXd::Constant(joints, kp);
      p.ki = Eigen::VectorXd::Constant(joints, ki);
      p.kd = Eigen::VectorXd::Constant(joints, kd);
      p.max_velocity = Eigen::VectorXd::Constant(joints, max_velocity);
      p.integral_window = integral_window;
      return p;
    }

    /// \throws InvalidArgument when there are no joints, the vectors differ in size, a gain is
    /// negative or not finite, a max_velocity is not > 0 (NaN included), or integral_window is 0
    /// or joints × integral_window exceeds max_window_elements.
    void validate() const {
      constexpr const char* f = "PidController::Params::validate";
      check::at_least(kp.size(), 1, f, "kp size");
      check::vector_size(ki, kp.size(), f, "ki");
      check::vector_size(kd, kp.size(), f, "kd");
      check::vector_size(max_velocity, kp.size(), f, "max_velocity");
      for (Eigen::Index i = 0; i < kp.size(); ++i) {
        check::non_negative(kp[i], f, "kp[" + std::to_string(i) + "]");
        check::non_negative(ki[i], f, "ki[" + std::to_string(i) + "]");
        check::non_negative(kd[i], f, "kd[" + std::to_string(i) + "]");
        if (!(max_velocity[i] > 0.0)) {
          check::fail(f, "max_velocity[" + std::to_string(i) + "]", "must be > 0", check::to_text(max_velocity[i]));
        }
      }
      const std::size_t most = max_window_elements / static_cast<std::size_t>(kp.size());
      if (integral_window < 1 || integral_window > most) {
        check::fail(f, "integral_window", "must be in [1, " + std::to_string(most) + "] for " + std::to_string(kp.size()) + " joints",
                    std::to_string(integral_window));
      }
    }
  };

  /// \throws InvalidArgument when `params` is invalid.
  explicit PidController(const Params& params)
      : params_((params.validate(), params)),
        errors_(Eigen::MatrixXd::Zero(params.kp.size(), static_cast<Eigen::Index>(params.integral_window))),
        previous_error_(Eigen::VectorXd::Zero(params.kp.size())),
        integral_(Eigen::VectorXd::Zero(params.kp.size())),
        command_(Eigen::VectorXd::Zero(params.kp.size())) {}

  /// One control step: the velocity command of eq. (9) for target q^c and measured q,
  /// saturated. Returns a reference to the internal command (valid until the next call).
  /// \throws InvalidArgument when a vector has the wrong size or a non-finite element, or when
  /// target − measured overflows.
  const Eigen::VectorXd& update(const Eigen::VectorXd& target, const Eigen::VectorXd& measured) {
    constexpr const char* f = "PidController::update";
    check::vector_size(target, joints(), f, "target");
    check::vector_size(measured, joints(), f, "measured");
    check::finite(target, f, "target");
    check::finite(measured, f, "measured");
    for (Eigen::Index i = 0; i < joints(); ++i) {  // finite inputs whose difference overflows
      if (!std::isfinite(target[i] - measured[i])) {
        check::fail(f, "target - measured", "must be finite", check::to_text(target[i] - measured[i]) + " at index " + std::to_string(i));
      }
    }
    const Eigen::Index w = errors_.cols();
    errors_.col(next_) = target - measured;  // eq. (10)
    next_ = next_ + 1 == w ? 0 : next_ + 1;
    if (count_ < w) ++count_;
    const Eigen::Index current = next_ == 0 ? w - 1 : next_ - 1;
    for (Eigen::Index i = 0; i < joints(); ++i) {
      double sum = 0.0;  // Σ of the last W errors, recomputed from the ring (no drift)
      for (Eigen::Index c = 0; c < count_; ++c) sum += errors_(i, c);
      const double e = errors_(i, current);
      const double derivative = has_previous_ ? e - previous_error_[i] : 0.0;
      const double u = params_.kp[i] * e + params_.ki[i] * sum + params_.kd[i] * derivative;  // eq. (9)
      if (std::isfinite(u)) {
        integral_[i] = sum;
        command_[i] = std::clamp(u, -params_.max_velocity[i], params_.max_velocity[i]);
      } else {
        // Huge errors or gains overflow double (Inf − Inf = NaN): eq. (9) again in long double,
        // where sums and products of finite doubles cannot overflow, then saturated.
        long double wide_sum = 0.0L;
        for (Eigen::Index c = 0; c < count_; ++c) wide_sum += errors_(i, c);
        const long double wide_derivative = has_previous_ ? static_cast<long double>(e) - previous_error_[i] : 0.0L;
        const long double wide_u = static_cast<long double>(params_.kp[i]) * e + static_cast<long double>(params_.ki[i]) * wide_sum +
                                   static_cast<long double>(params_.kd[i]) * wide_derivative;
        const long double limit = params_.max_velocity[i];
        integral_[i] = static_cast<double>(wide_sum);
        command_[i] = static_cast<double>(std::clamp(wide_u, -limit, limit));
      }
      previous_error_[i] = e;
    }
    has_previous_ = true;
    return command_;
  }

  /// The same, written into the caller-owned `command` (resized to joints(); no allocation
  /// when it has that size).
  /// \throws InvalidArgument as update(); `command` is then unchanged.
  void update(const Eigen::VectorXd& target, const Eigen::VectorXd& measured, Eigen::VectorXd& command) {
    command = update(target, measured);
  }

  /// Forgets the error history.
  void reset() {
    errors_.setZero();
    previous_error_.setZero();
    integral_.setZero();
    command_.setZero();
    next_ = count_ = 0;
    has_previous_ = false;
  }

  /// The last command (zero before the first update).
  [[nodiscard]] const Eigen::VectorXd& command() const { return command_; }
  /// Σ of the errors in the window after the last update (the integral term's sum).
  [[nodiscard]] const Eigen::VectorXd& error_sum() const { return integral_; }
  [[nodiscard]] Eigen::Index joints() const { return params_.kp.size(); }
  [[nodiscard]] const Params& params() const { return params_; }

 private:
  Params params_;
  Eigen::MatrixXd errors_;  // joints x W ring of e(τ)
  Eigen::VectorXd previous_error_, integral_, command_;
  Eigen::Index next_ = 0, count_ = 0;
  bool has_previous_ = false;
};

}  // namespace sensorimotor
