#include <sensorimotor/robot.hpp>

#include <gtest/gtest.h>

#include <type_traits>

namespace robot = sensorimotor::robot;

// Every interface is pure virtual with a virtual destructor, so deleting an implementation
// through the interface is safe.
static_assert(std::is_abstract_v<robot::Camera>);
static_assert(std::is_abstract_v<robot::JointGroup>);
static_assert(std::is_abstract_v<robot::ArmKinematics>);
static_assert(std::is_abstract_v<robot::MobileBase>);
static_assert(std::is_abstract_v<robot::Clock>);
static_assert(std::has_virtual_destructor_v<robot::Camera>);
static_assert(std::has_virtual_destructor_v<robot::JointGroup>);
static_assert(std::has_virtual_destructor_v<robot::ArmKinematics>);
static_assert(std::has_virtual_destructor_v<robot::MobileBase>);
static_assert(std::has_virtual_destructor_v<robot::Clock>);

namespace {

// A one-joint planar arm of length L rotating about z: the tool is at L (cos q, sin q, 0).
class OneLinkArm final : public robot::ArmKinematics {
 public:
  explicit OneLinkArm(double length) : length_(length) {}
  [[nodiscard]] Eigen::Index dof() const override { return 1; }
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::VectorXd& q) const override {
    Eigen::Isometry3d base_T_tool = Eigen::Isometry3d::Identity();
    base_T_tool.rotate(Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()));
    base_T_tool.translate(Eigen::Vector3d(length_, 0.0, 0.0));
    return base_T_tool;
  }
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const override {
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 1);
    J << -length_ * std::sin(q[0]), length_ * std::cos(q[0]), 0.0, 0.0, 0.0, 1.0;
    return J;
  }

 private:
  double length_;
};

class LoggingBase final : public robot::MobileBase {
 public:
  void command_velocity(const robot::PlanarVelocity& v) override { last = v; ++count; }
  robot::PlanarVelocity last{1.0, 1.0, 1.0};
  int count = 0;
};

}  // namespace

TEST(ArmKinematics, PositionIsTheTranslationOfThePose) {
  const OneLinkArm arm(0.3);
  const robot::ArmKinematics& k = arm;
  Eigen::VectorXd q(1);
  q << 0.5;
  const Eigen::Vector3d p = k.position(q);
  EXPECT_NEAR(p.x(), 0.3 * std::cos(0.5), 1e-15);
  EXPECT_NEAR(p.y(), 0.3 * std::sin(0.5), 1e-15);
  EXPECT_NEAR(p.z(), 0.0, 1e-15);
}

TEST(ArmKinematics, JacobianConventionLinearRowsAreTheDerivativeOfPosition) {
  // The documented convention (rows 0-2 = d position / dq) checked by central differences
  // on the example implementation above.
  const OneLinkArm arm(0.3);
  Eigen::VectorXd q(1), qp(1), qm(1);
  q << 0.7;
  const double h = 1e-6;
  qp << q[0] + h;
  qm << q[0] - h;
  const Eigen::Vector3d fd = (arm.position(qp) - arm.position(qm)) / (2.0 * h);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
  ASSERT_EQ(J.cols(), arm.dof());
  EXPECT_LT((J.topRows<3>().col(0) - fd).norm(), 1e-9);
}

TEST(MobileBase, StopSendsAZeroCommand) {
  LoggingBase base;
  robot::MobileBase& b = base;
  b.stop();
  EXPECT_EQ(base.count, 1);
  EXPECT_EQ(base.last.vx, 0.0);
  EXPECT_EQ(base.last.vy, 0.0);
  EXPECT_EQ(base.last.omega, 0.0);
}

TEST(Frame, DefaultsToAnEmptyImageAtTimeZero) {
  const robot::Frame f;
  EXPECT_TRUE(f.image.empty());
  EXPECT_EQ(f.stamp, 0.0);
}
