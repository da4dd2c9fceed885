#include <sensorimotor/body.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

sm::BodyDefinition::Params body_params(Eigen::Index head, Eigen::Index arm, std::size_t capacity) {
  sm::BodyDefinition::Params p;
  p.memory.capacity = capacity;
  p.memory.head_joints = head;
  p.memory.arm_joints = arm;
  return p;
}

sm::BodyExplorer::Params explorer_params(double duration, std::size_t records, double kp = 6.0) {
  sm::BodyExplorer::Params p;
  p.duration = duration;
  p.target_records = records;
  p.head_pid = sm::PidController::Params::uniform(tb::ArmWorld::kHeadJoints, kp, 0.0, 0.0, 1.5);
  p.arm_pid = sm::PidController::Params::uniform(tb::ArmWorld::kArmJoints, kp, 0.0, 0.0, 1.5);
  return p;
}

std::unique_ptr<sm::PeriodicPattern> shoulder_rectangle() {
  sm::PeriodicPattern::Params p;
  p.head_home = Eigen::VectorXd::Zero(2);
  p.arm_home = Eigen::VectorXd::Zero(3);
  p.arm_active = {true, false, false};
  return std::make_unique<sm::PeriodicPattern>(p);
}

}  // namespace

TEST(BodyExplorer, StopsWhenTheMemoryHoldsTheTargetAndEveryRecordIsTheArm) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, tb::ArmWorld::Params{});
  auto pattern = shoulder_rectangle();
  sm::BodyDefinition body(body_params(2, 3, 10));
  sm::BodyExplorer explorer(world.camera(), world.head(), world.arm(), clock, *pattern, body, explorer_params(120.0, 10));
  int body_records = 0;
  const sm::ExplorationReport report = explorer.run([&](const sm::BodyObservation& o, double) {
    if (o.stored) body_records += 2 * cv::countNonZero(o.blob_mask & world.body_mask()) >= cv::countNonZero(o.blob_mask);
  });
  EXPECT_TRUE(report.filled);
  EXPECT_FALSE(report.camera_ended);
  EXPECT_EQ(body.memory().size(), 10U);
  EXPECT_EQ(report.records, 10U);
  EXPECT_EQ(body_records, 10);
  EXPECT_LT(report.elapsed, 120.0);
  EXPECT_NEAR(static_cast<double>(report.frames), report.elapsed * 30.0, 2.0);  // one frame per 1/30 s
  EXPECT_NEAR(clock.now(), report.elapsed, 1e-9);
}

TEST(BodyExplorer, StopsAtTheDurationWhenNothingCanBeLearnt) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, tb::ArmWorld::Params{});
  auto pattern = shoulder_rectangle();
  sm::BodyDefinition body(body_params(2, 3, 10));
  // Zero gains: the arm never moves, so nothing correlates.
  sm::BodyExplorer explorer(world.camera(), world.head(), world.arm(), clock, *pattern, body, explorer_params(5.0, 10, 0.0));
  const sm::ExplorationReport report = explorer.run();
  EXPECT_FALSE(report.filled);
  EXPECT_EQ(report.records, 0U);
  EXPECT_GE(report.elapsed, 5.0);
  EXPECT_LT(report.elapsed, 5.05);
}

TEST(BodyExplorer, EndsWithTheCameraStreamAndCommandsThroughTheInterfaces) {
  tb::DeterministicClock clock;
  std::vector<sm::robot::Frame> frames;
  for (int i = 1; i <= 12; ++i) frames.push_back({cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(90)), i / 30.0});
  tb::RecordedCamera camera(frames);
  Eigen::VectorXd lo = -Eigen::VectorXd::Ones(2), hi = Eigen::VectorXd::Ones(2);
  tb::RecordedJointGroup head(clock, {{0.0, Eigen::VectorXd::Zero(2)}}, lo, hi);
  tb::RecordedJointGroup arm(clock, {{0.0, Eigen::VectorXd::Zero(2)}}, lo, hi);
  auto pattern = [] {
    sm::PeriodicPattern::Params p;
    p.head_home = Eigen::VectorXd::Zero(2);
    p.arm_home = Eigen::VectorXd::Zero(2);
    return std::make_unique<sm::PeriodicPattern>(p);
  }();
  sm::BodyDefinition body(body_params(2, 2, 5));
  auto ep = explorer_params(60.0, 5);
  ep.head_pid = sm::PidController::Params::uniform(2, 6.0, 0.0, 0.0, 1.5);
  ep.arm_pid = sm::PidController::Params::uniform(2, 6.0, 0.0, 0.0, 1.5);
  sm::BodyExplorer explorer(camera, head, arm, clock, *pattern, body, ep);
  const sm::ExplorationReport report = explorer.run();
  EXPECT_TRUE(report.camera_ended);
  EXPECT_EQ(report.frames, 12U);
  // Velocity commands every 20 ms: about 50 per second of the 0.4 s run, for both groups.
  EXPECT_GE(arm.commands().size(), 18U);
  EXPECT_EQ(arm.commands().front().kind, tb::JointCommand::Kind::velocity);
  // The rectangular target of the arm's first joint is +0.4 (normalised) = 0.4 rad here;
  // the first command is K_p e = 6 * 0.4.
  EXPECT_NEAR(arm.commands().front().values[0], 1.5, 1e-12);  // saturated at 1.5 rad/s
  EXPECT_NEAR(head.commands().front().values.norm(), 0.0, 1e-12);
}

TEST(BodyExplorer, RejectsGroupsThatDoNotMatchTheMemory) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, tb::ArmWorld::Params{});
  auto pattern = shoulder_rectangle();
  sm::BodyDefinition wrong(body_params(2, 4, 10));
  SM_EXPECT_INVALID(sm::BodyExplorer(world.camera(), world.head(), world.arm(), clock, *pattern, wrong, explorer_params(1.0, 1)),
                    "BodyExplorer", "arm.size()");
  sm::BodyDefinition body(body_params(2, 3, 10));
  auto ep = explorer_params(1.0, 1);
  ep.arm_pid = sm::PidController::Params::uniform(2, 1.0, 0.0, 0.0, 1.0);
  SM_EXPECT_INVALID(sm::BodyExplorer(world.camera(), world.head(), world.arm(), clock, *pattern, body, ep), "BodyExplorer",
                    "arm_pid");
  ep = explorer_params(1.0, 1);
  ep.execution_interval = 0.0;
  SM_EXPECT_INVALID(sm::BodyExplorer(world.camera(), world.head(), world.arm(), clock, *pattern, body, ep),
                    "BodyExplorer::Params", "execution_interval");
}
