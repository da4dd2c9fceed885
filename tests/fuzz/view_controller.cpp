// Fuzz target: servo::ViewController (servo/view_controller.hpp): construction and step().
//
// Fuzzed Params (every task and depth law, out-of-range enum values, any gains and solver
// settings) and joint limits (0 … 17 joints, crossed, NaN), then a few steps with
// calibrations (K [R | t] or arbitrary), object points in front of or behind the camera,
// image positions, sizes, goals, random positional and rotational Jacobians of any shape and
// postures inside or outside the limits. Contract: InvalidArgument exactly on the documented
// violations that can be told from the arguments alone; otherwise a finite command of the
// right sizes whose q_n is joint_limit_avoidance() of the posture, whose q̇ equals the
// solver's J^# e + P q_n for the task matrix, whose camera ray is a unit null vector of J_im
// pointing away from the camera, and whose rank and rows are consistent.

#include "fuzz_support.hpp"

#include <sensorimotor/servo/image_jacobian.hpp>
#include <sensorimotor/servo/joint_limits.hpp>
#include <sensorimotor/servo/view_controller.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace sv = sensorimotor::servo;

namespace {

constexpr double kPi = 3.14159265358979323846;

bool gains_valid(const sv::ViewController::Params& p) {
  const auto ge0 = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const int t = static_cast<int>(p.task), d = static_cast<int>(p.depth_law);
  const sv::TaskSolver::Params& s = p.solver;
  const bool solver = ge0(s.singular_threshold) && ge0(s.damping_band) && ge0(s.max_damping) &&
                      (s.damping_band == 0.0 || (s.damping_band > s.singular_threshold && s.max_damping > 0.0));
  return ge0(p.gain_u) && ge0(p.gain_v) && ge0(p.gain_size) && ge0(p.gain_distance) && ge0(p.joint_limit_gain) &&
         p.joint_limit_gain <= 1e300 && t >= 0 &&
         t <= 2 && d >= 0 && d <= 1 && solver;
}

sv::Calibration calibration(fz::Input& in) {
  if (in.chance(40)) return in.matrix(3, 4, -10.0, 10.0);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = in.number(100.0, 1000.0);
  K(1, 1) = in.number(100.0, 1000.0);
  K(0, 2) = in.number(0.0, 640.0);
  K(1, 2) = in.number(0.0, 480.0);
  if (in.chance(16)) K(0, 0) = -K(0, 0);  // det M < 0
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(in.uniform(-kPi, kPi), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(in.uniform(-0.5, 0.5), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  sv::Calibration A;
  A.leftCols<3>() = K * R;
  A.col(3) = K * in.vector(3, -1.0, 1.0);
  return A;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  sv::ViewController::Params p;
  p.task = static_cast<sv::ViewTask>(in.chance(8) ? in.integer(-1, 4) : in.integer(0, 2));
  p.depth_law = static_cast<sv::DepthLaw>(in.chance(8) ? in.integer(-1, 3) : in.integer(0, 1));
  if (in.boolean()) {
    p.gain_u = in.number(0.0, 2.0);
    p.gain_v = in.number(0.0, 2.0);
    p.gain_size = in.number(0.0, 0.01);
    p.gain_distance = in.number(0.0, 2.0);
    p.joint_limit_gain = in.number(0.0, 0.5);
    p.solver.singular_threshold = in.number(0.0, 1e-3);
    p.solver.damping_band = in.chance(128) ? 0.0 : in.number(0.0, 0.3);
    p.solver.max_damping = in.number(0.0, 0.3);
  }
  const Eigen::Index n = in.chance(16) ? in.integer(0, 17) : in.integer(1, 8);
  const Eigen::VectorXd q_min = in.vector(n, -3.0, 0.0);
  const Eigen::VectorXd q_max = in.vector(in.size_like(n), 0.0, 3.0);
  bool limits = n >= 1 && n <= sv::kMaxJoints && q_max.size() == n && fz::all_finite(q_min) && fz::all_finite(q_max);
  for (Eigen::Index i = 0; limits && i < n; ++i) limits = q_min[i] < q_max[i];
  std::optional<sv::ViewController> controller;
  const bool constructed = fz::attempt([&] { controller.emplace(p, q_min, q_max); },
                                       {"ViewController", "TaskSolver::Params::validate"});
  fz::require(constructed == (gains_valid(p) && limits), "ViewController throws exactly on invalid Params or limits");
  if (!constructed) return 0;
  fz::require(controller->dof() == n, "dof() = number of joints");
  const Eigen::Index rows = p.task == sv::ViewTask::centre ? 3 : p.task == sv::ViewTask::depth_rotation ? 5 : 6;
  fz::require(controller->rows() == rows, "rows() = 3, 5 or 6 by task");

  const int steps = in.integer(1, 4);
  for (int s = 0; s < steps && !in.empty(); ++s) {
    sv::ViewObservation obs;
    obs.A = calibration(in);
    obs.p = in.vector(3, -1.0, 1.0);
    if (in.boolean()) {  // a point in front: along the optical axis from the centre
      const Eigen::Matrix3d M = obs.A.leftCols<3>();
      if (std::abs(M.determinant()) > 1e-9) obs.p = -M.partialPivLu().solve(obs.A.col(3)) + M.row(2).transpose().normalized() * in.uniform(0.1, 3.0);
    }
    obs.uv = in.vector(2, 0.0, 640.0);
    obs.size = in.number(0.0, 200.0);
    sv::ViewGoal goal;
    goal.uv = in.vector(2, 0.0, 640.0);
    goal.depth = in.number(0.0, 200.0);
    goal.s_u = in.number(-1.0, 1.0);
    goal.s_v = in.number(-1.0, 1.0);
    goal.s_ray = in.number(-1.0, 1.0);
    const Eigen::Index cols = in.size_like(n, 17);
    const Eigen::Matrix3Xd J_pos = in.matrix(3, cols, -1.0, 1.0);
    const Eigen::Matrix3Xd J_rot = in.matrix(3, in.size_like(n, 17), -1.0, 1.0);
    const Eigen::VectorXd q = in.vector(in.size_like(n), -4.0, 4.0);
    // What the arguments alone tell (the calibration and the point's side are checked by the
    // same rules as project(): compare with it).
    bool args = J_pos.cols() == n && J_rot.cols() == n && q.size() == n && fz::all_finite(J_pos) && fz::all_finite(J_rot) &&
                fz::all_finite(q) && fz::all_finite(obs.uv) && fz::all_finite(goal.uv) && std::isfinite(goal.depth) &&
                goal.depth > 0.0 && std::isfinite(goal.s_u) && std::isfinite(goal.s_v) && std::isfinite(goal.s_ray);
    if (p.depth_law == sv::DepthLaw::size) args = args && std::isfinite(obs.size) && obs.size > 0.0;
    const bool projects = fz::attempt([&] { (void)sv::project(obs.A, obs.p); });
    const sv::ViewCommand* cmd = nullptr;
    std::string message;
    const bool ok = fz::attempt([&] { cmd = &controller->step(obs, goal, J_pos, J_rot, q); }, {"ViewController::step"}, &message);
    if (!ok && args && projects) {
      // Finite arguments may overflow the task: documented, and only with huge numbers.
      const double largest = std::max({fz::max_abs(obs.A), fz::max_abs(obs.p), fz::max_abs(obs.uv), std::abs(obs.size),
                                       fz::max_abs(goal.uv), goal.depth, std::abs(goal.s_u), std::abs(goal.s_v),
                                       std::abs(goal.s_ray), fz::max_abs(J_pos), fz::max_abs(J_rot), fz::max_abs(q),
                                       p.gain_u, p.gain_v, p.gain_size, p.gain_distance, p.joint_limit_gain});
      const bool overflow = message.find("finite") != std::string::npos && largest > 1e100;
      // ... or when the image axes are parallel at p (a camera with no independent pixel axes there).
      bool parallel = false;
      if (message.find("not parallel") != std::string::npos) {
        const sv::ImageJacobian J_im = sv::image_jacobian(obs.A, obs.p);
        parallel = J_im.row(0).stableNormalized().cross(J_im.row(1).stableNormalized()).norm() <= 1e-10;
      }
      // ... or when the task matrix has a singular value so small (kept: above DBL_MIN) that
      // 1/σ times a task error of at most 1e100 leaves double: σ below 1e-200, read from the
      // solver's message.
      bool singular = false;
      const std::size_t at = message.find("sigma_min = ");
      if (at != std::string::npos) singular = std::strtod(message.c_str() + at + 12, nullptr) < 1e-200;
      fz::require(overflow || parallel || singular,
                  "step rejects valid arguments only when they overflow the task, the axes are parallel or J is numerically singular",
                  message);
      continue;
    }
    fz::require(ok == (args && projects), "step throws exactly on bad arguments, a singular A or p behind the camera");
    if (!ok) continue;
    fz::require(cmd == &controller->command(), "step returns command()");
    fz::require(cmd->rows == rows && cmd->task.size() == rows && cmd->dq.size() == n && cmd->q_n.size() == n,
                "the command has the task's rows and the joints' size");
    fz::require(fz::all_finite(cmd->dq), "dq is finite");
    fz::require(fz::all_finite(cmd->task) && fz::all_finite(cmd->q_n), "task and q_n are finite");
    fz::require(cmd->rank >= 0 && cmd->rank <= std::min(rows, n), "rank <= min(rows, n)");
    fz::require(cmd->full_rank() == (cmd->rank == rows), "full_rank() = (rank == rows)");
    fz::require(std::isfinite(cmd->sigma_min) && cmd->sigma_min >= 0.0 && std::isfinite(cmd->damping) && cmd->damping >= 0.0,
                "sigma_min and damping are finite and >= 0",
                "sigma_min " + std::to_string(cmd->sigma_min) + ", damping " + std::to_string(cmd->damping) + ", J max " +
                    std::to_string(fz::max_abs(controller->task_matrix())));
    const sv::TaskMatrix& J = controller->task_matrix();
    fz::require(J.rows() == rows && J.cols() == n && fz::all_finite(J), "the task matrix is rows x n and finite");
    // q_n of eq. (9).
    if (p.joint_limit_gain > 0.0) {
      const Eigen::VectorXd expected = sv::joint_limit_avoidance(q, q_min, q_max, p.joint_limit_gain);
      fz::require(cmd->q_n == expected, "q_n = joint_limit_avoidance(q, q_min, q_max, K)");
    } else {
      fz::require(cmd->q_n.isZero(0.0), "q_n = 0 when the avoidance is off");
    }
    // dq = J^# e + P q_n from the same decomposition.
    const sv::InverseMatrix pinv = controller->solver().pseudo_inverse();
    const sv::JointMatrix P = controller->solver().null_space_projector();
    const Eigen::VectorXd expected = pinv * cmd->task + P * cmd->q_n;
    const double magnitude = (pinv.cwiseAbs() * cmd->task.cwiseAbs()).maxCoeff() + cmd->q_n.cwiseAbs().maxCoeff();
    // The bounds of the task_solver target (findings 47, 55, 65): componentwise (|J^#| |e|)
    // where the formed J^# has no cancellation, otherwise the SVD's normwise bound, ε-sized
    // relative to |J^#| |e| + |q_n| in 2-norms; no comparison where the products pass through
    // denormals or overflow: a task error below 1e-290 (the solver's Uᵀ e is denormal), a
    // product below 1e-250, a formed J^# beyond double (a σ near DBL_MIN) or with entries below
    // 1e-290, a task matrix beyond 1e150 or below 1e-150.
    const double gap = (cmd->dq - expected).cwiseAbs().maxCoeff();
    const double task_max = J.cwiseAbs().maxCoeff();
    double pinv_min = std::numeric_limits<double>::infinity();
    for (Eigen::Index c = 0; c < pinv.cols(); ++c) {
      for (Eigen::Index r = 0; r < pinv.rows(); ++r) {
        if (pinv(r, c) != 0.0) pinv_min = std::min(pinv_min, std::abs(pinv(r, c)));
      }
    }
    const double normwise = 1e-12 * (pinv.stableNorm() * cmd->task.stableNorm() + cmd->q_n.stableNorm());
    fz::require(gap <= 1e-9 * (1e-300 + magnitude) || gap <= normwise || fz::max_abs(cmd->task) < 1e-290 ||
                    magnitude < 1e-250 || !(magnitude < 1e300) || pinv_min < 1e-290 || task_max > 1e150 || task_max < 1e-150,
                "dq = J# e + P q_n (eq. 7, 11)",
                "gap " + fz::text(gap) + ", magnitude " + fz::text(magnitude) + ", normwise " + fz::text(normwise) +
                    ", |e| " + fz::text(fz::max_abs(cmd->task)) + ", |J| " + fz::text(task_max));
    // The camera ray: unit, a null vector of J_im, away from the camera (eq. 3).
    const Eigen::Vector3d& N = controller->camera_ray();
    fz::require(fz::all_finite(N) && std::abs(N.norm() - 1.0) <= 1e-9, "N_im is a unit vector",
                "|N_im| = " + std::to_string(N.norm()) + ", J_im max " + std::to_string(fz::max_abs(sv::image_jacobian(obs.A, obs.p))));
    const sv::ImageJacobian J_im = sv::image_jacobian(obs.A, obs.p);
    const double jmax = J_im.cwiseAbs().maxCoeff();
    fz::require((J_im * N).cwiseAbs().maxCoeff() <= 1e-6 * jmax, "J_im N_im = 0");
    // Only where the optical centre is finite: camera_centre rightly throws when −M⁻¹ a leaves
    // double, which an A that projects p can still do (as in the servo_geometry target, finding 51).
    Eigen::Vector3d C;
    if (fz::attempt([&] { C = sv::camera_centre(obs.A); }, {"camera_centre"})) {
      const Eigen::Vector3d ray = obs.p - C;
      if (fz::all_finite(ray) && ray.norm() > 1e-9 * (1.0 + C.norm())) {
        fz::require(N.dot(ray) > 0.0, "N_im points away from the camera");
      }
    }
  }
  return 0;
}
