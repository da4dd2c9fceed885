#include <sensorimotor/robot.hpp>

#include <gtest/gtest.h>

#include <optional>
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

// A camera that writes a counter into one reused buffer of its own, and hands that buffer
// out the careless way (frame.image = buffer_): what a Frame copy must survive.
class CountingCamera final : public robot::Camera {
 public:
  bool grab_into(robot::Frame& frame) override {
    if (count_ == 3) return false;
    buffer_.setTo(cv::Scalar::all(++count_));
    frame.image = buffer_;
    frame.stamp = count_;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return buffer_.size(); }

 private:
  cv::Mat buffer_ = cv::Mat(4, 6, CV_8UC3);
  int count_ = 0;
};

// One joint at q = 2 t moving at 2 rad/s, t set by the test.
class RampJoint final : public robot::JointGroup {
 public:
  double t = 0.0;
  [[nodiscard]] Eigen::Index size() const override { return 1; }
  void read_positions(Eigen::VectorXd& q) const override { q.setConstant(1, 2.0 * t); }
  void read_velocities(Eigen::VectorXd& dq) const override { dq.setConstant(1, 2.0); }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return Eigen::VectorXd::Constant(1, -10.0); }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return Eigen::VectorXd::Constant(1, 10.0); }
  void command_positions(const Eigen::VectorXd&) override {}
  void command_velocities(const Eigen::VectorXd&) override {}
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

TEST(Camera, GrabReturnsEachFrameUntilTheStreamEnds) {
  CountingCamera camera;
  robot::Camera& c = camera;
  const std::optional<robot::Frame> first = c.grab();
  ASSERT_TRUE(first.has_value());
  const robot::Frame kept = *first;  // a copy owns its pixels
  const std::optional<robot::Frame> second = c.grab();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(kept.stamp, 1.0);
  EXPECT_EQ(kept.image.at<cv::Vec3b>(2, 3)[0], 1) << "the kept copy was overwritten by the next grab";
  EXPECT_EQ(second->stamp, 2.0);
  robot::Frame reused;
  EXPECT_TRUE(c.grab_into(reused));
  EXPECT_EQ(reused.image.at<cv::Vec3b>(0, 0)[2], 3);
  EXPECT_FALSE(c.grab().has_value());
  EXPECT_FALSE(c.grab_into(reused));
  EXPECT_EQ(reused.stamp, 3.0) << "an ended stream leaves the frame unchanged";
}

TEST(JointGroup, ReadsIntoCallerStorageAndConvenienceFormsAgree) {
  RampJoint joint;
  const robot::JointGroup& g = joint;
  joint.t = 0.25;
  Eigen::VectorXd q;
  g.read_positions(q);
  ASSERT_EQ(q.size(), 1);
  EXPECT_EQ(q[0], 0.5);
  const double* storage = q.data();
  joint.t = 1.5;
  g.read_positions(q);
  EXPECT_EQ(q.data(), storage) << "a vector of the right size is reused";
  EXPECT_EQ(q[0], 3.0);
  EXPECT_EQ(g.positions()[0], 3.0);
  EXPECT_EQ(g.velocities()[0], 2.0);
}
