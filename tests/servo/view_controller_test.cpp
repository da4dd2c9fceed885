// ViewController (001 eq. 4–11): closed loop on the testbed arm, the rows it promises, null-
// space motion that leaves the image point alone, behaviour through a singularity, bad input.
#include "servo_test_support.hpp"

#include <sensorimotor/servo/image_jacobian.hpp>
#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace servo = sensorimotor::servo;
namespace tb = sensorimotor::testbed;

namespace {

// The arm and its camera in one place; observe() plays the vision system (exact projection).
struct Rig {
  tb::Arm7 arm;
  Eigen::VectorXd q = arm.home();

  [[nodiscard]] servo::ViewObservation observe() const {
    servo::ViewObservation o;
    o.A = arm.camera().calibration();
    o.p = arm.position(q);
    o.uv = *arm.camera().project(o.p);
    o.size = *arm.ball_image_size(q);
    return o;
  }
  [[nodiscard]] double distance() const { return (arm.position(q) - arm.camera().centre_base()).norm(); }
  const servo::ViewCommand& step(servo::ViewController& c, const servo::ViewGoal& goal) {
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
    return c.step(observe(), goal, J.topRows<3>(), J.bottomRows<3>(), q);
  }
};

servo::ViewController::Params params_for(servo::ViewTask task, servo::DepthLaw law = servo::DepthLaw::size) {
  servo::ViewController::Params p;
  p.task = task;
  p.depth_law = law;
  return p;
}

// ω = a j_u + b j_v + c N_im, solved independently of the controller's [j_u j_v]^#.
Eigen::Vector3d rotation_components(const servo::ImageJacobian& J_im, const Eigen::Vector3d& N,
                                    const Eigen::Vector3d& omega) {
  Eigen::Matrix3d basis;
  basis << J_im.row(0).transpose().normalized(), J_im.row(1).transpose().normalized(), N;
  return basis.fullPivLu().solve(omega);
}

}  // namespace

TEST(ViewController, ClosedLoopCentresTheBallAtTheGoalSize) {
  Rig rig;
  servo::ViewController controller(params_for(servo::ViewTask::centre), rig.arm.lower_limits(),
                                   rig.arm.upper_limits());
  servo::ViewGoal goal;
  goal.uv = rig.arm.camera().principal_point();
  goal.depth = 110.0;  // px, the ball starts at about 70 px
  const servo::ViewObservation start = rig.observe();
  ASSERT_GT((start.uv - goal.uv).norm(), 50.0);
  ASSERT_GT(std::abs(start.size - goal.depth) / goal.depth, 0.2);
  const double dt = 0.01;
  for (int k = 0; k < 1000; ++k) {
    const servo::ViewCommand& cmd = rig.step(controller, goal);
    ASSERT_TRUE(cmd.full_rank());
    rig.q += Eigen::VectorXd(cmd.dq) * dt;
  }
  const servo::ViewObservation end = rig.observe();
  EXPECT_LE((end.uv - goal.uv).norm(), 1.0);
  EXPECT_LE(std::abs(end.size - goal.depth) / goal.depth, 0.02);
  for (int i = 0; i < 7; ++i) {
    EXPECT_GT(rig.q[i], rig.arm.lower_limits()[i]);
    EXPECT_LT(rig.q[i], rig.arm.upper_limits()[i]);
  }
}

TEST(ViewController, ClosedLoopDistanceLawReachesTheGoalDistance) {
  Rig rig;
  servo::ViewController controller(params_for(servo::ViewTask::depth_rotation, servo::DepthLaw::distance),
                                   rig.arm.lower_limits(), rig.arm.upper_limits());
  servo::ViewGoal goal;
  goal.uv = rig.arm.camera().principal_point() + Eigen::Vector2d(-40.0, 25.0);
  goal.depth = 0.40;  // m
  ASSERT_GT(std::abs(rig.distance() - goal.depth), 0.1);
  for (int k = 0; k < 1000; ++k) rig.q += Eigen::VectorXd(rig.step(controller, goal).dq) * 0.01;
  EXPECT_LE((rig.observe().uv - goal.uv).norm(), 1.0);
  EXPECT_LE(std::abs(rig.distance() - goal.depth) / goal.depth, 0.02);
}

TEST(ViewController, CommandAchievesEveryTaskRow) {
  Rig rig;
  servo::ViewGoal goal;
  goal.uv = rig.arm.camera().principal_point();
  goal.depth = 100.0;
  goal.s_u = 0.2;
  goal.s_v = 0.02;
  for (servo::ViewTask task :
       {servo::ViewTask::centre, servo::ViewTask::depth_rotation, servo::ViewTask::depth_rotation_ray_fixed}) {
    servo::ViewController controller(params_for(task), rig.arm.lower_limits(), rig.arm.upper_limits());
    const servo::ViewObservation o = rig.observe();
    const servo::ViewCommand cmd = rig.step(controller, goal);
    ASSERT_TRUE(cmd.full_rank());
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = rig.arm.jacobian(rig.q);
    const Eigen::VectorXd dq = cmd.dq;
    const Eigen::Vector3d v = J.topRows<3>() * dq;
    const Eigen::Vector3d omega = J.bottomRows<3>() * dq;
    const servo::ImageJacobian J_im = servo::image_jacobian(o.A, o.p);
    const Eigen::Vector3d N = (o.p - rig.arm.camera().centre_base()).normalized();  // away from the camera
    EXPECT_LE((controller.camera_ray() - N).norm(), 1e-12);
    // eq. (8): u̇ = K_u (u_d − u), v̇ = K_v (v_d − v); speed along the ray −K_d (size_d − size).
    EXPECT_LE((J_im * v - (goal.uv - o.uv)).norm(), 1e-9 * (goal.uv - o.uv).norm());
    EXPECT_NEAR(N.dot(v), -0.002 * (goal.depth - o.size), 1e-11);
    if (task != servo::ViewTask::centre) {
      const Eigen::Vector3d c = rotation_components(J_im, N, omega);
      EXPECT_NEAR(c[0], 0.2, 1e-9);
      EXPECT_NEAR(c[1], 0.02, 1e-9);
      if (task == servo::ViewTask::depth_rotation_ray_fixed) {
        EXPECT_NEAR(c[2], 0.0, 1e-9);
      }
    }
    EXPECT_EQ(cmd.rows, task == servo::ViewTask::centre ? 3 : task == servo::ViewTask::depth_rotation ? 5 : 6);
  }
}

TEST(ViewController, NullSpaceMotionLeavesTheImagePointWhereItIs) {
  Rig rig;
  servo::ViewController controller(params_for(servo::ViewTask::depth_rotation), rig.arm.lower_limits(),
                                   rig.arm.upper_limits());
  const Eigen::VectorXd lo = rig.arm.lower_limits(), hi = rig.arm.upper_limits();
  auto barrier = [&](const Eigen::VectorXd& q) {  // H(q) of joint_limit_avoidance()
    double H = 0.0;
    for (int i = 0; i < 7; ++i) {
      const double range = hi[i] - lo[i];
      H -= range / 3.0 * std::log(std::cos(3.0 * (q[i] - 0.5 * (hi[i] + lo[i])) / range));
    }
    return H;
  };
  const servo::ViewObservation start = rig.observe();
  const Eigen::Matrix3d R0 = rig.arm.pose(rig.q).linear();
  const double H0 = barrier(rig.q);
  const Eigen::VectorXd q0 = rig.q;
  const double dt = 0.002;
  for (int k = 0; k < 500; ++k) {
    const servo::ViewObservation o = rig.observe();
    servo::ViewGoal at_rest;  // the primary task asks for no motion: e = 0
    at_rest.uv = o.uv;
    at_rest.depth = o.size;
    const servo::ViewCommand& cmd = controller.step(o, at_rest, rig.arm.jacobian(rig.q).topRows<3>(),
                                                    rig.arm.jacobian(rig.q).bottomRows<3>(), rig.q);
    ASSERT_GT(Eigen::VectorXd(cmd.q_n).norm(), 0.0);
    EXPECT_LE((controller.task_matrix() * cmd.dq).norm(), 1e-9 * cmd.q_n.norm());
    rig.q += Eigen::VectorXd(cmd.dq) * dt;
  }
  const servo::ViewObservation end = rig.observe();
  EXPECT_GT((rig.q - q0).norm(), 0.05);  // the arm did move
  EXPECT_LT(barrier(rig.q), H0);          // toward mid-range
  EXPECT_LE((end.uv - start.uv).norm(), 0.05);  // second-order drift of 1 s of Euler steps only
  EXPECT_LE(std::abs(end.size - start.size), 0.01);
  // The depth rotations stayed at rest too: the only rotation left is about the ray.
  const Eigen::AngleAxisd turn(rig.arm.pose(rig.q).linear() * R0.transpose());
  const Eigen::Vector3d N = (end.p - rig.arm.camera().centre_base()).normalized();
  EXPECT_GT(std::abs(turn.axis().dot(N)), 0.99);
}

TEST(ViewController, StaysFiniteAndContinuousThroughASingularity) {
  // J_pos(t) loses rank 1 at t = 0: its columns lose their component along w.
  std::mt19937_64 rng(67);
  const servo::test::TestCamera cam = servo::test::random_camera(rng);
  servo::ViewObservation o;
  o.A = cam.A();
  o.p = cam.point(0.05, -0.03, 0.6);
  o.uv = servo::project(o.A, o.p) + Eigen::Vector2d(12.0, -7.0);
  o.size = 90.0;
  servo::ViewGoal goal;
  goal.uv = servo::project(o.A, o.p);
  goal.depth = 100.0;
  const Eigen::Matrix3Xd J0 = servo::test::random_matrix(rng, 3, 7);
  const Eigen::Vector3d w = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::VectorXd c = servo::test::random_vector(rng, 7).normalized();
  const Eigen::Matrix3Xd J_flat = J0 - w * (w.transpose() * J0);
  const Eigen::Matrix3Xd J_rot = servo::test::random_matrix(rng, 3, 7);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(7, -2.0), hi = Eigen::VectorXd::Constant(7, 2.0);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);

  auto sweep = [&](const servo::TaskSolver::Params& solver, bool& saw_drop) {
    servo::ViewController::Params p = params_for(servo::ViewTask::centre);
    p.joint_limit_gain = 0.0;
    p.solver = solver;
    servo::ViewController controller(p, lo, hi);
    double largest = 0.0;
    Eigen::VectorXd previous;
    saw_drop = false;
    for (int k = -100; k <= 100; ++k) {
      const Eigen::Matrix3Xd J_pos = J_flat + (1e-3 * k) * w * c.transpose();
      const servo::ViewCommand& cmd = controller.step(o, goal, J_pos, J_rot, q);
      EXPECT_TRUE(cmd.dq.allFinite());
      if (!cmd.full_rank()) {
        saw_drop = true;
        EXPECT_EQ(cmd.rank, 2);
        EXPECT_LE(cmd.sigma_min, 1e-6);
      }
      if (previous.size() > 0) largest = std::max(largest, (Eigen::VectorXd(cmd.dq) - previous).norm());
      previous = cmd.dq;
    }
    return largest;
  };
  servo::TaskSolver::Params damped;
  damped.damping_band = 0.05;
  damped.max_damping = 0.05;
  bool drop_damped = false, drop_plain = false;
  const double step_damped = sweep(damped, drop_damped);
  const double step_plain = sweep(servo::TaskSolver::Params(), drop_plain);
  EXPECT_TRUE(drop_damped);
  EXPECT_TRUE(drop_plain);
  EXPECT_LT(step_damped, 1.0);             // rad/s per 1e-3 change of the Jacobian
  EXPECT_GT(step_plain, 20.0 * step_damped);  // undamped: the 1/σ blow-up
}

TEST(ViewController, RejectsBadInput) {
  Rig rig;
  const Eigen::VectorXd lo = rig.arm.lower_limits(), hi = rig.arm.upper_limits();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  servo::ViewController controller(params_for(servo::ViewTask::depth_rotation), lo, hi);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = rig.arm.jacobian(rig.q);
  const Eigen::Matrix3Xd J_pos = J.topRows<3>(), J_rot = J.bottomRows<3>();
  servo::ViewGoal goal;
  goal.uv = rig.arm.camera().principal_point();
  goal.depth = 100.0;
  const servo::ViewObservation o = rig.observe();
  const char* fn = "ViewController::step";

  SM_EXPECT_INVALID(controller.step(o, goal, J_pos.leftCols(6), J_rot, rig.q), fn, "J_pos", "3x7");
  SM_EXPECT_INVALID(controller.step(o, goal, J_pos, J_rot.leftCols(6), rig.q), fn, "J_rot");
  SM_EXPECT_INVALID(controller.step(o, goal, J_pos, J_rot, rig.q.head(6)), fn, "q", "7 elements");
  Eigen::VectorXd q_nan = rig.q;
  q_nan[2] = nan;
  SM_EXPECT_INVALID(controller.step(o, goal, J_pos, J_rot, q_nan), fn, "q", "finite");
  Eigen::Matrix3Xd J_nan = J_pos;
  J_nan(1, 4) = nan;
  SM_EXPECT_INVALID(controller.step(o, goal, J_nan, J_rot, rig.q), fn, "J_pos", "finite");
  servo::ViewObservation bad = o;
  bad.uv.x() = nan;
  SM_EXPECT_INVALID(controller.step(bad, goal, J_pos, J_rot, rig.q), fn, "observation.uv");
  bad = o;
  bad.size = 0.0;
  SM_EXPECT_INVALID(controller.step(bad, goal, J_pos, J_rot, rig.q), fn, "observation.size");
  bad = o;
  bad.p = rig.arm.camera().centre_base() - (o.p - rig.arm.camera().centre_base());  // behind the camera
  SM_EXPECT_INVALID(controller.step(bad, goal, J_pos, J_rot, rig.q), fn, "observation.p", "in front");
  bad = o;
  bad.A.setZero();
  SM_EXPECT_INVALID(controller.step(bad, goal, J_pos, J_rot, rig.q), fn, "observation.A");
  servo::ViewGoal bad_goal = goal;
  bad_goal.depth = -1.0;
  SM_EXPECT_INVALID(controller.step(o, bad_goal, J_pos, J_rot, rig.q), fn, "goal.depth");
  bad_goal = goal;
  bad_goal.s_u = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID(controller.step(o, bad_goal, J_pos, J_rot, rig.q), fn, "goal.s_u");

  SM_EXPECT_INVALID(servo::ViewController(params_for(servo::ViewTask::centre), lo, hi.head(6)), "ViewController",
                    "q_max");
  SM_EXPECT_INVALID(servo::ViewController(params_for(servo::ViewTask::centre), hi, lo), "ViewController", "q_min[0]");
  SM_EXPECT_INVALID(servo::ViewController(params_for(servo::ViewTask::centre), Eigen::VectorXd(), Eigen::VectorXd()),
                    "ViewController", "q_min");
  SM_EXPECT_INVALID(servo::ViewController(params_for(servo::ViewTask::centre), Eigen::VectorXd::Zero(17),
                                          Eigen::VectorXd::Ones(17)),
                    "ViewController", "q_min");
  servo::ViewController::Params p = params_for(servo::ViewTask::centre);
  p.gain_u = -1.0;
  SM_EXPECT_INVALID(servo::ViewController(p, lo, hi), "ViewController::Params::validate", "gain_u");
  p = params_for(servo::ViewTask::centre);
  p.joint_limit_gain = nan;
  SM_EXPECT_INVALID(servo::ViewController(p, lo, hi), "ViewController::Params::validate", "joint_limit_gain");
  p = params_for(servo::ViewTask::centre);
  p.solver.damping_band = 0.1;
  SM_EXPECT_INVALID(servo::ViewController(p, lo, hi), "TaskSolver::Params::validate", "max_damping");
}
