#include <sensorimotor/body.hpp>
#include <sensorimotor/motor/joint_range.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace sm = sensorimotor;

namespace {

using sensorimotor::test::vec;

sm::VisuomotorMemory one_record_memory(const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a) {
  sm::VisuomotorMemory::Params p;
  p.capacity = 4;
  p.head_joints = q_h.size();
  p.arm_joints = q_a.size();
  sm::VisuomotorMemory memory(p);
  sm::VisuomotorRecord r;
  r.salient_point = {10.0, 10.0};
  r.body_image = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(200));
  r.body_mask = cv::Mat(4, 4, CV_8UC1, cv::Scalar(255));
  r.head_posture = q_h;
  r.arm_posture = q_a;
  memory.add(r);
  return memory;
}

sm::BabblingPattern::Params babbling(double attraction, bool move_head) {
  sm::BabblingPattern::Params p;
  p.babbling.head_home = vec({0.0, 0.0});
  p.babbling.arm_home = vec({0.0, 0.0, 0.0});
  p.babbling.attraction_rate = attraction;
  p.babbling.seed = 17;
  p.move_head = move_head;
  p.head_lower = vec({-0.6, -0.45});
  p.head_upper = vec({0.6, 0.45});
  p.arm_lower = vec({-1.0, -0.2, -1.2});
  p.arm_upper = vec({1.0, 2.0, 1.2});
  return p;
}

}  // namespace

TEST(PeriodicPattern, RectangularAndSinusoidalFollowTheClosedForm) {
  sm::PeriodicPattern::Params p;
  p.period = 4.0;
  p.amplitude = 0.4;
  p.head_home = vec({0.1, -0.2});
  p.arm_home = vec({0.0, 0.3, 0.9});
  p.arm_active = {true, false, true};
  sm::PeriodicPattern rect(p);
  p.shape = sm::PeriodicPattern::Shape::sinusoidal;
  sm::PeriodicPattern sine(p);
  const sm::VisuomotorMemory memory;
  for (const double t : {0.3, 1.0, 2.5, 3.9, 6.2}) {
    const double s = std::sin(2.0 * M_PI * t / 4.0);
    const sm::PostureTargets r = rect.targets(t, memory);
    const sm::PostureTargets q = sine.targets(t, memory);
    EXPECT_EQ(r.head, p.head_home);
    EXPECT_NEAR(r.arm[0], 0.4 * (s >= 0 ? 1.0 : -1.0), 1e-12) << t;
    EXPECT_NEAR(r.arm[1], 0.3, 1e-12);                              // inactive
    EXPECT_NEAR(r.arm[2], std::min(1.0, 0.9 + 0.4 * (s >= 0 ? 1.0 : -1.0)), 1e-12);  // clamped to [-1, 1]
    EXPECT_NEAR(q.arm[0], 0.4 * s, 1e-12) << t;
    EXPECT_NEAR(q.arm[2], std::min(1.0, 0.9 + 0.4 * s), 1e-12);
  }
}

TEST(BabblingPattern, NewArmTargetEveryHalfArmPeriodNewHeadEveryHalfHeadPeriod) {
  sm::BabblingPattern pattern(babbling(0.0, true));
  const sm::VisuomotorMemory memory;
  sm::PostureTargets last = pattern.targets(0.0, memory);
  int arm_changes = 0, head_changes = 0;
  for (int i = 1; i <= 400; ++i) {  // 40 s in command intervals of 0.1 s
    const sm::PostureTargets now = pattern.targets(i * 0.1, memory);
    const bool arm_changed = (now.arm - last.arm).norm() > 0.0;
    const bool head_changed = (now.head - last.head).norm() > 0.0;
    if (arm_changed) {
      EXPECT_EQ(i % 20, 0) << "arm target changed at t=" << i * 0.1;
    }
    if (head_changed) {
      EXPECT_EQ(i % 100, 0) << "head target changed at t=" << i * 0.1;
    }
    arm_changes += arm_changed;
    head_changes += head_changed;
    EXPECT_LE(now.arm.cwiseAbs().maxCoeff(), 1.0);
    EXPECT_EQ(now.mode, sm::BabblingMode::global);
    last = now;
  }
  EXPECT_EQ(arm_changes, 20);  // T_a / 2 = 2 s
  EXPECT_EQ(head_changes, 4);  // T_h / 2 = 10 s

  sm::BabblingPattern still_head(babbling(0.0, false));
  for (int i = 0; i <= 300; ++i) EXPECT_EQ(still_head.targets(i * 0.1, memory).head, vec({0.0, 0.0}));
}

TEST(BabblingPattern, FullAttractionBabblesAroundTheRecalledArmPosture) {
  // One record: its arm posture (rad) normalises to n = (0.5, 0.25, -0.5) in [-1, 1].
  const Eigen::VectorXd lo = vec({-1.0, -0.2, -1.2}), hi = vec({1.0, 2.0, 1.2});
  const Eigen::VectorXd n = vec({0.5, 0.25, -0.5});
  const sm::VisuomotorMemory memory = one_record_memory(vec({0.1, 0.0}), sm::denormalize(n, lo, hi));
  sm::BabblingPattern pattern(babbling(1.0, false));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(3), sq = Eigen::VectorXd::Zero(3);
  const int draws = 2000;
  for (int i = 0; i < draws; ++i) {
    const sm::PostureTargets t = pattern.targets(2.0 * i, memory);  // a new arm target each call
    ASSERT_EQ(t.mode, sm::BabblingMode::local);
    sum += t.arm;
    sq += t.arm.cwiseProduct(t.arm);
  }
  const Eigen::VectorXd mean = sum / draws;
  const Eigen::VectorXd sd = (sq / draws - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(mean[j], n[j], 4 * 0.1 / std::sqrt(draws)) << j;  // S_l: σ = 0.1
    EXPECT_NEAR(sd[j], 0.1, 0.01) << j;
  }
  // An empty memory has nothing to recall: global mode around home.
  sm::BabblingPattern empty(babbling(1.0, false));
  EXPECT_EQ(empty.targets(0.0, sm::VisuomotorMemory()).mode, sm::BabblingMode::global);
}

TEST(MotorPattern, RejectsBadParameters) {
  sm::PeriodicPattern::Params p;
  p.head_home = vec({0.0});
  p.arm_home = vec({0.0, 0.0});
  p.period = 0.0;
  SM_EXPECT_INVALID((void)sm::PeriodicPattern(p), "PeriodicPattern::Params", "period");
  p.period = 4.0;
  p.arm_home = vec({1.5, 0.0});
  SM_EXPECT_INVALID((void)sm::PeriodicPattern(p), "arm_home[0]");
  p.arm_home = vec({0.0, 0.0});
  p.arm_active = {true};
  SM_EXPECT_INVALID((void)sm::PeriodicPattern(p), "arm_active", "2 elements");
  sm::PeriodicPattern ok([] {
    sm::PeriodicPattern::Params q;
    q.head_home = vec({0.0});
    q.arm_home = vec({0.0});
    return q;
  }());
  SM_EXPECT_INVALID((void)ok.targets(NAN, sm::VisuomotorMemory()), "PeriodicPattern::targets", "t");

  auto b = babbling(0.0, true);
  b.arm_period = -1.0;
  SM_EXPECT_INVALID((void)sm::BabblingPattern(b), "BabblingPattern::Params", "arm_period");
  b = babbling(0.0, true);
  b.head_lower = vec({0.6, -0.45});
  SM_EXPECT_INVALID((void)sm::BabblingPattern(b), "head_lower[0]");
  b = babbling(0.0, true);
  b.arm_upper = vec({1.0});
  SM_EXPECT_INVALID((void)sm::BabblingPattern(b), "arm_upper", "3 elements");
}

// A copy of a babbling pattern draws what the original draws from then on, recalling through
// its own state (the recall it holds is bound to the copy, not to the original).
TEST(BabblingPattern, CopiesContinueTheSameSequenceIndependently) {
  const Eigen::VectorXd lo = vec({-1.0, -0.2, -1.2}), hi = vec({1.0, 2.0, 1.2});
  const sm::VisuomotorMemory memory = one_record_memory(vec({0.1, 0.0}), sm::denormalize(vec({0.5, 0.25, -0.5}), lo, hi));
  sm::BabblingPattern original(babbling(0.5, true));
  for (int i = 0; i < 5; ++i) (void)original.targets(2.0 * i, memory);
  sm::BabblingPattern copy = original;
  sm::BabblingPattern assigned(babbling(0.0, false));
  assigned = original;
  int local = 0;
  for (int i = 5; i < 200; ++i) {
    const sm::PostureTargets a = original.targets(2.0 * i, memory);
    const sm::PostureTargets& b = copy.targets(2.0 * i, memory);
    const sm::PostureTargets& c = assigned.targets(2.0 * i, memory);
    ASSERT_EQ(a.arm, b.arm) << i;
    ASSERT_EQ(a.head, b.head) << i;
    ASSERT_EQ(a.arm, c.arm) << i;
    local += a.mode == sm::BabblingMode::local;
  }
  EXPECT_GT(local, 50);  // body attraction took part
}
