// A 7-DOF step of ViewController (and a TaskSolver solve) allocates nothing after the first,
// by the heap-allocation counter of tests/support.
#include "allocation_counter.hpp"

#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

namespace servo = sensorimotor::servo;
namespace tb = sensorimotor::testbed;

TEST(Allocation, SevenDofStepAllocatesNothing) {
  const tb::Arm7 arm;
  Eigen::VectorXd q = arm.home();
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  // Inputs prepared outside the counted region, as a robot's drivers would hand them over.
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
  servo::ViewObservation o;
  o.A = arm.camera().calibration();
  o.p = arm.position(q);
  o.uv = *arm.camera().project(o.p);
  o.size = *arm.ball_image_size(q);
  servo::ViewGoal goal;
  goal.uv = arm.camera().principal_point();
  goal.depth = 100.0;
  goal.s_u = 0.2;
  goal.s_v = 0.02;

  for (servo::ViewTask task :
       {servo::ViewTask::centre, servo::ViewTask::depth_rotation, servo::ViewTask::depth_rotation_ray_fixed}) {
    for (servo::DepthLaw law : {servo::DepthLaw::size, servo::DepthLaw::distance}) {
      servo::ViewController::Params p;
      p.task = task;
      p.depth_law = law;
      p.solver.damping_band = 0.05;
      p.solver.max_damping = 0.05;
      servo::ViewController controller(p, lo, hi);
      (void)controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q);  // first step
      const std::size_t before = sensorimotor::test::allocation_count();
      double checksum = 0.0;
      for (int k = 0; k < 100; ++k) {
        o.uv.x() += 0.01;
        const servo::ViewCommand& cmd = controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q);
        checksum += cmd.dq[0];
      }
      EXPECT_EQ(sensorimotor::test::allocation_count() - before, 0U) << "task " << static_cast<int>(task) << " law " << static_cast<int>(law);
      EXPECT_TRUE(std::isfinite(checksum));
    }
  }

  servo::TaskSolver solver;
  const Eigen::MatrixXd Jt = J.topRows<5>();
  const Eigen::VectorXd e = Eigen::VectorXd::Ones(5), z = Eigen::VectorXd::Ones(7);
  (void)solver.solve(Jt, e, z);
  const std::size_t before = sensorimotor::test::allocation_count();
  for (int k = 0; k < 100; ++k) (void)solver.solve(Jt, e, z);
  EXPECT_EQ(sensorimotor::test::allocation_count() - before, 0U);
}
