#include "detail.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/view_controller.hpp>

#include <Eigen/Dense>

#include <string>

namespace sensorimotor::servo {

void ViewController::Params::validate() const {
  constexpr const char* fn = "ViewController::Params::validate";
  check::non_negative(gain_u, fn, "gain_u");
  check::non_negative(gain_v, fn, "gain_v");
  check::non_negative(gain_size, fn, "gain_size");
  check::non_negative(gain_distance, fn, "gain_distance");
  check::non_negative(joint_limit_gain, fn, "joint_limit_gain");
  const int t = static_cast<int>(task);
  if (t < 0 || t > 2) check::fail(fn, "task", "must be a ViewTask", std::to_string(t));
  const int d = static_cast<int>(depth_law);
  if (d < 0 || d > 1) check::fail(fn, "depth_law", "must be a DepthLaw", std::to_string(d));
  solver.validate();
}

ViewController::ViewController(const Params& params, const Eigen::Ref<const Eigen::VectorXd>& q_min,
                               const Eigen::Ref<const Eigen::VectorXd>& q_max)
    : params_(params), solver_(params.solver) {
  constexpr const char* fn = "ViewController";
  params_.validate();
  const Eigen::Index n = q_min.size();
  if (n < 1 || n > kMaxJoints) {
    check::fail(fn, "q_min", "must have 1 to " + std::to_string(kMaxJoints) + " elements", std::to_string(n) + " elements");
  }
  check::vector_size(q_max, n, fn, "q_max");
  check::finite(q_min, fn, "q_min");
  check::finite(q_max, fn, "q_max");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(q_min[i] < q_max[i])) {
      check::fail(fn, "q_min[" + std::to_string(i) + "]", "must be < q_max = " + check::to_text(q_max[i]),
                  check::to_text(q_min[i]));
    }
  }
  q_min_ = q_min;
  q_max_ = q_max;
  J_.setZero(rows(), n);
  command_.dq.setZero(n);
  command_.q_n.setZero(n);
  command_.task.setZero(rows());
  command_.rows = rows();
}

Eigen::Index ViewController::rows() const {
  switch (params_.task) {
    case ViewTask::centre:
      return 3;
    case ViewTask::depth_rotation:
      return 5;
    case ViewTask::depth_rotation_ray_fixed:
      return 6;
  }
  return 3;
}

const ViewCommand& ViewController::step(const ViewObservation& observation, const ViewGoal& goal,
                                        const Eigen::Ref<const Eigen::Matrix3Xd>& J_pos,
                                        const Eigen::Ref<const Eigen::Matrix3Xd>& J_rot,
                                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  constexpr const char* fn = "ViewController::step";
  const Eigen::Index n = dof();
  check::matrix_size(J_pos, 3, n, fn, "J_pos");
  check::matrix_size(J_rot, 3, n, fn, "J_rot");
  check::vector_size(q, n, fn, "q");
  detail::check_finite_matrix(J_pos, fn, "J_pos");
  detail::check_finite_matrix(J_rot, fn, "J_rot");
  check::finite(q, fn, "q");
  check::finite(observation.uv, fn, "observation.uv");
  check::finite(goal.uv, fn, "goal.uv");
  check::positive(goal.depth, fn, "goal.depth");
  check::finite(goal.s_u, fn, "goal.s_u");
  check::finite(goal.s_v, fn, "goal.s_v");
  check::finite(goal.s_ray, fn, "goal.s_ray");
  if (params_.depth_law == DepthLaw::size) check::positive(observation.size, fn, "observation.size");
  const double det_M = detail::check_calibration(observation.A, fn, "observation.A");
  const ImageJacobian J_im = detail::image_jacobian(observation.A, observation.p, fn, "observation.p");

  // eq. (3), oriented away from the camera: j_u × j_v ∥ det(M) (p − C).
  const Eigen::Vector3d j_u = J_im.row(0).transpose().normalized();
  const Eigen::Vector3d j_v = J_im.row(1).transpose().normalized();
  N_im_ = j_u.cross(j_v).normalized();
  if (det_M < 0.0) N_im_ = -N_im_;

  // eq. (6): [J_im; N_imᵀ] J_pos.
  const Eigen::Index m = rows();
  J_.resize(m, n);
  J_.topRows<2>().noalias() = J_im * J_pos;
  J_.row(2).noalias() = N_im_.transpose() * J_pos;

  TaskVector& e = command_.task;
  e.resize(m);
  e[0] = params_.gain_u * (goal.uv.x() - observation.uv.x());  // eq. (8)
  e[1] = params_.gain_v * (goal.uv.y() - observation.uv.y());
  if (params_.depth_law == DepthLaw::size) {
    e[2] = -params_.gain_size * (goal.depth - observation.size);  // eq. (8), d away from the camera
  } else {
    const Eigen::Matrix3d M = observation.A.leftCols<3>();
    const Eigen::Vector3d C = -M.partialPivLu().solve(observation.A.col(3));
    e[2] = params_.gain_distance * (goal.depth - (observation.p - C).norm());
  }

  if (m >= 5) {
    // eq. (10): J_dr = [j_u j_v]^# J_rot; with c = j_u·j_v, [j_u j_v]^# = [j_u − c j_v; j_v − c j_u]ᵀ / (1 − c²).
    const double c = j_u.dot(j_v);
    Eigen::Matrix<double, 2, 3> B_pinv;
    B_pinv.row(0) = (j_u - c * j_v).transpose() / (1.0 - c * c);
    B_pinv.row(1) = (j_v - c * j_u).transpose() / (1.0 - c * c);
    J_.middleRows<2>(3).noalias() = B_pinv * J_rot;
    e[3] = goal.s_u;
    e[4] = goal.s_v;
  }
  if (m == 6) {
    J_.row(5).noalias() = N_im_.transpose() * J_rot;
    e[5] = goal.s_ray;
  }

  command_.q_n.resize(n);
  if (params_.joint_limit_gain > 0.0) {
    detail::joint_limit_avoidance(q.data(), q_min_.data(), q_max_.data(), n, params_.joint_limit_gain,
                                  command_.q_n.data());
  } else {
    command_.q_n.setZero();
  }

  command_.dq = solver_.solve(J_, e, command_.q_n);  // eq. (7) / (11)
  command_.rows = m;
  command_.rank = solver_.rank();
  command_.sigma_min = solver_.sigma_min();
  command_.damping = solver_.damping();
  return command_;
}

}  // namespace sensorimotor::servo
