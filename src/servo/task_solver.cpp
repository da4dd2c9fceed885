#include "detail.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/task_solver.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor::servo {
namespace {

constexpr unsigned kThin = Eigen::ComputeThinU | Eigen::ComputeThinV;

}  // namespace

void TaskSolver::Params::validate() const {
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

TaskSolver::TaskSolver() : TaskSolver(Params()) {}

TaskSolver::TaskSolver(const Params& params) : params_(params), svd_(kMaxTaskRows, kMaxJoints, kThin) {
  params_.validate();
}

double TaskSolver::inverse_factor(double sigma) const {
  const double band = params_.damping_band;
  if (band > 0.0 && sigma < band) {
    const double r = sigma / band;
    const double lambda2 = params_.max_damping * params_.max_damping * (1.0 - r * r);
    return sigma / (sigma * sigma + lambda2);
  }
  return 1.0 / sigma;
}

const JointVector& TaskSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::VectorXd>& e,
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
  svd_.compute(J_, kThin);
  const auto& sigma = svd_.singularValues();
  const Eigen::Index k = sigma.size();
  const auto& U = svd_.matrixU();
  const auto& V = svd_.matrixV();

  y_.noalias() = U.transpose() * e;
  rank_ = 0;
  damping_ = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (sigma[i] > params_.singular_threshold) {
      const double f = inverse_factor(sigma[i]);
      y_[i] *= f;
      ++rank_;
      damping_ = std::sqrt(std::max(0.0, sigma[i] / f - sigma[i] * sigma[i]));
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
  return dq_;
}

InverseMatrix TaskSolver::pseudo_inverse() const {
  if (!solved_) check::fail("TaskSolver::pseudo_inverse", "solver", "must have solved a task first", "no solve() yet");
  const auto& sigma = svd_.singularValues();
  TaskVector f(sigma.size());
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    f[i] = sigma[i] > params_.singular_threshold ? inverse_factor(sigma[i]) : 0.0;
  }
  return svd_.matrixV() * f.asDiagonal() * svd_.matrixU().transpose();
}

JointMatrix TaskSolver::null_space_projector() const {
  if (!solved_) check::fail("TaskSolver::null_space_projector", "solver", "must have solved a task first", "no solve() yet");
  const auto V_r = svd_.matrixV().leftCols(rank_);
  JointMatrix P = -V_r * V_r.transpose();
  P.diagonal().array() += 1.0;
  return P;
}

}  // namespace sensorimotor::servo
