// Regression tests of what tests/fuzz found in the servo module (docs/fuzzing.md).

#include <sensorimotor/servo.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace sm = sensorimotor;
namespace sv = sensorimotor::servo;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

// fuzz_servo_geometry: atan2(−0, −1) = −π, outside the documented (−π, π] of elevation.
TEST(FuzzRegression, ViewAnglesStayInTheirHalfOpenRange) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R(0, 0) = 1.0;
  R(1, 1) = -1.0;
  R(2, 2) = -1.0;
  R(2, 1) = -0.0;
  R(1, 2) = -0.0;
  const sv::ViewAngles a = sv::view_angles(R);
  EXPECT_EQ(a.elevation, kPi);
  EXPECT_GT(a.rotation, -kPi);
  EXPECT_LT((sv::view_rotation(a) - R).cwiseAbs().maxCoeff(), 1e-12);
}

// fuzz_servo_geometry: near the gimbal lock a matrix that is a rotation only to 1e-7 (which
// view_angles accepts, to 1e-6) gave an elevation from cos b (sin a, cos a) drowned in the
// error: the angles did not recompose the matrix.
TEST(FuzzRegression, ViewAnglesRecomposeANearRotationNearTheGimbalLock) {
  const sv::ViewAngles truth{kPi / 2 - 1e-8, 0.3, 0.2};
  Eigen::Matrix3d R = sv::view_rotation(truth);
  R(2, 1) += 1e-7;  // cos b sin a is 3e-9: the perturbation dominates it
  R(2, 2) -= 1e-7;
  const sv::ViewAngles a = sv::view_angles(R);
  EXPECT_LT((sv::view_rotation(a) - R).cwiseAbs().maxCoeff(), 1e-6);
}

// fuzz_task_solver: damping() recovered λ as sqrt(σ/f − σ²), which cancels to ~1.5e-8 σ for an
// undamped σ (1.5 for σ = 1e8).
TEST(FuzzRegression, TaskSolverReportsNoDampingWhenUndamped) {
  sv::TaskSolver solver;
  for (const double sigma : {1.1644000000000001, 1.5206, 1.5206e8}) {
    Eigen::MatrixXd J(1, 1);
    J(0, 0) = sigma;
    (void)solver.solve(J, Eigen::VectorXd::Ones(1), Eigen::VectorXd());
    EXPECT_EQ(solver.damping(), 0.0) << sigma;
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, 3);
  J(0, 0) = 1e8;
  sv::TaskSolver::Params p;
  p.damping_band = 0.5;
  p.max_damping = 0.1;
  sv::TaskSolver damped(p);
  J(1, 1) = 0.3;  // in the band
  (void)damped.solve(J, Eigen::Vector2d(1.0, 2.0), Eigen::VectorXd());
  EXPECT_NEAR(damped.damping(), 0.1 * std::sqrt(1.0 - 0.36), 1e-15);
}

// fuzz_task_solver: with τ = 0 a σ of 1e-300 is retained and q̇ = e / σ overflowed to Inf;
// a J near 1e308 had an infinite σ_max. Both returned without a word.
TEST(FuzzRegression, TaskSolverRejectsResultsBeyondDouble) {
  sv::TaskSolver::Params p;
  p.singular_threshold = 0.0;
  sv::TaskSolver solver(p);
  Eigen::MatrixXd J(1, 1);
  J(0, 0) = 1e-300;
  Eigen::VectorXd e(1);
  e[0] = 1e10;
  SM_EXPECT_INVALID((void)solver.solve(J, e, Eigen::VectorXd()), "TaskSolver::solve", "e", "finite dq");
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(2, 2, 1.5e308);
  big(1, 1) = -1.5e308;
  SM_EXPECT_INVALID((void)solver.solve(big, Eigen::Vector2d(1.0, 1.0), Eigen::VectorXd()), "TaskSolver::solve", "J",
                    "singular values");
}

// fuzz_task_solver: with τ = 0 a denormal σ (8.6e-321) was kept; 1/σ overflowed, so solve()
// threw "must give a finite dq" for an e whose exact q̇ is finite (and 0 · Inf gave NaN for
// e = 0), and pseudo_inverse() was not finite. A σ below DBL_MIN now counts as dropped.
TEST(FuzzRegression, TaskSolverDropsDenormalSingularValues) {
  sv::TaskSolver::Params p;
  p.singular_threshold = 0.0;
  sv::TaskSolver solver(p);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, 2);
  J(0, 0) = 1.0;
  J(1, 1) = 8.5572169859703901e-321;
  for (const Eigen::Vector2d& e : {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(1.0, 1e-20), Eigen::Vector2d::Zero().eval()}) {
    const Eigen::VectorXd dq = solver.solve(J, e, Eigen::VectorXd());
    EXPECT_EQ(solver.rank(), 1);
    EXPECT_EQ(solver.sigma_min(), J(1, 1));
    EXPECT_TRUE(dq.allFinite());
    EXPECT_EQ(dq[0], e[0]);
    EXPECT_EQ(dq[1], 0.0);
    EXPECT_TRUE(solver.pseudo_inverse().allFinite());
  }
  // the smallest normal σ is kept (1/DBL_MIN = 4.5e307 is finite)
  J(1, 1) = std::numeric_limits<double>::min();
  (void)solver.solve(J, Eigen::Vector2d(1.0, 0.0), Eigen::VectorXd());
  EXPECT_EQ(solver.rank(), 2);
  EXPECT_TRUE(solver.pseudo_inverse().allFinite());
}

// fuzz_task_solver: joint limits near ±1e308 overflowed the mid-range and range (NaN q_n),
// and a gain near DBL_MAX times tan(3/2) was Inf.
TEST(FuzzRegression, JointLimitAvoidanceNearTheLimitsOfDouble) {
  Eigen::VectorXd q(1), lo(1), hi(1);
  q[0] = -1.7e308;
  lo[0] = -1e308;
  hi[0] = 1.7e308;
  const Eigen::VectorXd q_n = sv::joint_limit_avoidance(q, lo, hi, 1.0);
  EXPECT_NEAR(q_n[0], std::tan(1.5), 1e-12);  // below q_min: saturated, toward mid-range
  SM_EXPECT_INVALID((void)sv::joint_limit_avoidance(q, lo, hi, std::numeric_limits<double>::max()), "joint_limit_avoidance",
                    "gain");
}

// fuzz_task_solver (CI, 10 s): limits a few subnormal ulps apart. The double mid-range
// 0.5 (q_max + q_min) of q_min = 0, q_max = 5e-324 rounds to 0, so q = q_min read as
// mid-range (q_n = 0) instead of at the limit (q_n = K tan(3/2)).
TEST(FuzzRegression, JointLimitAvoidanceWithSubnormalLimits) {
  const double ulp = std::numeric_limits<double>::denorm_min();
  Eigen::VectorXd q(3), lo(3), hi(3);
  q << 0.0, 0.0, 0.0;
  lo << 0.0, -3.0 * ulp, -ulp;
  hi << ulp, 4.0 * ulp, 1e-300;
  const Eigen::VectorXd q_n = sv::joint_limit_avoidance(q, lo, hi, 1.0);
  EXPECT_NEAR(q_n[0], std::tan(1.5), 1e-12);  // at q_min: toward q_max
  EXPECT_NEAR(q_n[1], std::tan(3.0 / 14.0), 1e-12);  // mid-range 0.5 ulp, range 7 ulp: x = -3/14
  EXPECT_NEAR(q_n[2], -std::tan(3.0 * (0.0 - 0.5 * (1e-300 - ulp)) / (1e-300 + ulp)), 1e-12);
}

// fuzz_servo_geometry: a finite calibration and point whose pixel (or optical centre) exceeds
// double's range came back as Inf; rows of J_im beyond 1e154 (or below 1e-154) had their
// norm() overflow (underflow) and were called parallel (zero).
TEST(FuzzRegression, ServoGeometryBeyondDouble) {
  sv::Calibration A = sv::Calibration::Zero();
  A.leftCols<3>() = 1e-100 * Eigen::Matrix3d::Identity();
  A(0, 3) = 1e300;  // u = 1e300 / 1e-100
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  SM_EXPECT_INVALID((void)sv::project(A, p), "project", "p", "finite pixel");
  SM_EXPECT_INVALID((void)sv::image_jacobian(A, p), "image_jacobian", "p", "finite");
  SM_EXPECT_INVALID((void)sv::camera_centre(A), "camera_centre", "A", "finite optical centre");
  for (const double scale : {1e200, 1e-170}) {
    sv::ImageJacobian J = sv::ImageJacobian::Zero();
    J(0, 0) = scale;
    J(1, 1) = scale;
    const Eigen::Vector3d N = sv::camera_ray_null(J);
    EXPECT_NEAR(std::abs(N.z()), 1.0, 1e-15) << scale;
  }
}

namespace {

// A 3-joint arm whose object Jacobian is the identity, seen by a camera at the origin.
struct Cell {
  sv::ViewObservation observation;
  sv::ViewGoal goal;
  Eigen::Matrix3d J_pos = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d J_rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  Cell() {
    observation.A.leftCols<3>() = Eigen::Matrix3d::Identity();
    observation.p = Eigen::Vector3d(0.1, 0.0, 1.0);
    observation.uv = Eigen::Vector2d(0.1, 0.0);
    observation.size = 10.0;
    goal.depth = 10.0;
  }
};

}  // namespace

// fuzz_view_controller: for J_im rows beyond 1e154 normalized() returned 0 and N_im was the zero
// vector (the command silently wrong); for rows nearly parallel 1 − c² rounded to 0 and the
// task held NaN, reported by TaskSolver::solve.
TEST(FuzzRegression, ViewControllerHugeOrParallelImageAxes) {
  const Eigen::VectorXd lo = Eigen::Vector3d::Constant(-3.0), hi = Eigen::Vector3d::Constant(3.0);
  sv::ViewController controller(sv::ViewController::Params{}, lo, hi);
  Cell cell;
  cell.observation.A(0, 3) = 1e300;  // u = 1e300: J_im row 0 = (1, 0, −1e300)
  (void)controller.step(cell.observation, cell.goal, cell.J_pos, cell.J_rot, cell.q);
  EXPECT_NEAR(controller.camera_ray().norm(), 1.0, 1e-12);
  const sv::ImageJacobian J_im = sv::image_jacobian(cell.observation.A, cell.observation.p);
  EXPECT_LT(std::abs(J_im.row(1).dot(controller.camera_ray())), 1e-12);

  Cell skew;  // a pixel 1e13 px off the principal point: the rows of J_im are 1.4e-13 rad from parallel
  skew.observation.A(0, 3) = 1e13;
  skew.observation.A(1, 3) = 1e13;
  skew.observation.p = Eigen::Vector3d(0.0, 0.0, 1.0);
  SM_EXPECT_INVALID((void)controller.step(skew.observation, skew.goal, skew.J_pos, skew.J_rot, skew.q),
                    "ViewController::step", "observation", "not parallel");
}

// fuzz_view_controller: finite arguments that overflow the task error or q̇ were rejected by
// TaskSolver::solve (e must be finite) or not at all (an infinite q̇).
TEST(FuzzRegression, ViewControllerOverflowIsReportedByStep) {
  const Eigen::VectorXd lo = Eigen::Vector3d::Constant(-3.0), hi = Eigen::Vector3d::Constant(3.0);
  sv::ViewController::Params p;
  p.gain_u = 1e300;
  sv::ViewController huge_gain(p, lo, hi);
  Cell cell;
  cell.goal.uv = Eigen::Vector2d(1e10, 0.0);
  SM_EXPECT_INVALID((void)huge_gain.step(cell.observation, cell.goal, cell.J_pos, cell.J_rot, cell.q), "ViewController::step",
                    "task error");
  p = {};
  p.solver.singular_threshold = 0.0;
  sv::ViewController no_threshold(p, lo, hi);
  const Eigen::Matrix3d tiny = 1e-300 * Eigen::Matrix3d::Identity();
  SM_EXPECT_INVALID((void)no_threshold.step(cell.observation, cell.goal, tiny, tiny, cell.q), "ViewController::step",
                    "finite joint velocity");
  sv::ViewController::Params q;
  q.joint_limit_gain = std::numeric_limits<double>::max();
  SM_EXPECT_INVALID(sv::ViewController(q, lo, hi), "ViewController::Params::validate", "joint_limit_gain");
}
