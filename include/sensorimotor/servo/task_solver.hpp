#pragma once
/// \file
/// Generalised inverse and null-space projector of a task Jacobian from one SVD (001 eq. 7, 11).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sensorimotor::servo {

/// Redundancy resolution q̇ = J^# e + P z for an m×n task Jacobian J (001 eq. 7 and 11).
///
/// From the thin SVD J = Σ_i σ_i u_i v_iᵀ (i < min(m, n)): singular values σ_i <= the
/// threshold τ are treated as zero (their directions leave the task space; rank = number of
/// σ_i > τ). The retained ones are inverted with optional variable damping in a band ε > τ:
///
///   J^# = Σ_{σ_i > τ} f(σ_i) v_i u_iᵀ,  f(σ) = σ / (σ² + λ(σ)²),
///   λ(σ)² = λ_max² (1 − (σ/ε)²) for σ < ε, 0 otherwise,
///
/// so f is continuous (f(ε) = 1/ε, f → σ/λ_max² as σ → 0) and J^# is the Moore–Penrose
/// inverse wherever every σ_i >= ε. The projector is built from the same basis,
/// P = I − Σ_{σ_i > τ} v_i v_iᵀ, so it is symmetric, idempotent and J P = 0 up to the
/// dropped σ_i <= τ, with or without damping. Units are those of J and e (mixed rows are
/// allowed; τ, ε and λ_max are in the units of J).
class TaskSolver {
 public:
  struct Params {
    double singular_threshold = 1e-6;  ///< τ >= 0: σ <= τ (and any σ below DBL_MIN) counts as zero
    double damping_band = 0.0;         ///< ε: σ < ε is damped; 0 turns damping off, else ε > τ
    double max_damping = 0.0;          ///< λ_max > 0 when damping is on
    /// \throws InvalidArgument on a negative or non-finite value, ε <= τ with ε > 0, or
    ///         λ_max <= 0 with ε > 0.
    void validate() const;
  };

  /// Default Params.
  TaskSolver();
  /// \throws InvalidArgument when params are invalid.
  explicit TaskSolver(const Params& params);

  /// Decomposes J and returns q̇ = J^# e + P z (z empty: no secondary task).
  /// \param J m×n, 1 <= m <= kMaxTaskRows, 1 <= n <= kMaxJoints, finite.
  /// \param e size m, finite.  \param z size n or 0, finite.
  /// \throws InvalidArgument on a violation, or when a singular value or q̇ exceeds double's range.
  const JointVector& solve(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e,
                           const Eigen::Ref<const Eigen::VectorXd>& z);

  /// The last q̇.
  [[nodiscard]] const JointVector& dq() const { return dq_; }
  /// Number of σ_i > τ (and >= DBL_MIN) of the last J.
  [[nodiscard]] Eigen::Index rank() const { return rank_; }
  /// Smallest singular value (of min(m, n)) of the last J, dropped or not.
  [[nodiscard]] double sigma_min() const { return sigma_min_; }
  /// λ applied to the smallest retained singular value (0 when undamped or rank 0).
  [[nodiscard]] double damping() const { return damping_; }
  /// Singular values of the last J, decreasing (empty before the first solve()).
  [[nodiscard]] const TaskVector& singular_values() const { return sigma_; }
  /// J^# (n×m) of the last J, formed. \throws InvalidArgument before the first solve().
  [[nodiscard]] InverseMatrix pseudo_inverse() const;
  /// P (n×n) of the last J, formed. \throws InvalidArgument before the first solve().
  [[nodiscard]] JointMatrix null_space_projector() const;
  [[nodiscard]] const Params& params() const { return params_; }

 private:
  [[nodiscard]] double inverse_factor(double sigma) const;
  // σ > τ and σ >= DBL_MIN: a singular value the inverse uses.
  [[nodiscard]] bool kept(double sigma) const;

  Params params_;
  Eigen::JacobiSVD<TaskMatrix> svd_;
  TaskMatrix J_;
  TaskVector sigma_;
  TaskVector y_;
  JointVector dq_;
  Eigen::Index rank_ = 0;
  double sigma_min_ = 0.0;
  double damping_ = 0.0;
  bool solved_ = false;
};

// ---- implementation ----

inline void TaskSolver::Params::validate() const {
  constexpr const char* fn = "TaskSolver::Params::validate";
  check::non_negative(singular_threshold, fn, "singular_threshold");
  check::non_negative(damping_band, fn, "damping_band");
  check::non_negative(max_damping, fn, "max_damping");
  if (damping_band > 0.0) {
    if (!(damping_band > singular_threshold)) {
      check::fail(fn, "damping_band", "must be 0 (off) or > singular_threshold = " + check::to_text(singular_threshold),
                  check::to_text(damping_band));
    }
    if (!(max_damping > 0.0)) check::fail(fn, "max_damping", "must be > 0 when damping_band > 0", check::to_text(max_damping));
  }
}

inline TaskSolver::TaskSolver() : TaskSolver(Params()) {}

inline TaskSolver::TaskSolver(const Params& params) : params_(params), svd_(kMaxTaskRows, kMaxJoints, detail::kThinSvd) {
  params_.validate();
}

// A denormal σ (below DBL_MIN, possible with τ = 0) counts as dropped too: 1/σ overflows, so
// J^# would not be finite and 0 · Inf would make q̇ NaN even for e = 0.
inline bool TaskSolver::kept(double sigma) const {
  return sigma > params_.singular_threshold && sigma >= std::numeric_limits<double>::min();
}

inline double TaskSolver::inverse_factor(double sigma) const {
  const double band = params_.damping_band;
  if (band > 0.0 && sigma < band) {
    const double r = sigma / band;
    const double lambda2 = params_.max_damping * params_.max_damping * (1.0 - r * r);
    const double d = sigma * sigma + lambda2;
    if (d >= std::numeric_limits<double>::min()) return sigma / d;
    // σ² + λ² underflows (σ and λ near 1e-300): the same factor as 1 / (σ + λ²/σ), λ unsquared.
    const double lambda = params_.max_damping * std::sqrt(1.0 - r * r);
    return 1.0 / (sigma + (lambda / sigma) * lambda);
  }
  return 1.0 / sigma;
}

inline const JointVector& TaskSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e,
                                     const Eigen::Ref<const Eigen::VectorXd>& z) {
  constexpr const char* fn = "TaskSolver::solve";
  const Eigen::Index m = J.rows();
  const Eigen::Index n = J.cols();
  if (m < 1 || m > kMaxTaskRows) {
    check::fail(fn, "J", "must have 1 to " + std::to_string(kMaxTaskRows) + " rows", std::to_string(m) + " rows");
  }
  if (n < 1 || n > kMaxJoints) {
    check::fail(fn, "J", "must have 1 to " + std::to_string(kMaxJoints) + " columns", std::to_string(n) + " columns");
  }
  check::vector_size(e, m, fn, "e");
  if (z.size() != 0) check::vector_size(z, n, fn, "z");
  detail::check_finite_matrix(J, fn, "J");
  check::finite(e, fn, "e");
  check::finite(z, fn, "z");

  J_ = J;
  svd_.compute(J_, detail::kThinSvd);
  const auto& sigma = svd_.singularValues();
  const Eigen::Index k = sigma.size();
  if (!std::isfinite(sigma[0])) {  // entries near 1e308: the largest σ exceeds double's range
    check::fail(fn, "J", "must have finite singular values", "sigma_max = " + check::to_text(sigma[0]));
  }
  const auto& U = svd_.matrixU();
  const auto& V = svd_.matrixV();

  y_.noalias() = U.transpose() * e;
  rank_ = 0;
  damping_ = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (kept(sigma[i])) {
      const double f = inverse_factor(sigma[i]);
      y_[i] *= f;
      ++rank_;
      // λ(σ) itself (recovering it from f as sqrt(σ/f − σ²) cancels: ~1.4 for an undamped σ = 1e8).
      const double r = params_.damping_band > 0.0 && sigma[i] < params_.damping_band ? sigma[i] / params_.damping_band : 1.0;
      damping_ = params_.max_damping * std::sqrt(1.0 - r * r);
    } else {
      y_[i] = 0.0;
    }
  }
  sigma_ = sigma;
  sigma_min_ = sigma[k - 1];
  solved_ = true;
  dq_.noalias() = V * y_;  // J^# e

  if (z.size() != 0) {  // + P z, P = I − V_r V_rᵀ
    dq_ += z;
    const auto V_r = V.leftCols(rank_);
    TaskVector w;
    w.noalias() = V_r.transpose() * z;
    dq_.noalias() -= V_r * w;
  }
  if (!dq_.allFinite()) {  // finite J, e, z whose q̇ exceeds double's range (|e| / σ with σ just above τ)
    check::fail(fn, "e", "must give a finite dq = J^# e + P z", "a non-finite dq (sigma_min = " + check::to_text(sigma_min_) + ")");
  }
  return dq_;
}

inline InverseMatrix TaskSolver::pseudo_inverse() const {
  if (!solved_) check::fail("TaskSolver::pseudo_inverse", "solver", "must have solved a task first", "no solve() yet");
  const auto& sigma = svd_.singularValues();
  TaskVector f(sigma.size());
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    f[i] = kept(sigma[i]) ? inverse_factor(sigma[i]) : 0.0;
  }
  return svd_.matrixV() * f.asDiagonal() * svd_.matrixU().transpose();
}

inline JointMatrix TaskSolver::null_space_projector() const {
  if (!solved_) check::fail("TaskSolver::null_space_projector", "solver", "must have solved a task first", "no solve() yet");
  const auto V_r = svd_.matrixV().leftCols(rank_);
  JointMatrix P = -V_r * V_r.transpose();
  P.diagonal().array() += 1.0;
  return P;
}

}  // namespace sensorimotor::servo
