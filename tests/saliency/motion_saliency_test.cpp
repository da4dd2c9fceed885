#include "allocation_counter.hpp"

#include <sensorimotor/saliency.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

int grey(const cv::Vec3b& p) { return static_cast<int>(std::lround((p[0] + p[1] + p[2]) / 3.0)); }
int grey(const cv::Scalar& s) { return static_cast<int>(std::lround((s[0] + s[1] + s[2]) / 3.0)); }

// A uniform image with a filled axis-aligned box [x, x + w) × [y, y + h).
cv::Mat box_frame(cv::Size size, int x, int y, int w, int h, cv::Scalar bg = cv::Scalar::all(100),
                  cv::Scalar fg = cv::Scalar::all(200)) {
  cv::Mat m(size, CV_8UC3, bg);
  m(cv::Rect(x, y, w, h)).setTo(fg);
  return m;
}

// The centre of mass of I_f when a uniform shape moves over a static background, from the
// ground truth only: I_f = |grey(shape) − grey(background)| on the pixels covered by exactly
// one of the two masks, 0 elsewhere (values ≤ floor dropped).
cv::Point2d mask_centre(const cv::Mat& before, const cv::Mat& after, const cv::Mat& background, int shape_grey,
                        int floor, double* mass_out = nullptr) {
  double m = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < background.rows; ++y) {
    for (int x = 0; x < background.cols; ++x) {
      if ((before.at<uchar>(y, x) != 0) == (after.at<uchar>(y, x) != 0)) continue;
      int d = std::abs(shape_grey - grey(background.at<cv::Vec3b>(y, x)));
      if (d <= floor) d = 0;
      m += d;
      sx += x * static_cast<double>(d);
      sy += y * static_cast<double>(d);
    }
  }
  if (mass_out != nullptr) *mass_out = m;
  return {sx / m, sy / m};
}

}  // namespace

TEST(MotionSaliency, FirstFrameHasNoPointAndTheImageCentre) {
  sm::MotionSaliency saliency;
  const auto& r = saliency.update(box_frame({64, 48}, 10, 10, 8, 8), 0.0);
  EXPECT_FALSE(r.fresh);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.mass, 0.0);
  EXPECT_EQ(r.position, cv::Point2d(31.5, 23.5));
  EXPECT_EQ(r.velocity, 0.0);
  ASSERT_EQ(saliency.difference().type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(saliency.difference()), 0);
  EXPECT_TRUE(r.regions.empty());
}

TEST(MotionSaliency, BoxStepOnAUniformBackgroundGivesTheClosedFormCentre) {
  // A 30×20 box at x = 40 moves right by s = 6 px: I_f = 100 on the strips [40, 46) and
  // [70, 76) of rows [50, 70), so X_s = (40 + (30 + 6) / 2 − 0.5, 50 + 19 / 2) = (57.5, 59.5)
  // and Σ I_f = 100 · 2 · 6 · 20.
  sm::MotionSaliency saliency;
  saliency.update(box_frame({160, 120}, 40, 50, 30, 20), 0.0);
  const auto& r = saliency.update(box_frame({160, 120}, 46, 50, 30, 20), 1.0 / 30);
  ASSERT_TRUE(r.fresh);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.position.x, 57.5, 1e-9);
  EXPECT_NEAR(r.position.y, 59.5, 1e-9);
  EXPECT_DOUBLE_EQ(r.mass, 100.0 * 2 * 6 * 20);
  EXPECT_EQ(r.velocity, 0.0);  // first point: nothing to differentiate
  // The grey is the unweighted mean: blue (255, 0, 0) over black differs by 85, not by 29.
  sm::MotionSaliency s2;
  s2.update(box_frame({32, 32}, 0, 0, 1, 1, cv::Scalar::all(0), cv::Scalar::all(0)), 0.0);
  s2.update(box_frame({32, 32}, 4, 4, 2, 2, cv::Scalar::all(0), cv::Scalar(255, 0, 0)), 0.1);
  EXPECT_EQ(s2.difference().at<uchar>(4, 4), 85);
  EXPECT_DOUBLE_EQ(s2.result().mass, 4 * 85.0);
}

TEST(MotionSaliency, DiskOnTexturedBackgroundMatchesTheMaskCentre) {
  const tb::MovingShapes scene({320, 240}, 7, {tb::Shape::disk({100.3, 120.6}, 18.0, cv::Scalar(30, 230, 250), {95.0, -40.0})});
  sm::MotionSaliency saliency;
  const int shape_grey = grey(scene.shapes()[0].bgr);
  for (int k = 0; k < 5; ++k) {
    const double t = k / 30.0;
    const auto& r = saliency.update(scene.render(t), t);
    if (k == 0) continue;
    double mass = 0.0;
    const cv::Point2d expected =
        mask_centre(scene.mask(0, t - 1 / 30.0), scene.mask(0, t), scene.background(), shape_grey,
                    saliency.params().noise_floor, &mass);
    ASSERT_TRUE(r.fresh) << k;
    EXPECT_NEAR(r.position.x, expected.x, 0.5) << k;
    EXPECT_NEAR(r.position.y, expected.y, 0.5) << k;
    EXPECT_NEAR(r.position.x, expected.x, 1e-9) << k << " (exact integer sums)";
    EXPECT_NEAR(r.position.y, expected.y, 1e-9) << k;
    EXPECT_DOUBLE_EQ(r.mass, mass) << k;
  }
}

TEST(MotionSaliency, BelowThresholdMotionKeepsThePreviousPointAndSaysSo) {
  sm::MotionSaliency::Params p;
  p.min_mean_difference = 0.5;  // 0.5 · 160 · 120 = 9600 grey levels · px
  sm::MotionSaliency saliency(p);
  saliency.update(box_frame({160, 120}, 40, 50, 30, 20), 0.0);
  const cv::Point2d first = saliency.update(box_frame({160, 120}, 46, 50, 30, 20), 0.1).position;  // mass 24000
  ASSERT_TRUE(saliency.result().fresh);
  // One pixel column more: mass 100 · 2 · 1 · 20 = 4000 < 9600.
  const auto& r = saliency.update(box_frame({160, 120}, 47, 50, 30, 20), 0.2);
  EXPECT_FALSE(r.fresh);
  EXPECT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.mass, 4000.0);
  EXPECT_EQ(r.position, first);
  EXPECT_EQ(r.velocity, 0.0);
  // Exactly at the threshold counts as enough.
  p.min_mean_difference = 4000.0 / (160 * 120);
  sm::MotionSaliency at(p);
  at.update(box_frame({160, 120}, 46, 50, 30, 20), 0.0);
  EXPECT_TRUE(at.update(box_frame({160, 120}, 47, 50, 30, 20), 0.1).fresh);
}

TEST(MotionSaliency, VelocityOfABoxMovingAtAKnownSpeed) {
  // 90 px/s at 30 Hz is 3 px a frame: every difference region is the same shape shifted by
  // 3 px, so X_s moves 3 px a frame and V_s = 90 px/s.
  sm::MotionSaliency saliency;
  for (int k = 0; k < 6; ++k) {
    const auto& r = saliency.update(box_frame({200, 100}, 20 + 3 * k, 30, 25, 25), k / 30.0);
    if (k >= 2) {
      ASSERT_TRUE(r.fresh);
      EXPECT_NEAR(r.velocity, 90.0, 1e-9) << k;
      EXPECT_NEAR(r.velocity_vector.x, 90.0, 1e-9) << k;
      EXPECT_NEAR(r.velocity_vector.y, 0.0, 1e-9) << k;
    }
  }
}

TEST(MotionSaliency, VelocityUsesTheStampsOfIrregularFrames) {
  // Box of width w = 20 with left edges x_k and steps s_k = x_k − x_{k−1}: the difference
  // region's centre is X_k = x_{k−1} + (w + s_k)/2 − 0.5, moving diagonally (same steps in y).
  const int w = 20;
  const std::vector<int> x{10, 14, 19, 22, 30};
  const std::vector<double> t{0.0, 0.05, 0.09, 0.16, 0.2};
  sm::MotionSaliency saliency;
  cv::Point2d previous;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto& r = saliency.update(box_frame({120, 120}, x[k], x[k], w, w), t[k]);
    if (k == 0) continue;
    const double centre = x[k - 1] + (w + (x[k] - x[k - 1])) / 2.0 - 0.5;
    ASSERT_TRUE(r.fresh);
    EXPECT_NEAR(r.position.x, centre, 1e-9);
    EXPECT_NEAR(r.position.y, centre, 1e-9);
    if (k >= 2) {
      const double expected = std::hypot(centre - previous.x, centre - previous.y) / (t[k] - t[k - 1]);
      EXPECT_NEAR(r.velocity, expected, 1e-9) << k;
    }
    previous = cv::Point2d(centre, centre);
  }
}

TEST(MotionSaliency, StaticSceneGivesNoFreshPoint) {
  const tb::MovingShapes scene({320, 240}, 3, {tb::Shape::disk({100, 100}, 20, cv::Scalar(0, 0, 255))});
  sm::MotionSaliency saliency;
  for (int k = 0; k < 5; ++k) {
    const auto& r = saliency.update(scene.render(k / 30.0), k / 30.0);
    EXPECT_FALSE(r.fresh);
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.mass, 0.0);
    EXPECT_TRUE(r.regions.empty());
  }
}

TEST(MotionSaliency, NoiseFloorDropsSmallDifferences) {
  // A global brightness change of 3 grey levels is below the default floor of 10; with the
  // floor at 0 it is all the mass there is.
  const cv::Mat a(60, 80, CV_8UC3, cv::Scalar::all(100));
  const cv::Mat b(60, 80, CV_8UC3, cv::Scalar::all(103));
  sm::MotionSaliency with_floor;
  with_floor.update(a, 0.0);
  EXPECT_EQ(with_floor.update(b, 0.1).mass, 0.0);
  sm::MotionSaliency::Params p;
  p.noise_floor = 0;
  sm::MotionSaliency without(p);
  without.update(a, 0.0);
  const auto& r = without.update(b, 0.1);
  EXPECT_DOUBLE_EQ(r.mass, 3.0 * 60 * 80);
  EXPECT_TRUE(r.fresh);
  EXPECT_NEAR(r.position.x, 39.5, 1e-9);
  EXPECT_NEAR(r.position.y, 29.5, 1e-9);
}

TEST(MotionSaliency, TwoObjectsMovingApartGiveTwoRegionsWithTheirCentres) {
  // Two boxes moving apart at ±120 px/s (4 px a frame) over a textured background.
  const tb::MovingShapes scene({320, 240}, 11,
                               {tb::Shape::box({110, 100}, 24, 30, cv::Scalar(250, 250, 250), {-120, 0}),
                                tb::Shape::box({210, 140}, 28, 28, cv::Scalar(15, 10, 20), {120, 0})});
  sm::MotionSaliency saliency;
  int ids[2] = {0, 0};
  cv::Point2d previous[2];
  double mean_speed[2] = {0.0, 0.0};
  for (int k = 0; k < 8; ++k) {
    const double t = k / 30.0;
    const auto& r = saliency.update(scene.render(t), t);
    if (k == 0) continue;
    ASSERT_EQ(r.regions.size(), 2U) << k;
    for (std::size_t i = 0; i < 2; ++i) {
      const cv::Point2d expected = mask_centre(scene.mask(i, t - 1 / 30.0), scene.mask(i, t), scene.background(),
                                               grey(scene.shapes()[i].bgr), saliency.params().noise_floor);
      // The region nearest to shape i.
      const sm::MotionRegion* best = nullptr;
      for (const auto& reg : r.regions) {
        if (best == nullptr || cv::norm(reg.position - expected) < cv::norm(best->position - expected)) best = &reg;
      }
      ASSERT_NE(best, nullptr);
      EXPECT_TRUE(best->fresh);
      // All of the object's difference lies in its region: its centre is exact.
      EXPECT_NEAR(best->position.x, expected.x, 1e-6) << k << " shape " << i;
      EXPECT_NEAR(best->position.y, expected.y, 1e-6) << k << " shape " << i;
      EXPECT_TRUE(best->bbox.contains(cv::Point(static_cast<int>(expected.x), static_cast<int>(expected.y))));
      if (k == 1) {
        ids[i] = best->id;
        EXPECT_EQ(best->age, 0);
        EXPECT_EQ(best->speed, 0.0);
      } else {
        EXPECT_EQ(best->id, ids[i]) << "ids persist while the region keeps moving";
        EXPECT_EQ(best->age, k - 1);
        const cv::Point2d v = (expected - previous[i]) * 30.0;
        EXPECT_NEAR(best->velocity.x, v.x, 1e-4) << k;
        EXPECT_NEAR(best->velocity.y, v.y, 1e-4) << k;
        EXPECT_NEAR(best->speed, cv::norm(v), 1e-4) << k;
        mean_speed[i] += best->speed / 6.0;
      }
      previous[i] = expected;
    }
    EXPECT_NE(ids[0], ids[1]);
    EXPECT_LT(r.regions[0].id, r.regions[1].id) << "sorted by id";
  }
  // The texture under the moving edges changes from frame to frame, so each centre moves by
  // about, not exactly, 4 px a frame; on average the speed is the objects' 120 px/s.
  EXPECT_NEAR(mean_speed[0], 120.0, 12.0);
  EXPECT_NEAR(mean_speed[1], 120.0, 12.0);
}

TEST(MotionSaliency, ARegionThatPausesKeepsItsIdAndIsHeldMeanwhile) {
  sm::MotionSaliency saliency;  // region_hold_frames = 5
  const std::vector<int> x{20, 24, 28, 28, 28, 32, 36};
  int id = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto& r = saliency.update(box_frame({160, 80}, x[k], 20, 20, 20), 0.1 * static_cast<double>(k));
    if (k == 0) continue;
    ASSERT_EQ(r.regions.size(), 1U) << k;
    const sm::MotionRegion& reg = r.regions[0];
    if (k == 1) id = reg.id;
    EXPECT_EQ(reg.id, id) << k;
    const bool paused = k == 3 || k == 4;
    EXPECT_EQ(reg.fresh, !paused) << k;
    EXPECT_EQ(reg.missed, paused ? static_cast<int>(k) - 2 : 0) << k;
    if (paused) {
      EXPECT_EQ(reg.speed, 0.0);
      EXPECT_EQ(reg.mass, 0.0);
    }
  }
  // Unseen for longer than region_hold_frames: dropped.
  for (int k = 0; k < 6; ++k) saliency.update(box_frame({160, 80}, 36, 20, 20, 20), 1.0 + k);
  EXPECT_TRUE(saliency.result().regions.empty());
}

TEST(MotionSaliency, AtMostMaxRegionsAndTheLargestAreKept) {
  // Six boxes of increasing size moving down; K = 4 keeps the four largest.
  std::vector<tb::Shape> shapes;
  for (int i = 0; i < 6; ++i) {
    shapes.push_back(tb::Shape::box({40.0 + 80 * i, 60}, 10.0 + 4 * i, 10.0 + 4 * i, cv::Scalar(250, 250, 250), {0, 60}));
  }
  const tb::MovingShapes scene({480, 160}, 2, shapes, 0.0);
  sm::MotionSaliency saliency;
  saliency.update(scene.render(0.0), 0.0);
  const auto& r = saliency.update(scene.render(0.1), 0.1);
  ASSERT_EQ(r.regions.size(), 4U);
  for (const auto& reg : r.regions) EXPECT_GT(reg.position.x, 40.0 + 80 * 1.5) << "a small box was kept";
}

TEST(MotionSaliency, RegionsCanBeDisabled) {
  sm::MotionSaliency::Params p;
  p.max_regions = 0;
  sm::MotionSaliency saliency(p);
  saliency.update(box_frame({100, 100}, 10, 10, 20, 20), 0.0);
  const auto& r = saliency.update(box_frame({100, 100}, 16, 10, 20, 20), 0.1);
  EXPECT_TRUE(r.fresh);
  EXPECT_TRUE(r.regions.empty());
}

TEST(MotionSaliency, ArmAndBallSceneGivesTwoTrackedRegions) {
  const tb::MovingShapes scene = tb::MovingShapes::arm_and_ball();
  sm::MotionSaliency saliency;
  int arm_id = 0, frames_with_arm = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.2 + k / 30.0;
    const auto& r = saliency.update(scene.render(t), t);
    if (k < 2) continue;
    // The region nearest to the hand.
    const cv::Point2d hand = scene.centre(0, t);
    const sm::MotionRegion* best = nullptr;
    for (const auto& reg : r.regions) {
      if (reg.fresh && (best == nullptr || cv::norm(reg.position - hand) < cv::norm(best->position - hand))) best = &reg;
    }
    ASSERT_NE(best, nullptr) << k;
    if (arm_id == 0) arm_id = best->id;
    frames_with_arm += best->id == arm_id;
  }
  EXPECT_EQ(frames_with_arm, 28) << "the arm keeps one id";
}

TEST(MotionSaliency, DefaultsWorkOnTheNoisyArmWorldCamera) {
  // Camera noise (σ = 2 per channel), flicker and a person with a ball: the noise floor keeps
  // the regions on the motion (with noise_floor = 0 this fails: 47 of 149 frames), and a
  // region lies on the arm in most frames.
  tb::DeterministicClock clock;
  tb::ArmWorld::Params p;
  p.distractor = tb::ArmWorld::Distractor::random;
  tb::ArmWorld world(clock, p);
  sm::MotionSaliency saliency;
  int frames = 0, fresh = 0, region_on_arm = 0;
  const cv::Rect view(0, 0, tb::ArmWorld::kViewSize.width, tb::ArmWorld::kViewSize.height);
  auto near_arm = [&](cv::Point2d q) {
    const cv::Rect box = cv::Rect(static_cast<int>(q.x) - 8, static_cast<int>(q.y) - 8, 16, 16) & view;
    return box.area() > 0 && cv::countNonZero(world.body_mask()(box)) > 0;
  };
  for (int k = 0; k < 150; ++k) {
    Eigen::VectorXd v(3);
    v << 0.8 * std::sin(k / 10.0), 0.6 * std::cos(k / 7.0), 0.0;
    world.arm().command_velocities(v);
    clock.advance(1 / 30.0);
    const auto frame = world.camera().grab();
    ASSERT_TRUE(frame.has_value());
    const auto& r = saliency.update(frame->image, frame->stamp);
    if (k == 0) continue;
    ++frames;
    fresh += r.fresh;
    for (const auto& reg : r.regions) {
      if (reg.fresh && near_arm(reg.position)) {
        ++region_on_arm;
        break;
      }
    }
  }
  EXPECT_GE(fresh, frames - 5);
  EXPECT_GE(region_on_arm, frames * 8 / 10);
}

TEST(MotionSaliency, AllocatesNothingAfterTheFirstFrame) {
  const tb::MovingShapes scene = tb::MovingShapes::arm_and_ball();
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 12; ++k) frames.push_back(scene.render(k / 30.0));
  sm::MotionSaliency saliency;
  saliency.update(frames[0], 0.0);
  saliency.update(frames[1], 1 / 30.0);
  const uchar* diff = saliency.difference().data;
  const std::size_t before = sm::test::allocation_count();
  for (int k = 2; k < 12; ++k) saliency.update(frames[static_cast<std::size_t>(k)], k / 30.0);
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_EQ(saliency.difference().data, diff);
  EXPECT_FALSE(saliency.result().regions.empty());
}

TEST(MotionSaliency, MovableNotCopyable) {
  static_assert(std::is_move_constructible_v<sm::MotionSaliency> && std::is_move_assignable_v<sm::MotionSaliency>);
  static_assert(!std::is_copy_constructible_v<sm::MotionSaliency> && !std::is_copy_assignable_v<sm::MotionSaliency>);
  sm::MotionSaliency a, reference;
  for (int k = 0; k < 2; ++k) {
    a.update(box_frame({100, 100}, 10 + 5 * k, 10, 20, 20), 0.1 * k);
    reference.update(box_frame({100, 100}, 10 + 5 * k, 10, 20, 20), 0.1 * k);
  }
  sm::MotionSaliency b(std::move(a));
  const auto& r = b.update(box_frame({100, 100}, 20, 10, 20, 20), 0.2);
  const auto& expected = reference.update(box_frame({100, 100}, 20, 10, 20, 20), 0.2);
  EXPECT_EQ(r.position, expected.position);
  EXPECT_EQ(r.velocity, expected.velocity);
  ASSERT_EQ(r.regions.size(), expected.regions.size());
  EXPECT_EQ(r.regions[0].id, expected.regions[0].id);
}

TEST(MotionSaliency, ResetAcceptsANewSizeAndIdsKeepGrowing) {
  sm::MotionSaliency saliency;
  saliency.update(box_frame({100, 100}, 10, 10, 20, 20), 0.0);
  const int id = saliency.update(box_frame({100, 100}, 16, 10, 20, 20), 0.1).regions.at(0).id;
  saliency.reset();
  EXPECT_FALSE(saliency.result().valid);
  saliency.update(box_frame({50, 40}, 10, 10, 10, 10), 0.0);  // earlier stamp is fine after reset
  const auto& r = saliency.update(box_frame({50, 40}, 14, 10, 10, 10), 0.1);
  ASSERT_EQ(r.regions.size(), 1U);
  EXPECT_GT(r.regions[0].id, id);
}

TEST(MotionSaliency, BadInputThrows) {
  sm::MotionSaliency saliency;
  const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar::all(0));
  SM_EXPECT_INVALID(saliency.update(cv::Mat(), 0.0), "MotionSaliency::update", "frame", "empty");
  SM_EXPECT_INVALID(saliency.update(cv::Mat(48, 64, CV_8UC1), 0.0), "MotionSaliency::update", "frame", "CV_8UC3");
  SM_EXPECT_INVALID(saliency.update(frame, std::numeric_limits<double>::quiet_NaN()), "MotionSaliency::update",
                    "stamp", "finite");
  SM_EXPECT_INVALID(saliency.update(frame, std::numeric_limits<double>::infinity()), "MotionSaliency::update",
                    "stamp");
  saliency.update(frame, 1.0);
  SM_EXPECT_INVALID(saliency.update(frame, 0.5), "MotionSaliency::update", "stamp", "greater than the previous");
  SM_EXPECT_INVALID(saliency.update(frame, 1.0), "MotionSaliency::update", "stamp");
  SM_EXPECT_INVALID(saliency.update(cv::Mat(40, 64, CV_8UC3), 2.0), "MotionSaliency::update", "frame", "64x48");
  EXPECT_NO_THROW(saliency.update(frame, 1.5));

  auto with = [](auto change) {
    sm::MotionSaliency::Params p;
    change(p);
    return p;
  };
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.min_mean_difference = -1; })),
                    "MotionSaliency::Params", "min_mean_difference");
  SM_EXPECT_INVALID(
      (void)sm::MotionSaliency(with([](auto& p) { p.min_mean_difference = std::numeric_limits<double>::quiet_NaN(); })),
      "MotionSaliency::Params", "min_mean_difference");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.noise_floor = 255; })), "MotionSaliency::Params",
                    "noise_floor");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.max_regions = -1; })), "MotionSaliency::Params",
                    "max_regions");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.region_cell_mean = 0; })),
                    "MotionSaliency::Params", "region_cell_mean");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.region_link = -1; })), "MotionSaliency::Params",
                    "region_link");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.region_min_cells = 0; })),
                    "MotionSaliency::Params", "region_min_cells");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.region_gate = 0; })), "MotionSaliency::Params",
                    "region_gate");
  SM_EXPECT_INVALID((void)sm::MotionSaliency(with([](auto& p) { p.region_hold_frames = -2; })),
                    "MotionSaliency::Params", "region_hold_frames");
}

// A result kept by copy, or written into a caller-owned result, survives later updates.
TEST(MotionSaliency, KeptResultsSurviveTheNextUpdate) {
  const tb::MovingShapes scene = tb::MovingShapes::arm_and_ball();
  sm::MotionSaliency saliency;
  sm::SaliencyResult owned;
  saliency.update(scene.render(0.0), 0.0, owned);
  saliency.update(scene.render(1 / 30.0), 1 / 30.0, owned);
  const sm::SaliencyResult kept = saliency.result();
  ASSERT_TRUE(owned.fresh);
  ASSERT_FALSE(owned.regions.empty());
  const cv::Point2d position = owned.position;
  const int first_id = owned.regions.front().id;
  for (int k = 2; k < 20; ++k) saliency.update(scene.render(k / 30.0), k / 30.0);
  ASSERT_NE(saliency.result().position, position) << "the scene must move for the test to mean anything";
  EXPECT_EQ(owned.position, position);
  EXPECT_EQ(kept.position, position);
  EXPECT_EQ(owned.stamp, 1 / 30.0);
  EXPECT_EQ(owned.regions.front().id, first_id);
  EXPECT_EQ(kept.regions.size(), owned.regions.size());
  // Written into the caller's storage without allocating once it has held the regions.
  std::vector<cv::Mat> frames;
  for (int k = 20; k < 26; ++k) frames.push_back(scene.render(k / 30.0));
  saliency.update(frames[0], 20 / 30.0, owned);
  const std::size_t before = sm::test::allocation_count();
  for (int k = 1; k < 6; ++k) saliency.update(frames[static_cast<std::size_t>(k)], (20 + k) / 30.0, owned);
  EXPECT_EQ(sm::test::allocation_count(), before);
}
