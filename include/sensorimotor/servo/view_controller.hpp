#pragma once
/// \file
/// Object observation controller: centring at the right size in the image, depth rotations,
/// joint-limit avoidance in the null space (001 §II-B, §II-C, eq. 4–11).

#include <sensorimotor/servo/task_solver.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>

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
    double joint_limit_gain = 0.1;  ///< K of joint_limit_avoidance, rad/s; 0 turns it off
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
  ///         size <= 0 (DepthLaw::size) or goal.depth <= 0.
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

}  // namespace sensorimotor::servo
