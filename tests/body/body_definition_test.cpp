#include <sensorimotor/body.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <type_traits>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

using sensorimotor::test::vec;

sm::BodyDefinition::Params params_for_world(std::size_t capacity = 100) {
  sm::BodyDefinition::Params p;
  p.memory.capacity = capacity;
  p.memory.head_joints = tb::ArmWorld::kHeadJoints;
  p.memory.arm_joints = tb::ArmWorld::kArmJoints;
  return p;
}

// Drives the world for `seconds` at 30 Hz: the arm's shoulder alternates between two
// velocities every second (a rectangular speed profile), the head pans at `head_speed`.
struct DriveResult {
  int frames = 0, stored = 0, body = 0, head_moving = 0;
};

// on_frame, if given, sees the world after each frame's observe().
DriveResult drive(tb::ArmWorld& world, tb::DeterministicClock& clock, sm::BodyDefinition& body, double seconds, double arm_speed,
          double head_speed, const std::function<void(const tb::ArmWorld&)>& on_frame = {}) {
  DriveResult run;
  for (int i = 1; i <= static_cast<int>(seconds * 30); ++i) {
    const double t = i / 30.0;
    const double s = std::fmod(t, 2.0) < 1.0 ? arm_speed : -arm_speed;
    world.arm().command_velocities(vec({std::fmod(t, 4.0) < 2.0 ? s : 0.0, 0.0, 0.0}));
    world.head().command_velocities(vec({std::fmod(t, 6.0) < 3.0 ? head_speed : -head_speed, 0.0}));
    clock.sleep_until(t);
    const auto frame = world.camera().grab();
    const sm::BodyObservation& o = body.observe(frame->image, frame->stamp, world.head().positions(), world.arm().positions());
    ++run.frames;
    if (on_frame) on_frame(world);
    run.head_moving += o.sampled && o.head_moving;
    if (o.stored) {
      ++run.stored;
      const int blob = cv::countNonZero(o.blob_mask);
      run.body += 2 * cv::countNonZero(o.blob_mask & world.body_mask()) >= blob;
    }
  }
  return run;
}

}  // namespace

TEST(BodyDefinition, StoresTheArmWhenItMovesInView) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = 3;
  tb::ArmWorld world(clock, wp);
  sm::BodyDefinition body(params_for_world());
  const DriveResult run = drive(world, clock, body, 16.0, 0.8, 0.0);
  EXPECT_GE(run.stored, 5);
  EXPECT_EQ(run.body, run.stored) << "every record must be mostly arm in the ground truth";
  ASSERT_EQ(body.memory().size(), static_cast<std::size_t>(run.stored));
  const sm::VisuomotorRecord& r = body.memory().record(0);
  EXPECT_GE(r.correlation, 0.8);
  EXPECT_EQ(r.body_image.type(), CV_8UC3);
  EXPECT_EQ(r.body_mask.size(), r.body_image.size());
  EXPECT_EQ(r.head_posture.size(), 2);
  EXPECT_EQ(r.arm_posture.size(), 3);
  EXPECT_GT(r.arm_speed, 0.0);
}

TEST(BodyDefinition, StoresNothingWhileTheHeadMoves) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = 3;
  tb::ArmWorld world(clock, wp);
  sm::BodyDefinition body(params_for_world());
  const DriveResult run = drive(world, clock, body, 16.0, 0.8, 0.1);
  EXPECT_EQ(run.stored, 0);
  EXPECT_GT(run.head_moving, 100);
  EXPECT_TRUE(body.memory().empty());
}

TEST(BodyDefinition, StoresNothingWhenOnlyAnUncorrelatedObjectMoves) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = 5;
  wp.distractor = tb::ArmWorld::Distractor::random;
  tb::ArmWorld world(clock, wp);
  sm::BodyDefinition body(params_for_world());
  const DriveResult run = drive(world, clock, body, 30.0, 0.0, 0.0);  // the arm rests, the person waves the ball
  EXPECT_EQ(run.stored, 0);
  EXPECT_TRUE(body.memory().empty());
}

// Table IV's case: the arm moves (rectangular speed profile) while the person moves the ball
// beside it at speeds of their own. Both are salient, both are tracked regions; only the arm's
// speed correlates with V_a, so every record must be the arm. The run must show the ball
// moving in view on many frames, or the test would not test anything.
TEST(BodyDefinition, StoresOnlyTheArmWhileAnUncorrelatedBallMovesBesideIt) {
  for (const std::uint64_t seed : {5U, 6U, 7U}) {
    tb::DeterministicClock clock;
    tb::ArmWorld::Params wp;
    wp.seed = seed;
    wp.distractor = tb::ArmWorld::Distractor::random;
    tb::ArmWorld world(clock, wp);
    sm::BodyDefinition body(params_for_world());
    int ball_moving_in_view = 0;
    cv::Mat previous_ball;
    const DriveResult run = drive(world, clock, body, 30.0, 0.8, 0.0, [&](const tb::ArmWorld& w) {
      const cv::Mat& ball = w.distractor_mask();
      if (!previous_ball.empty() && cv::countNonZero(ball) > 400 && cv::countNonZero(ball != previous_ball) > 50) ++ball_moving_in_view;
      ball.copyTo(previous_ball);
    });
    EXPECT_GT(ball_moving_in_view, 200) << "seed " << seed << ": the ball must move in view";
    EXPECT_GE(run.stored, 5) << "seed " << seed;
    EXPECT_EQ(run.body, run.stored) << "seed " << seed << ": every record must be mostly arm in the ground truth";
  }
}

// A bright square on a plain wall moves right with a speed profile that leads the arm's by
// a phase φ. With the paper's single centre of mass (use_regions = false) the loop's C(t) must
// match the naive two-pass Pearson correlation of the analytic interval speeds over the last
// N_c samples.
TEST(BodyDefinition, PaperModeCorrelationMatchesTheNaivePearsonOfTheTrueSpeeds) {
  for (const double phase : {0.0, 1.2, 2.5}) {
    sm::BodyDefinition::Params p;
    p.memory.head_joints = 1;
    p.memory.arm_joints = 1;
    p.use_regions = false;
    p.saliency.min_mean_difference = 0.01;  // any visible motion gives a fresh point
    sm::BodyDefinition body(p);
    const cv::Mat wall(240, 640, CV_8UC3, cv::Scalar::all(90));
    const double w = 2.0 * M_PI / 1.7;
    // q(t) = ∫ (0.8 + 0.5 sin(w t)) dt ;  x(t) = 20 + 200 ∫ (0.8 + 0.5 sin(w t + φ)) dt
    auto q_of = [&](double t) { return 0.8 * t + 0.5 * (1.0 - std::cos(w * t)) / w; };
    auto x_of = [&](double t) { return 20.0 + 200.0 * (0.8 * t + 0.5 * (std::cos(phase) - std::cos(w * t + phase)) / w); };
    std::vector<double> ref_s, ref_a;
    std::optional<double> c;
    for (int i = 0; i <= 75; ++i) {
      const double t = i / 30.0;
      cv::Mat frame = wall.clone();
      cv::rectangle(frame, cv::Rect(static_cast<int>(std::lround(x_of(t))), 80, 64, 64), cv::Scalar(230, 240, 250), cv::FILLED);
      const sm::BodyObservation& o = body.observe(frame, t, vec({0.0}), vec({q_of(t)}));
      if (o.sampled) {
        ref_a.push_back((q_of(t) - q_of(t - 0.1)) / 0.1);
        ref_s.push_back((x_of(t) - x_of(t - 0.1)) / 0.1);
        c = o.correlation;
      }
    }
    ASSERT_GE(ref_a.size(), 20U);
    const std::size_t n = 10, b = ref_a.size() - n;
    double ma = 0.0, ms = 0.0;
    for (std::size_t i = b; i < ref_a.size(); ++i) ma += ref_a[i] / n, ms += ref_s[i] / n;
    double sab = 0.0, saa = 0.0, sss = 0.0;
    for (std::size_t i = b; i < ref_a.size(); ++i) {
      sab += (ref_a[i] - ma) * (ref_s[i] - ms);
      saa += (ref_a[i] - ma) * (ref_a[i] - ma);
      sss += (ref_s[i] - ms) * (ref_s[i] - ms);
    }
    const double reference = sab / std::sqrt(saa * sss);
    ASSERT_TRUE(c.has_value()) << "phase " << phase;
    EXPECT_NEAR(*c, reference, 0.1) << "phase " << phase;
  }
}

// A light bar moving up and down exactly with the arm's speed is stored in mid-view, and not
// when its centre is closer to the frame's edge than border_margin (10 px < 20 px).
TEST(BodyDefinition, StoresNothingAtTheEdgeOfTheView) {
  const auto stored = [](int centre_x, double margin) {
    sm::BodyDefinition::Params p;
    p.memory.head_joints = 1;
    p.memory.arm_joints = 1;
    p.border_margin = margin;
    sm::BodyDefinition body(p);
    const cv::Mat wall(240, 320, CV_8UC3, cv::Scalar::all(90));
    const double w = 2.0 * M_PI / 1.3;
    int n = 0;
    for (int i = 0; i <= 150; ++i) {
      const double t = i / 30.0;
      cv::Mat frame = wall.clone();
      const int y = static_cast<int>(std::lround(120.0 + 70.0 * std::sin(w * t)));
      cv::rectangle(frame, cv::Rect(centre_x - 8, y - 20, 16, 40), cv::Scalar(230, 240, 250), cv::FILLED);
      n += body.observe(frame, t, vec({0.0}), vec({0.5 * std::sin(w * t)})).stored;
    }
    return n;
  };
  EXPECT_GT(stored(160, 20.0), 0);
  EXPECT_GT(stored(10, 0.0), 0);
  EXPECT_EQ(stored(10, 20.0), 0);
}

TEST(BodyDefinition, RejectsBadInput) {
  sm::BodyDefinition body(params_for_world());
  const cv::Mat frame(240, 320, CV_8UC3, cv::Scalar::all(100));
  SM_EXPECT_INVALID((void)body.observe(frame, 0.0, vec({0.0}), vec({0.0, 0.0, 0.0})), "BodyDefinition::observe", "q_h");
  SM_EXPECT_INVALID((void)body.observe(frame, 0.0, vec({0.0, 0.0}), vec({0.0, 0.0})), "BodyDefinition::observe", "q_a");
  SM_EXPECT_INVALID((void)body.observe(frame, 0.0, vec({0.0, NAN}), vec({0.0, 0.0, 0.0})), "q_h", "finite");
  SM_EXPECT_INVALID((void)body.observe(cv::Mat(240, 320, CV_8UC1), 0.0, vec({0.0, 0.0}), vec({0.0, 0.0, 0.0})), "frame");
  (void)body.observe(frame, 1.0, vec({0.0, 0.0}), vec({0.0, 0.0, 0.0}));
  SM_EXPECT_INVALID((void)body.observe(frame, 0.5, vec({0.0, 0.0}), vec({0.0, 0.0, 0.0})), "stamp");

  auto bad = [](auto change) {
    sm::BodyDefinition::Params p = params_for_world();
    change(p);
    return p;
  };
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.threshold = 1.5; })), "BodyDefinition::Params", "threshold");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.window = 1; })), "BodyDefinition::Params", "window");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.sampling_interval = 0.0; })), "sampling_interval");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.max_blob_error = -0.1; })), "max_blob_error");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.border_margin = -1.0; })), "border_margin");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.rest_image_speed = NAN; })), "rest_image_speed");
  SM_EXPECT_INVALID(sm::BodyDefinition(bad([](auto& p) { p.memory.capacity = 0; })), "capacity");
}

// The view shift is learned on the way: a head turning while the arm moves gives the
// testbed's J_x_qh = [−400 0; 0 400] px/rad (the view centre is (520 + 400 pan, 360 − 400 tilt)).
TEST(BodyDefinition, LearnsTheHeadViewShiftWhileItWorks) {
  const auto run = [](bool learn) {
    tb::DeterministicClock clock;
    tb::ArmWorld world(clock, tb::ArmWorld::Params{});
    sm::BodyDefinition::Params p = params_for_world();
    p.learn_view_shift = learn;
    sm::BodyDefinition body(p);
    for (int i = 1; i <= 300; ++i) {
      const double t = i / 30.0;
      world.head().command_velocities(vec({0.4 * std::cos(0.8 * t), 0.4 * std::sin(1.1 * t)}));
      world.arm().command_velocities(vec({0.8 * std::sin(2.0 * t), 0.6 * std::cos(1.5 * t), 0.0}));
      clock.sleep_until(t);
      const auto frame = world.camera().grab();
      body.observe(frame->image, frame->stamp, world.head().positions(), world.arm().positions());
    }
    return body.view_shift();
  };
  const sm::ViewShiftEstimator learned = run(true);
  ASSERT_TRUE(learned.jacobian().has_value());
  Eigen::MatrixXd truth(2, 2);
  truth << -400.0, 0.0, 0.0, 400.0;
  EXPECT_LT((*learned.jacobian() - truth).cwiseAbs().maxCoeff(), 4.0) << *learned.jacobian();
  EXPECT_EQ(run(false).pairs(), 0u);

  // Frames too small to correlate are still observed; they teach the view shift nothing.
  sm::BodyDefinition tiny(params_for_world());
  for (int i = 0; i < 10; ++i) {
    (void)tiny.observe(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(20.0 * i)), 0.05 * i, vec({0.1 * i, 0.0}), vec({0.0, 0.0, 0.0}));
  }
  EXPECT_EQ(tiny.view_shift().pairs(), 0u);
}

// An observation kept by copy, or written into caller-owned storage, survives later records
// (its blob mask is DeepMat, not a view of the definition's buffer).
TEST(BodyDefinition, KeptObservationsSurviveLaterRecords) {
  static_assert(!std::is_copy_constructible_v<sm::BodyDefinition> && std::is_move_constructible_v<sm::BodyDefinition>);
  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = 3;
  tb::ArmWorld world(clock, wp);
  sm::BodyDefinition body(params_for_world());
  std::vector<sm::BodyObservation> kept;          // copies of the observations that stored
  std::vector<cv::Mat> snapshots;                 // their masks, cloned at the time
  sm::BodyObservation owned, owned_first;
  for (int i = 1; i <= 16 * 30; ++i) {
    const double t = i / 30.0;
    const double s = std::fmod(t, 2.0) < 1.0 ? 0.8 : -0.8;
    world.arm().command_velocities(vec({std::fmod(t, 4.0) < 2.0 ? s : 0.0, 0.0, 0.0}));
    clock.sleep_until(t);
    const auto frame = world.camera().grab();
    body.observe(frame->image, frame->stamp, world.head().positions(), world.arm().positions(), owned);
    if (!owned.stored) continue;
    if (kept.empty()) owned_first = owned;
    kept.push_back(owned);
    snapshots.push_back(body.last().blob_mask.clone());
  }
  ASSERT_GE(kept.size(), 3U);
  ASSERT_GT(cv::norm(snapshots.front(), snapshots.back(), cv::NORM_L1), 0.0) << "the blobs must differ";
  for (std::size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(cv::norm(kept[k].blob_mask, snapshots[k], cv::NORM_INF), 0.0) << k;
  }
  EXPECT_EQ(cv::norm(owned_first.blob_mask, snapshots.front(), cv::NORM_INF), 0.0);
  EXPECT_FALSE(body.last().stored && body.last().blob_mask.empty());
}
