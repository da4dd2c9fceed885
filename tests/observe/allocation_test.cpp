// ObjectObserver allocates nothing per step once running. The testbed robot behind the
// interfaces allocates as it renders, so every interface is wrapped and the allocations made
// inside the robot (and the caller's arm mask) are counted apart: a step is the interval
// between two grabs, and its allocations less the robot's must be zero after the first frames.
#include "../segmentation/scene_support.hpp"
#include "allocation_counter.hpp"

#include <sensorimotor/observe.hpp>
#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>

#include <gtest/gtest.h>

#include <cstddef>
#include <type_traits>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;
using sm::test::allocation_count;

namespace {

// Allocations made inside the robot, accumulated by each wrapper call.
struct RobotAllocations {
  std::size_t inside = 0;
  template <class F>
  auto count(F&& f) {
    const std::size_t before = allocation_count();
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      inside += allocation_count() - before;
    } else {
      auto r = f();
      inside += allocation_count() - before;
      return r;
    }
  }
};

class CountedCamera final : public sm::robot::Camera {
 public:
  CountedCamera(sm::robot::Camera& c, RobotAllocations& a) : c_(c), a_(a) { steps.reserve(100000); }
  bool grab_into(sm::robot::Frame& frame) override {
    // A step ends where the next frame is grabbed.
    steps.push_back(allocation_count() - a_.inside);
    return a_.count([&] { return c_.grab_into(frame); });
  }
  [[nodiscard]] cv::Size size() const override { return c_.size(); }
  std::vector<std::size_t> steps;  // allocations outside the robot up to each grab

 private:
  sm::robot::Camera& c_;
  RobotAllocations& a_;
};

class CountedArm final : public sm::robot::JointGroup {
 public:
  CountedArm(sm::robot::JointGroup& g, RobotAllocations& a) : g_(g), a_(a) {}
  [[nodiscard]] Eigen::Index size() const override { return g_.size(); }
  void read_positions(Eigen::VectorXd& q) const override { a_.count([&] { g_.read_positions(q); }); }
  void read_velocities(Eigen::VectorXd& dq) const override { a_.count([&] { g_.read_velocities(dq); }); }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return g_.lower_limits(); }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return g_.upper_limits(); }
  void command_positions(const Eigen::VectorXd& q) override { a_.count([&] { g_.command_positions(q); }); }
  void command_velocities(const Eigen::VectorXd& dq) override { a_.count([&] { g_.command_velocities(dq); }); }

 private:
  sm::robot::JointGroup& g_;
  RobotAllocations& a_;
};

class CountedKinematics final : public sm::robot::ArmKinematics {
 public:
  CountedKinematics(const sm::robot::ArmKinematics& k, RobotAllocations& a) : k_(k), a_(a) {}
  [[nodiscard]] Eigen::Index dof() const override { return k_.dof(); }
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::VectorXd& q) const override {
    return a_.count([&] { return k_.pose(q); });
  }
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const override {
    return a_.count([&] { return k_.jacobian(q); });
  }
  void jacobian_into(const Eigen::VectorXd& q, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const override {
    a_.count([&] { k_.jacobian_into(q, J); });
  }

 private:
  const sm::robot::ArmKinematics& k_;
  RobotAllocations& a_;
};

class CountedClock final : public sm::robot::Clock {
 public:
  CountedClock(sm::robot::Clock& c, RobotAllocations& a) : c_(c), a_(a) {}
  [[nodiscard]] double now() const override { return a_.count([&] { return c_.now(); }); }
  void sleep_until(double t) override { a_.count([&] { c_.sleep_until(t); }); }

 private:
  sm::robot::Clock& c_;
  RobotAllocations& a_;
};

}  // namespace

TEST(ObjectObserverAllocation, StepsAllocateNothingOnceRunning) {
  sm::test::TestbedScene scene(tb::HeldObject::box, 1);
  tb::ObjectWorld& world = scene.world;
  sm::SnapshotSegmenter segmenter(scene.colour, scene.hand);
  RobotAllocations robot;
  CountedCamera camera(world.camera(), robot);
  CountedArm arm(world.arm(), robot);
  CountedKinematics kinematics(world.kinematics(), robot);
  CountedClock clock(scene.clock, robot);
  const sm::ObjectObserver::ArmMask mask = [&](const Eigen::VectorXd& q, cv::Mat& excluded) {
    robot.count([&] { world.arm_exclusion(q, 4.0, excluded); });
  };
  sm::ObjectObserver::Params p;
  p.frame_interval = 1.0 / 15;
  p.placement_time = 3.0;
  p.rotation_time = 5.0;
  sm::ObjectObserver observer(camera, arm, kinematics, clock, segmenter, world.pinhole().calibration(), p, mask);
  std::size_t snapshots = 0;
  const sm::ObservationReport& r = observer.run([&](const sm::Snapshot&, const sm::Segmentation&) { ++snapshots; });
  ASSERT_GE(r.snapshots.size(), 3U) << "the run must store snapshots for the test to cover them";
  ASSERT_EQ(snapshots, r.snapshots.size());
  ASSERT_GE(camera.steps.size(), 20U);
  // The first frames may allocate (the segmenter's first frame, the report's snapshots at
  // run()'s start); every later step allocates nothing outside the robot, snapshot steps too.
  constexpr std::size_t kWarmUp = 3;
  for (std::size_t i = kWarmUp + 1; i < camera.steps.size(); ++i) {
    EXPECT_EQ(camera.steps[i] - camera.steps[i - 1], 0U) << "step " << i;
  }
}
