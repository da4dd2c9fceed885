#pragma once
/// \file
/// Object observation controller: centring at the right size in the image, depth rotations,
/// joint-limit avoidance in the null space (001 §II-B, §II-C, eq. 4–11).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>
#include <sensorimotor/servo/task_solver.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>
#include <Eigen/Dense>

#include <string>

namespace sensorimotor::servo {

/// Which rows the task has.
enum class ViewTask {
  /// 001 eq. (7): [J_im; N_imᵀ] J_pos, 3 rows (image position u, v; speed d along the ray).
  centre,
  /// 001 eq. (11): adds J_dr = [j_u j_v]^# J_rot (eq. 10), 5 rows; the rotation about the
  /// camera ray is left free (method 3 of §IV).
  depth_rotation,
  /// eq. (11) plus the row N_imᵀ J_rot holding the rotation about the camera ray, 6 rows
  /// (methods 1 and 2 of §IV).
  depth_rotation_ray_fixed,
};

/// What the third row controls (001 eq. 8 and the alternative of §II-B).
enum class DepthLaw {
  /// d_c = −K_d (size_d − size): the object's image size (any measure growing as it
  /// approaches, e.g. its diameter in px). d is the speed away from the camera, so a too
  /// small image needs d < 0; eq. (8)'s sign is that of a d measured toward the camera.
  size,
  /// d_c = K_dist (dist_d − dist), dist = ‖p − C‖ from the kinematics and the optical centre
  /// C extracted from A (the paper's alternative when the measured size is unreliable).
  distance,
};

/// The measured state of one control cycle.
struct ViewObservation {
  Calibration A = Calibration::Zero();    ///< camera calibration, base frame → px (eq. 1)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< object point, base frame, m (kinematics)
  Eigen::Vector2d uv = Eigen::Vector2d::Zero(); ///< object's image position, px (vision)
  double size = 0.0;  ///< object's image size (DepthLaw::size only; > 0)
};

/// What the controller should achieve.
struct ViewGoal {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< u_d, v_d, px (usually the image centre)
  double depth = 0.0;   ///< size_d (DepthLaw::size) or dist_d in m (DepthLaw::distance), > 0
  double s_u = 0.0;     ///< rotation rate about j_u, rad/s (eq. 11; depth-rotation tasks)
  double s_v = 0.0;     ///< rotation rate about j_v, rad/s
  double s_ray = 0.0;   ///< rotation rate about N_im, rad/s (depth_rotation_ray_fixed; 0 holds it)
};

/// One command: q̇_c and how it was obtained.
struct ViewCommand {
  JointVector dq;      ///< q̇_c, rad/s (eq. 7 or 11)
  TaskVector task;     ///< [u_c, v_c, d_c, (s_u, s_v, (s_ray))]: px/s, m/s, rad/s
  JointVector q_n;     ///< secondary task before projection (eq. 9), rad/s
  Eigen::Index rows = 0;      ///< task rows m
  Eigen::Index rank = 0;      ///< rank of the task matrix (< rows: a singularity)
  double sigma_min = 0.0;     ///< its smallest singular value
  double damping = 0.0;       ///< λ on the smallest retained singular value
  [[nodiscard]] bool full_rank() const { return rank == rows; }
};

/// Visual servo of a grasped object for observation (001 §II): brings the object to a goal
/// pixel at a goal size or distance and rotates it in depth, resolving the arm's redundancy
/// with joint-limit avoidance in the null space.
///
/// Per cycle, from J_im = image_jacobian(A, p) with rows j_u, j_v and N_im the unit camera-ray
/// vector pointing away from the camera (eq. 2–3):
///
///   J_task = [J_im J_pos; N_imᵀ J_pos; ([j_u j_v]^# J_rot); (N_imᵀ J_rot)]   (eq. 6, 10)
///   e      = [K_u (u_d − u); K_v (v_d − v); d_c; (s_u; s_v); (s_ray)]        (eq. 8)
///   q̇_c    = J_task^# e + P q_n,  q_n = joint_limit_avoidance(q, q_min, q_max, K_ns)  (eq. 7, 9, 11)
///
/// J_pos (3×n, m/rad) and J_rot (3×n, rad/rad) are the positional and rotational Jacobians
/// of the object in the base frame. J^# and P come from TaskSolver (one SVD; threshold,
/// optional variable damping, exact projector). A step with n <= kMaxJoints allocates nothing.
class ViewController {
 public:
  struct Params {
    ViewTask task = ViewTask::depth_rotation;  ///< the paper's controller (11)
    DepthLaw depth_law = DepthLaw::size;
    double gain_u = 1.0;          ///< K_p^u, 1/s
    double gain_v = 1.0;          ///< K_p^v, 1/s
    double gain_size = 0.002;     ///< K_p^d, m/s per size unit (px)
    double gain_distance = 1.0;   ///< K_dist, 1/s
    double joint_limit_gain = 0.1;  ///< K of joint_limit_avoidance, rad/s, in [0, 1e300]; 0 turns it off
    TaskSolver::Params solver;
    /// \throws InvalidArgument on a negative or non-finite gain or invalid solver params.
    void validate() const;
  };

  /// \param q_min,q_max joint limits, rad, same size n in [1, kMaxJoints], q_min < q_max.
  /// \throws InvalidArgument on invalid params or limits.
  ViewController(const Params& params, const Eigen::Ref<const Eigen::VectorXd>& q_min,
                 const Eigen::Ref<const Eigen::VectorXd>& q_max);

  /// One control cycle. \param q current joint positions, rad (size n; outside the limits
  /// the avoidance saturates, see joint_limit_avoidance()).
  /// \throws InvalidArgument on wrong sizes, NaN/Inf, a singular A, p at or behind the camera,
  ///         size <= 0 (DepthLaw::size) or goal.depth <= 0, image Jacobian rows that are
  ///         parallel at p (|j_u × j_v| <= 1e-12), or when finite arguments overflow the task
  ///         (e.g. entries near 1e300).
  const ViewCommand& step(const ViewObservation& observation, const ViewGoal& goal,
                          const Eigen::Ref<const Eigen::Matrix3Xd>& J_pos,
                          const Eigen::Ref<const Eigen::Matrix3Xd>& J_rot,
                          const Eigen::Ref<const Eigen::VectorXd>& q);

  /// The last command.
  [[nodiscard]] const ViewCommand& command() const { return command_; }
  /// The last task matrix J_task (rows × n).
  [[nodiscard]] const TaskMatrix& task_matrix() const { return J_; }
  /// The solver holding the last SVD (J^#, P, singular values).
  [[nodiscard]] const TaskSolver& solver() const { return solver_; }
  /// The last N_im (unit, away from the camera).
  [[nodiscard]] const Eigen::Vector3d& camera_ray() const { return N_im_; }
  [[nodiscard]] const Params& params() const { return params_; }
  [[nodiscard]] Eigen::Index dof() const { return q_min_.size(); }
  [[nodiscard]] Eigen::Index rows() const;

 private:
  Params params_;
  JointVector q_min_, q_max_;
  TaskSolver solver_;
  TaskMatrix J_;
  ViewCommand command_;
  Eigen::Vector3d N_im_ = Eigen::Vector3d::Zero();
};

// ---- implementation ----

inline void ViewController::Params::validate() const {
  constexpr const char* fn = "ViewController::Params::validate";
  check::non_negative(gain_u, fn, "gain_u");
  check::non_negative(gain_v, fn, "gain_v");
  check::non_negative(gain_size, fn, "gain_size");
  check::non_negative(gain_distance, fn, "gain_distance");
  check::non_negative(joint_limit_gain, fn, "joint_limit_gain");
  check::in_range(joint_limit_gain, 0.0, 1e300, fn, "joint_limit_gain");  // as joint_limit_avoidance()
  const int t = static_cast<int>(task);
  if (t < 0 || t > 2) check::fail(fn, "task", "must be a ViewTask", std::to_string(t));
  const int d = static_cast<int>(depth_law);
  if (d < 0 || d > 1) check::fail(fn, "depth_law", "must be a DepthLaw", std::to_string(d));
  solver.validate();
}

inline ViewController::ViewController(const Params& params, const Eigen::Ref<const Eigen::VectorXd>& q_min,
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
  detail::check_limit_order(q_min, q_max, fn);
  q_min_ = q_min;
  q_max_ = q_max;
  J_.setZero(rows(), n);
  command_.dq.setZero(n);
  command_.q_n.setZero(n);
  command_.task.setZero(rows());
  command_.rows = rows();
}

inline Eigen::Index ViewController::rows() const {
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

inline const ViewCommand& ViewController::step(const ViewObservation& observation, const ViewGoal& goal,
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
  const Eigen::Vector3d j_u = J_im.row(0).transpose().stableNormalized();  // normalized() gives 0 past 1e154
  const Eigen::Vector3d j_v = J_im.row(1).transpose().stableNormalized();
  N_im_ = j_u.cross(j_v);
  // Rows (nearly) parallel: N_im and [j_u j_v]^# of eq. (10) are undefined (a NaN task).
  const double axes = N_im_.norm();
  if (!(axes > 1e-12)) {
    check::fail(fn, "observation", "must give image Jacobian rows that are not parallel (independent pixel axes at p)",
                "|j_u x j_v| = " + check::to_text(axes));
  }
  N_im_ /= axes;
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
    // 1 − c² = |j_u × j_v|² for unit rows; computed as 1 − c² it cancels to 0 (NaN) near parallel.
    B_pinv.row(0) = (j_u - c * j_v).transpose() / (axes * axes);
    B_pinv.row(1) = (j_v - c * j_u).transpose() / (axes * axes);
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

  // Finite arguments can still overflow the task (huge gains, Jacobians or image errors):
  // reported here, in step's terms, rather than by the solver.
  detail::check_finite_matrix(J_, fn, "task matrix (from observation, J_pos, J_rot)");
  detail::check_finite_matrix(e, fn, "task error (from observation, goal, gains)");
  try {
    command_.dq = solver_.solve(J_, e, command_.q_n);  // eq. (7) / (11)
  } catch (const InvalidArgument& error) {  // q̇ beyond double's range, said in step's terms
    check::fail(fn, "task (from observation, goal, J_pos, J_rot)", "must give a finite joint velocity", error.what());
  }
  command_.rows = m;
  command_.rank = solver_.rank();
  command_.sigma_min = solver_.sigma_min();
  command_.damping = solver_.damping();
  return command_;
}

}  // namespace sensorimotor::servo
