// Once running, a whole body-exploration step allocates nothing: BodyExplorer (PID, motor
// intention with body attraction), BodyDefinition (saliency, per-region correlation, log-polar
// cut, memory record, view shift) on a robot whose own I/O allocates nothing either. Counted
// by the heap-allocation counter of tests/support over every frame of the second half of a
// 40 s run, a half in which records are stored and view-shift pairs are kept.
#include "allocation_counter.hpp"

#include <sensorimotor/body.hpp>
#include <sensorimotor/testbed/clock.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace sm = sensorimotor;

namespace {

// Joints that integrate their velocity command on the robot's clock, within ±limit rad.
class ToyJoints final : public sm::robot::JointGroup {
 public:
  ToyJoints(const sm::robot::Clock& clock, Eigen::Index n, double limit)
      : clock_(&clock), q_(Eigen::VectorXd::Zero(n)), dq_(Eigen::VectorXd::Zero(n)), limit_(limit), synced_(clock.now()) {}
  [[nodiscard]] Eigen::Index size() const override { return q_.size(); }
  void read_positions(Eigen::VectorXd& q) const override {
    sync();
    q = q_;
  }
  void read_velocities(Eigen::VectorXd& dq) const override {
    sync();
    dq = dq_;
  }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return Eigen::VectorXd::Constant(q_.size(), -limit_); }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return Eigen::VectorXd::Constant(q_.size(), limit_); }
  void command_positions(const Eigen::VectorXd& q) override {
    sync();
    q_ = q.cwiseMax(-limit_).cwiseMin(limit_);
  }
  void command_velocities(const Eigen::VectorXd& dq) override {
    sync();
    dq_ = dq;
  }
  // The positions now, without a copy.
  const Eigen::VectorXd& q() const {
    sync();
    return q_;
  }

 private:
  void sync() const {
    const double dt = clock_->now() - synced_;
    for (Eigen::Index j = 0; j < q_.size(); ++j) q_[j] = std::clamp(q_[j] + dq_[j] * dt, -limit_, limit_);
    synced_ = clock_->now();
  }

  const sm::robot::Clock* clock_;
  mutable Eigen::VectorXd q_;
  Eigen::VectorXd dq_;
  double limit_;
  mutable double synced_;
};

// A pan/tilt head over a textured wall, with a red disk for the arm, written straight into the
// caller's frame (rows copied from the wall, the disk painted): no allocation once the frame
// has its size. The view's top-left on the wall moves 200 px per rad of pan or tilt; the disk
// is at wall (200, 150) + (40 q_a0, 30 q_a1) px.
class ToyCamera final : public sm::robot::Camera {
 public:
  static constexpr int kWidth = 160, kHeight = 120;

  ToyCamera(const sm::robot::Clock& clock, const ToyJoints& head, const ToyJoints& arm)
      : clock_(&clock), head_(&head), arm_(&arm), wall_(300, 400, CV_8UC3) {
    cv::RNG rng(7);
    rng.fill(wall_, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(wall_, wall_, cv::Size(5, 5), 1.2);
  }
  bool grab_into(sm::robot::Frame& frame) override {
    cv::Mat& image = frame.image;
    image.create(kHeight, kWidth, CV_8UC3);
    const Eigen::VectorXd& qh = head_->q();
    const Eigen::VectorXd& qa = arm_->q();
    const int ox = 120 + static_cast<int>(std::lround(200.0 * qh[0]));
    const int oy = 90 + static_cast<int>(std::lround(200.0 * qh[1]));
    for (int y = 0; y < kHeight; ++y) std::memcpy(image.ptr(y), wall_.ptr(oy + y, ox), 3 * kWidth);
    const double cx = 200.0 + 40.0 * qa[0] - ox, cy = 150.0 + 30.0 * qa[1] - oy;
    for (int y = 0; y < kHeight; ++y) {
      auto* row = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < kWidth; ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= 144.0) row[x] = cv::Vec3b(30, 30, 230);
      }
    }
    frame.stamp = clock_->now();
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return {kWidth, kHeight}; }

 private:
  const sm::robot::Clock* clock_;
  const ToyJoints* head_;
  const ToyJoints* arm_;
  cv::Mat wall_;
};

}  // namespace

TEST(BodyExplorerAllocation, ARunningStepAllocatesNothing) {
  sensorimotor::testbed::DeterministicClock clock;
  ToyJoints head(clock, 2, 0.3), arm(clock, 2, 1.0);
  ToyCamera camera(clock, head, arm);

  sm::BodyDefinition::Params bp;
  bp.memory.capacity = 20;  // the ring wraps during the run
  bp.memory.head_joints = 2;
  bp.memory.arm_joints = 2;
  bp.logpolar.radius = 24.0;
  sm::BodyDefinition body(bp);

  sm::BabblingPattern::Params pp;
  pp.babbling.head_home = Eigen::VectorXd::Zero(2);
  pp.babbling.arm_home = Eigen::VectorXd::Zero(2);
  pp.babbling.attraction_rate = 0.5;  // body attraction recalls from the memory
  pp.babbling.seed = 3;
  pp.arm_period = 2.0;
  pp.head_period = 6.0;
  pp.head_lower = head.lower_limits();
  pp.head_upper = head.upper_limits();
  pp.arm_lower = arm.lower_limits();
  pp.arm_upper = arm.upper_limits();
  sm::BabblingPattern pattern(pp);

  sm::BodyExplorer::Params ep;
  ep.duration = 40.0;
  ep.target_records = 0;
  ep.head_pid = sm::PidController::Params::uniform(2, 6.0, 0.0, 0.0, 1.0);
  ep.arm_pid = sm::PidController::Params::uniform(2, 6.0, 0.0, 0.0, 2.0);
  sm::BodyExplorer explorer(camera, head, arm, clock, pattern, body, ep);

  constexpr double kWarmUp = 20.0;
  std::vector<std::size_t> allocations(1200, 0);  // per frame: everything since the previous frame
  std::size_t frame = 0, previous = 0, stored = 0, pairs_at_warm_up = 0;
  const sm::ExplorationReport report = explorer.run([&](const sm::BodyObservation& seen, double stamp) {
    const std::size_t now = sm::test::allocation_count();
    if (frame < allocations.size()) allocations[frame] = now - previous;
    if (stamp <= kWarmUp) pairs_at_warm_up = body.view_shift().pairs();
    if (stamp > kWarmUp && seen.stored) ++stored;
    ++frame;
    previous = sm::test::allocation_count();
  });

  ASSERT_EQ(report.frames, 1200U);
  EXPECT_GT(stored, 0U) << "the counted half must store records";
  EXPECT_GT(body.view_shift().pairs(), pairs_at_warm_up) << "the counted half must keep view-shift pairs";
  std::size_t total = 0, frames_allocating = 0;
  for (std::size_t k = 601; k < allocations.size(); ++k) {  // frames after 20 s (frame k at (k + 1) / 30 s)
    total += allocations[k];
    frames_allocating += allocations[k] > 0 ? 1 : 0;
  }
  EXPECT_EQ(total, 0U) << frames_allocating << " of " << allocations.size() - 601 << " frames allocated";
  std::size_t warm_up = 0;
  for (std::size_t k = 1; k <= 600; ++k) warm_up += allocations[k];
  EXPECT_GT(warm_up, 0U) << "the first half allocates (first record, first pair): the counter works";
  RecordProperty("records_counted_half", static_cast<int>(stored));
  RecordProperty("view_shift_pairs_counted_half", static_cast<int>(body.view_shift().pairs() - pairs_at_warm_up));
}
