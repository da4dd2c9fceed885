// ObjectObserver on the testbed (ObjectWorld: Arm7 holding an object before a textured
// background): the placement phase centres the object at the goal size, snapshots are taken
// at least snapshot_angle_deg of view change apart (checked against the view directions
// recomputed from the kinematics and the camera pose), each snapshot's segmentation matches
// the ground truth, the view angles are those of the relative orientation, and bad input throws.
#include "../segmentation/scene_support.hpp"
#include <sensorimotor/observe.hpp>
#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The segmentation tests' scene (background learned from 20 frames, the hand mixture from
// three views of the hand) and a segmenter on it.
struct Rig {
  sm::test::TestbedScene scene;
  tb::DeterministicClock& clock;
  tb::ObjectWorld& world;
  std::unique_ptr<sm::SnapshotSegmenter> segmenter;

  explicit Rig(tb::HeldObject object, std::uint64_t seed = 1)
      : scene(object, seed), clock(scene.clock), world(scene.world),
        segmenter(std::make_unique<sm::SnapshotSegmenter>(scene.colour, scene.hand)) {}

  sm::ObjectObserver::ArmMask arm_mask() {
    return [this](const Eigen::VectorXd& q, cv::Mat& excluded) { world.arm_exclusion(q, 4.0, excluded); };
  }
};

sm::ObjectObserver::Params short_run() {
  sm::ObjectObserver::Params p;
  p.frame_interval = 1.0 / 15;
  p.placement_time = 4.0;
  p.rotation_time = 8.0;
  p.snapshot_angle_deg = 10.0;
  return p;
}

}  // namespace

TEST(ObjectObserver, PlacesRotatesAndSnapshotsEveryNDegrees) {
  Rig rig(tb::HeldObject::box);
  const sm::ObjectObserver::Params p = short_run();
  sm::ObjectObserver observer(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter,
                              rig.world.pinhole().calibration(), p, rig.arm_mask());
  std::vector<double> ious;
  const sm::ObservationReport& r = observer.run([&](const sm::Snapshot&, const sm::Segmentation& s) {
    ious.push_back(sm::test::iou(s.probability > 0.5f, rig.world.last_view().object_mask));
  });
  const cv::Size size = rig.world.params().size;
  std::printf("box seed 1: placement error %.2f px, size %.1f px (goal %.1f), %zu frames, %zu lost, %d reversals, %zu snapshots, "
              "snapshot IoU min %.3f\n",
              r.placement_error_px, r.placement_size_px, p.goal_size * size.height, r.frames, r.lost_frames, r.reversals,
              r.snapshots.size(), ious.empty() ? 0.0 : *std::min_element(ious.begin(), ious.end()));
  EXPECT_LT(r.placement_error_px, 4.0);
  EXPECT_NEAR(r.placement_size_px, p.goal_size * size.height, 0.1 * p.goal_size * size.height);
  EXPECT_EQ(r.frames, static_cast<std::size_t>(std::lround((p.placement_time + p.rotation_time) / p.frame_interval)));
  EXPECT_EQ(r.lost_frames, 0U);
  ASSERT_GE(r.snapshots.size(), 4U);
  ASSERT_EQ(ious.size(), r.snapshots.size());
  for (const double v : ious) EXPECT_GE(v, 0.9);

  // View directions recomputed from the stored joint positions: unit, at least N degrees apart
  // from the previous snapshot's, the one stored.
  const Eigen::Isometry3d base_T_cam = rig.world.pinhole().cam_T_base.inverse();
  const Eigen::Vector3d C = base_T_cam.translation();
  const Eigen::Matrix3d cam_R_base = rig.world.pinhole().cam_T_base.linear();
  EXPECT_LT((observer.camera_rotation() - cam_R_base).norm(), 1e-9);
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < r.snapshots.size(); ++i) {
    const sm::Snapshot& s = r.snapshots[i];
    const Eigen::Isometry3d T = rig.world.kinematics().pose(s.q);
    const Eigen::Vector3d v = T.linear().transpose() * (C - T.translation()).normalized();
    EXPECT_LT((v - s.view_direction).norm(), 1e-9) << i;
    if (i == 0) R0 = T.linear();
    if (i > 0) {
      EXPECT_GE(std::acos(std::clamp(v.dot(previous), -1.0, 1.0)) * 180.0 / kPi, p.snapshot_angle_deg - 1e-9) << i;
    }
    previous = v;
    // The angles are those of the orientation relative to the first snapshot, in camera axes.
    const Eigen::Matrix3d relative = cam_R_base * T.linear() * R0.transpose() * cam_R_base.transpose();
    const Eigen::Matrix3d back = sm::servo::view_rotation(s.angles);
    EXPECT_LT((back - relative).norm(), 1e-6) << i;
    EXPECT_GE(s.fill, p.min_fill);
    EXPECT_EQ(s.window.size(), rig.segmenter->params().window_size);
    EXPECT_EQ(s.window.type(), CV_8UC3);
  }
  // The snapshots are the observer's copies: a second run does not change a copy of the first.
  const sm::ObservationReport kept = r;
  const cv::Mat first_window = cv::Mat(kept.snapshots[0].window).clone();
  (void)observer.run();
  EXPECT_EQ(cv::norm(cv::Mat(kept.snapshots[0].window), first_window, cv::NORM_INF), 0.0);
}

TEST(ObjectObserver, StopsAtMaxSnapshots) {
  Rig rig(tb::HeldObject::ball);
  sm::ObjectObserver::Params p = short_run();
  p.max_snapshots = 2;
  p.snapshot_angle_deg = 2.0;
  sm::ObjectObserver observer(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter,
                              rig.world.pinhole().calibration(), p, rig.arm_mask());
  const sm::ObservationReport& r = observer.run();
  EXPECT_EQ(r.snapshots.size(), 2U);
  EXPECT_TRUE(r.full);
}

// −A projects as A but puts every point at s < 0 (eq. 1): the object is behind the camera
// from the first frame, which ends the run as a value, not an exception.
TEST(ObjectObserver, StopsWhenTheObjectIsBehindTheCamera) {
  Rig rig(tb::HeldObject::ball);
  const sm::servo::Calibration A = -rig.world.pinhole().calibration();
  sm::ObjectObserver observer(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter, A,
                              short_run(), rig.arm_mask());
  const sm::ObservationReport& r = observer.run();
  EXPECT_TRUE(r.behind_camera);
  EXPECT_EQ(r.frames, 1U);
  EXPECT_TRUE(r.snapshots.empty());
  EXPECT_FALSE(r.camera_ended);
}

TEST(ObjectObserver, BadInput) {
  Rig rig(tb::HeldObject::cup);
  const auto make = [&](const sm::ObjectObserver::Params& p) {
    sm::ObjectObserver o(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter,
                         rig.world.pinhole().calibration(), p);
  };
  sm::ObjectObserver::Params p;
  EXPECT_NO_THROW(make(p));
  for (const auto& bad : std::vector<std::function<void(sm::ObjectObserver::Params&)>>{
           [](auto& q) { q.frame_interval = 0.0; }, [](auto& q) { q.frame_interval = std::nan(""); },
           [](auto& q) { q.goal_size = 0.0; }, [](auto& q) { q.goal_size = 1.5; }, [](auto& q) { q.fast_rate = 0.0; },
           [](auto& q) { q.slow_rate = -1.0; }, [](auto& q) { q.max_reversals = 0; },
           [](auto& q) { q.snapshot_angle_deg = 0.0; }, [](auto& q) { q.snapshot_angle_deg = 200.0; },
           [](auto& q) { q.max_view_angle_deg = 0.0; }, [](auto& q) { q.max_view_angle_deg = std::nan(""); },
           [](auto& q) { q.min_fill = 1.5; }, [](auto& q) { q.max_snapshots = 0; },
           [](auto& q) { q.placement_time = -1.0; }, [](auto& q) { q.controller.joint_limit_gain = -1.0; }}) {
    sm::ObjectObserver::Params q;
    bad(q);
    EXPECT_THROW(make(q), sm::InvalidArgument);
  }
  // A calibration that is not finite or singular.
  sm::servo::Calibration A = rig.world.pinhole().calibration();
  A(0, 0) = std::nan("");
  EXPECT_THROW(sm::ObjectObserver(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter, A, p),
               sm::InvalidArgument);
  A.setZero();
  EXPECT_THROW(sm::ObjectObserver(rig.world.camera(), rig.world.arm(), rig.world.kinematics(), rig.clock, *rig.segmenter, A, p),
               sm::InvalidArgument);
  // A segmenter of another image size than the camera.
  tb::DeterministicClock clock;
  tb::ObjectWorld::Params wp;
  wp.size = cv::Size(160, 120);
  tb::ObjectWorld small(clock, wp);
  EXPECT_THROW(sm::ObjectObserver(small.camera(), small.arm(), small.kinematics(), clock, *rig.segmenter,
                                  small.pinhole().calibration(), p),
               sm::InvalidArgument);
}
