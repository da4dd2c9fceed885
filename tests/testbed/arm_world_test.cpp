#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tb = sensorimotor::testbed;

namespace {

using sensorimotor::test::vec;

double distance_to_segment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.dot(ab), 0.0, 1.0);
  const cv::Point2d d = p - (a + t * ab);
  return std::hypot(d.x, d.y);
}

tb::ArmWorld::Params quiet(tb::ArmWorld::Distractor d = tb::ArmWorld::Distractor::none) {
  tb::ArmWorld::Params p;
  p.seed = 11;
  p.noise_sigma = 0.0;
  p.flicker_sigma = 0.0;
  p.distractor = d;
  return p;
}

}  // namespace

TEST(ArmWorld, ArmPointsFollowTheClosedForm) {
  const tb::ArmPoints up = tb::arm_points(vec({0.0, 0.0, 0.0}));
  EXPECT_NEAR(up.elbow.x, up.shoulder.x, 1e-12);
  EXPECT_NEAR(up.elbow.y, up.shoulder.y - 170.0, 1e-12);
  EXPECT_NEAR(up.tip.y, up.shoulder.y - 355.0, 1e-12);
  // Shoulder at +90 degrees (clockwise from up) points the whole arm along +x.
  const tb::ArmPoints right = tb::arm_points(vec({M_PI / 2, 0.0, 0.0}));
  EXPECT_NEAR(right.tip.x, right.shoulder.x + 355.0, 1e-9);
  EXPECT_NEAR(right.tip.y, right.shoulder.y, 1e-9);
  // Elbow bent by +90 degrees from vertical upper arm: forearm along +x.
  const tb::ArmPoints bent = tb::arm_points(vec({0.0, M_PI / 2, 0.0}));
  EXPECT_NEAR(bent.wrist.x, bent.elbow.x + 140.0, 1e-9);
  EXPECT_NEAR(bent.wrist.y, bent.elbow.y, 1e-9);
  SM_EXPECT_INVALID((void)tb::arm_points(vec({0.0})), "arm_points", "arm_q");
}

TEST(ArmWorld, VelocityCommandsIntegrateSaturateAndStopAtLimits) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  const Eigen::VectorXd q0 = world.arm().positions();
  EXPECT_NEAR(q0[1], 0.9, 1e-12);  // mid-range of [-0.2, 2]
  world.arm().command_velocities(vec({0.3, -0.2, 5.0}));
  clock.advance(1.0);
  const Eigen::VectorXd q1 = world.arm().positions();
  EXPECT_NEAR(q1[0] - q0[0], 0.3, 1e-9);
  EXPECT_NEAR(q1[1] - q0[1], -0.2, 1e-9);
  EXPECT_NEAR(q1[2], 1.2, 1e-9);  // 5 rad/s saturated at 1.5 rad/s, then held at the upper limit
  EXPECT_NEAR(world.arm().velocities()[0], 0.3, 1e-9);
  EXPECT_NEAR(world.arm().velocities()[2], 0.0, 1e-12);
}

TEST(ArmWorld, PositionCommandsAreReachedAtMaximumSpeed) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  world.head().command_positions(vec({0.3, -0.15}));
  clock.advance(0.1);
  EXPECT_NEAR(world.head().positions()[0], 0.15, 1e-9);  // 1.5 rad/s for 0.1 s
  clock.advance(0.2);
  EXPECT_NEAR(world.head().positions()[0], 0.3, 1e-9);
  EXPECT_NEAR(world.head().positions()[1], -0.15, 1e-9);
  EXPECT_NEAR(world.head().velocities().norm(), 0.0, 1e-9);
}

TEST(ArmWorld, BodyMaskCoversExactlyTheArmPixels) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  clock.advance(0.1);
  const auto frame = world.camera().grab();
  ASSERT_TRUE(frame.has_value());
  ASSERT_EQ(frame->image.size(), cv::Size(320, 240));
  const cv::Mat& body = world.body_mask();
  ASSERT_EQ(body.type(), CV_8UC1);
  const int body_pixels = cv::countNonZero(body);
  EXPECT_GT(body_pixels, 3000);
  // The scene without the arm differs from the frame exactly on the body pixels.
  tb::DeterministicClock clock2;
  tb::ArmWorld far(clock2, quiet());
  Eigen::VectorXd away = vec({-1.0, -0.2, -1.2});  // arm folded down-left, out of view
  cv::Mat far_body;
  const cv::Mat background = far.render_at(world.head().positions(), away, &far_body);
  ASSERT_EQ(cv::countNonZero(far_body), 0);
  cv::Mat diff;
  cv::absdiff(frame->image, background, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  const cv::Mat changed = (channels[0] | channels[1] | channels[2]) > 0;
  cv::Mat outside_body_changed = changed & ~body;
  EXPECT_EQ(cv::countNonZero(outside_body_changed), 0);
  EXPECT_GT(cv::countNonZero(changed & body), body_pixels * 9 / 10);
}

TEST(ArmWorld, PanShiftsTheViewBy400PixelsPerRadian) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  const Eigen::VectorXd away = vec({-1.0, -0.2, -1.2});
  const cv::Mat a = world.render_at(vec({0.0, 0.0}), away);
  const cv::Mat b = world.render_at(vec({0.1, 0.0}), away);  // 40 px to the right
  const cv::Mat c = world.render_at(vec({0.0, 0.05}), away);  // tilt up: 20 px up
  EXPECT_EQ(cv::norm(a.colRange(40, 320), b.colRange(0, 280), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.rowRange(0, 220), c.rowRange(20, 240), cv::NORM_INF), 0.0);
}

TEST(ArmWorld, MirroringBallReflectsTheHand) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet(tb::ArmWorld::Distractor::mirroring));
  world.arm().command_velocities(vec({0.2, 0.1, -0.3}));
  for (int i = 0; i < 5; ++i) {
    clock.advance(0.2);
    const cv::Point2d hand = world.hand_in_view();
    const cv::Point2d ball = world.ball_in_view();
    // Reflection about wall x = 620, i.e. view x = 620 - origin_x; the head is at pan 0 so
    // origin_x = 520 - 160 = 360.
    EXPECT_NEAR(ball.x, 2.0 * (620.0 - 360.0) - hand.x, 1e-9);
    EXPECT_NEAR(ball.y, hand.y, 1e-9);
  }
}

TEST(ArmWorld, RandomBallMovesAtArmLikeSpeedsAndOccludesTheArm) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet(tb::ArmWorld::Distractor::random));
  cv::Point2d last = world.ball_in_view();
  double max_speed = 0.0;
  int moving = 0, in_view = 0, occluding = 0;
  for (int i = 0; i < 600; ++i) {  // 60 s at 10 Hz
    clock.advance(0.1);
    const cv::Point2d ball = world.ball_in_view();
    const double speed = std::hypot(ball.x - last.x, ball.y - last.y) / 0.1;
    max_speed = std::max(max_speed, speed);
    moving += speed > 20.0;
    last = ball;
    (void)world.camera().grab();
    in_view += cv::countNonZero(world.distractor_mask()) > 200;
    // The ball passes in front of the forearm or the hand (pan 0: view origin (360, 240)).
    const tb::ArmPoints arm = tb::arm_points(world.arm().positions());
    const cv::Point2d origin(360.0, 240.0);
    occluding += distance_to_segment(ball, arm.elbow - origin, arm.wrist - origin) < 20.0 ||
                 distance_to_segment(ball, arm.wrist - origin, arm.tip - origin) < 20.0;
  }
  EXPECT_LE(max_speed, 221.0);
  EXPECT_GT(moving, 300);
  EXPECT_GT(in_view, 450);
  EXPECT_GT(occluding, 0);
}

// The hard distractor: its colour per seed, large near-camera blobs, moves that start and stop
// with the arm, and a forearm that crosses the arm (counted against the world's own masks).
TEST(ArmWorld, HardBallVariesItsColourComesCloseAndMovesWithTheArm) {
  auto ball_colour = [](std::uint64_t seed) {
    tb::DeterministicClock clock;
    tb::ArmWorld::Params p = quiet(tb::ArmWorld::Distractor::hard);
    p.seed = seed;
    tb::ArmWorld world(clock, p);
    clock.advance(0.1);
    const cv::Mat image = world.camera().grab()->image.clone();
    cv::Mat ball_only = world.distractor_mask().clone();
    // The ball's pixels: the disc around its centre (the forearm is 11 px wide either side).
    cv::Mat disc = cv::Mat::zeros(ball_only.size(), CV_8UC1);
    cv::circle(disc, world.ball_in_view(), 8, cv::Scalar(255), cv::FILLED);
    return cv::mean(image, disc & ball_only);
  };
  const cv::Scalar c1 = ball_colour(1), c2 = ball_colour(2);
  EXPECT_GT(cv::norm(c1 - c2), 20.0);

  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet(tb::ArmWorld::Distractor::hard));
  double max_radius = 0.0;
  int starts = 0, joined = 0, crossing = 0, frames = 0;
  bool arm_moving = false;
  cv::Point2d last = world.ball_in_view();
  double last_speed = 0.0;
  for (int i = 0; i < 3000; ++i) {  // 300 s at 10 Hz; the arm moves 1 s in every 4
    const bool move = i % 40 < 10;
    world.arm().command_velocities(move ? vec({0.3 * ((i / 40) % 2 == 0 ? 1 : -1), 0.0, 0.0}) : vec({0.0, 0.0, 0.0}));
    clock.advance(0.1);
    const cv::Point2d ball = world.ball_in_view();
    const double speed = std::hypot(ball.x - last.x, ball.y - last.y) / 0.1;
    last = ball;
    if (move && !arm_moving) {
      ++starts;
      // The person was still in the frame before, and moves in this one.
      joined += last_speed < 1e-9 && speed > 20.0;
    }
    arm_moving = move;
    last_speed = speed;
    max_radius = std::max(max_radius, world.ball_radius());
    if (i % 10 == 0) {
      (void)world.camera().grab();
      ++frames;
      // The person's forearm lies across the arm: distractor pixels between arm pixels in a row.
      cv::Mat covered = world.distractor_mask().clone();
      cv::Mat arm = world.body_mask();
      cv::Mat grown;
      cv::dilate(arm, grown, cv::Mat::ones(5, 5, CV_8U));
      crossing += cv::countNonZero(covered & grown) > 50;
    }
  }
  EXPECT_GE(max_radius, 40.0);
  EXPECT_LE(max_radius, 64.0);
  EXPECT_GT(starts, 60);
  EXPECT_GT(joined, starts / 5);     // about half of the starts (minus those already moving)
  EXPECT_LT(joined, starts * 9 / 10);
  EXPECT_GT(crossing, frames / 10);
}

// The crowd walks behind the arm: the arm hides it (the masks never overlap), the people
// cross the view at walking speeds, and the crowd's motion splits into several regions.
TEST(ArmWorld, CrowdWalksBehindTheArmAtWalkingSpeeds) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet(tb::ArmWorld::Distractor::crowd));
  int frames_with_people = 0, frames = 0, max_blobs = 0;
  cv::Mat previous;
  double max_shift = 0.0;
  for (int i = 0; i < 600; ++i) {  // 60 s at 10 Hz, the arm still
    clock.advance(0.1);
    (void)world.camera().grab();
    ++frames;
    const cv::Mat people = world.distractor_mask();
    EXPECT_EQ(cv::countNonZero(people & world.body_mask()), 0);
    frames_with_people += cv::countNonZero(people) > 1000;
    cv::Mat labels;
    max_blobs = std::max(max_blobs, cv::connectedComponents(people, labels) - 1);
    if (!previous.empty()) {
      // No part of the crowd moves more than 2 · 120 px/s · 0.1 s (a swinging foot at most doubles
      // the walking speed), except where people enter the view at its sides or come out from
      // behind the arm.
      cv::Mat moved = people ^ previous, near_arm;
      cv::dilate(world.body_mask(), near_arm, cv::Mat::ones(51, 51, CV_8U));
      moved.setTo(0, near_arm);
      moved.colRange(0, 25).setTo(0);
      moved.colRange(295, 320).setTo(0);
      cv::Mat grown;
      cv::dilate(previous, grown, cv::Mat::ones(11, 51, CV_8U));
      max_shift = std::max(max_shift, static_cast<double>(cv::countNonZero(moved & ~grown)));
    }
    previous = people.clone();
  }
  EXPECT_GT(frames_with_people, frames * 3 / 4);
  EXPECT_GE(max_blobs, 2);
  EXPECT_EQ(max_shift, 0.0);
}

TEST(ArmWorld, SameSeedSameFramesAndTimeMustAdvance) {
  auto run = [](std::uint64_t seed) {
    tb::DeterministicClock clock;
    tb::ArmWorld::Params p;
    p.seed = seed;
    p.distractor = tb::ArmWorld::Distractor::random;
    tb::ArmWorld world(clock, p);
    world.arm().command_velocities(vec({0.2, 0.2, 0.2}));
    cv::Mat last;
    for (int i = 0; i < 5; ++i) {
      clock.advance(0.1);
      last = world.camera().grab()->image.clone();
    }
    return last;
  };
  EXPECT_EQ(cv::norm(run(4), run(4), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(run(4), run(5), cv::NORM_L1), 0.0);

  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  clock.advance(0.1);
  (void)world.camera().grab();
  SM_EXPECT_INVALID((void)world.camera().grab(), "grab", "clock.now()");
  SM_EXPECT_INVALID(world.arm().command_velocities(vec({0.0})), "ArmWorld::arm()::command_velocities", "dq");
  SM_EXPECT_INVALID(world.head().command_positions(vec({0.0, NAN})), "ArmWorld::head()::command_positions", "q");
  tb::ArmWorld::Params bad;
  bad.max_joint_speed = 0.0;
  SM_EXPECT_INVALID((void)tb::ArmWorld(clock, bad), "ArmWorld::Params", "max_joint_speed");
  bad = tb::ArmWorld::Params{};
  bad.exposure = 0.2;
  SM_EXPECT_INVALID((void)tb::ArmWorld(clock, bad), "ArmWorld::Params", "exposure");
}

// Sub-pixel views: a pan of a quarter and of half a pixel (1 / 1600 and 1 / 800 rad) shows the
// wall interpolated between the whole-pixel views: 0.75 A + 0.25 B and (A + B) / 2, within
// one grey level (the bilinear weights are quantised to 1/32).
TEST(ArmWorld, SubPixelPansSampleTheWallBilinearly) {
  tb::DeterministicClock clock;
  tb::ArmWorld world(clock, quiet());
  const Eigen::VectorXd away = vec({-1.0, -0.2, -1.2});
  cv::Mat a, b;
  world.render_at(vec({0.0, 0.0}), away).convertTo(a, CV_32FC3);
  world.render_at(vec({1.0 / 400, 0.0}), away).convertTo(b, CV_32FC3);  // 1 px to the right
  for (const double f : {0.25, 0.5}) {
    cv::Mat between;
    world.render_at(vec({f / 400, 0.0}), away).convertTo(between, CV_32FC3);
    const cv::Mat expected = (1.0 - f) * a + f * b;
    EXPECT_LE(cv::norm(between, expected, cv::NORM_INF), 1.0 + 1e-3) << f;
    EXPECT_GT(cv::norm(between, a, cv::NORM_INF), 2.0) << f;  // not a whole-pixel view
  }
}

// Sensor noise is drawn for every frame: on a still scene, frame − noiseless render has mean 0
// and σ = noise_sigma (within 3 %); no two of 40 frames share it, and it is uncorrelated
// between consecutive frames at every horizontal offset of up to 4 px (|ρ| < 0.01; a generator
// whose start state is stepped by its own increment repeats the last frame's noise 4/3 px on).
TEST(ArmWorld, SensorNoiseIsDrawnAfreshForEveryFrame) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params p = quiet();
  p.noise_sigma = 3.0;
  tb::ArmWorld world(clock, p);
  const Eigen::VectorXd away = vec({-1.0, -0.2, -1.2});
  world.arm().command_positions(away);
  clock.advance(2.0);  // the arm out of view and still
  cv::Mat clean;
  world.render_at(world.head().positions(), world.arm().positions()).convertTo(clean, CV_32FC3);
  std::vector<cv::Mat> noise;
  for (int k = 0; k < 40; ++k) {
    clock.advance(1.0 / 30);
    cv::Mat f;
    world.camera().grab()->image.convertTo(f, CV_32FC3);
    const cv::Mat n = f - clean;
    noise.push_back(n.reshape(1));  // rows × (3 · cols)
  }
  cv::Scalar mean, sd;
  cv::meanStdDev(noise[7], mean, sd);
  EXPECT_NEAR(mean[0], 0.0, 0.05);
  EXPECT_NEAR(sd[0], 3.0, 0.09);
  for (std::size_t i = 0; i < noise.size(); ++i) {
    for (std::size_t j = i + 1; j < noise.size(); ++j) EXPECT_GT(cv::norm(noise[i], noise[j], cv::NORM_INF), 0.0) << i << ", " << j;
  }
  const int cols = noise[0].cols;
  for (std::size_t k = 1; k < noise.size(); k += 13) {
    for (int offset = -12; offset <= 12; ++offset) {  // bytes: up to 4 px of 3 channels
      const cv::Mat x = noise[k - 1].colRange(std::max(0, offset), cols + std::min(0, offset));
      const cv::Mat y = noise[k].colRange(std::max(0, -offset), cols + std::min(0, -offset));
      const double rho = x.dot(y) / std::sqrt(x.dot(x) * y.dot(y));
      EXPECT_LT(std::abs(rho), 0.01) << "frames " << k - 1 << ", " << k << " offset " << offset << " bytes";
    }
  }
}

// Motion blur while the head turns: panning and tilting at (0.6, −0.45) rad/s with a 1/60 s
// exposure, the scene moves by v = (−240, −180) px/s in the view, L = |v| T = 5 px during the
// exposure. The noiseless frame is the mean of the views over the exposure (25 sub-pixel
// renders at q + q̇ s, s ∈ [−T/2, T/2]) within 0.6 grey levels (mean |·|, inside a 6 px margin),
// while the sharp view at q differs by more than 4 times that; a still head blurs nothing.
TEST(ArmWorld, ATurningHeadBlursTheViewAlongItsMotion) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params p = quiet();
  p.exposure = 1.0 / 60;
  tb::ArmWorld world(clock, p);
  const Eigen::VectorXd away = vec({-1.0, -0.2, -1.2}), rate = vec({0.6, -0.45});
  world.arm().command_positions(away);
  clock.advance(2.0);
  const cv::Mat still = world.camera().grab()->image.clone();
  EXPECT_EQ(cv::norm(still, world.render_at(world.head().positions(), world.arm().positions()), cv::NORM_INF), 0.0);
  world.head().command_velocities(rate);
  clock.advance(0.2);
  cv::Mat frame;
  world.camera().grab()->image.convertTo(frame, CV_32FC3);
  const Eigen::VectorXd q = world.head().positions(), arm = world.arm().positions();
  cv::Mat mean = cv::Mat::zeros(frame.size(), CV_32FC3), sharp, view;
  constexpr int kSamples = 25;
  for (int i = 0; i < kSamples; ++i) {
    const double s = (-0.5 + (i + 0.5) / kSamples) * p.exposure;
    world.render_at(q + rate * s, arm).convertTo(view, CV_32FC3);
    mean += view / kSamples;
  }
  world.render_at(q, arm).convertTo(sharp, CV_32FC3);
  const cv::Rect inside(6, 6, frame.cols - 12, frame.rows - 12);
  const double to_mean = cv::norm(frame(inside), mean(inside), cv::NORM_L1) / (inside.area() * 3.0);
  const double to_sharp = cv::norm(frame(inside), sharp(inside), cv::NORM_L1) / (inside.area() * 3.0);
  EXPECT_LT(to_mean, 0.6);
  EXPECT_GT(to_sharp, 4.0 * to_mean);
}
