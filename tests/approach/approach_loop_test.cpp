// ApproachLoop (002 §3–5) on the testbed's can table: with a hand-set network and an oracle
// helper the robot reaches the goal in front of the target can (ground truth of the world, not
// the loop's own estimate) under both walk policies and acts on the target's blob; with an
// uninformative network deliberation asks at every step and pauses the base when the helper does
// not answer; without deliberation it never asks; a running loop allocates nothing per step;
// a face cut by the side of the frame turns the neck, one too close to see whole makes the robot
// step back (both used to stall the loop until max_duration); bad construction throws.
#include "allocation_counter.hpp"

#include <sensorimotor/approach/approach_loop.hpp>
#include <sensorimotor/approach/colour_blobs.hpp>
#include <sensorimotor/testbed/can_table.hpp>
#include <sensorimotor/testbed/clock.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

// Levels ascend with the intensity of each Table 2 feature: F1–F4 are errors (0 = as
// anticipated), F5 counts agreeing topology bits.
sm::Discretizer hand_discretizer() {
  return sm::Discretizer({{0.0, 0.06, 0.25}, {0.0, 0.3, 1.0}, {0.0, 0.25, 0.8}, {0.0, 0.06, 0.25}, {2.0, 3.0, 4.0}});
}

// The object's blob lies where it was anticipated (F1, F4: the discriminative features), keeps
// its area and aspect (F2, F3: weaker) and its topology (F5); the others do not.
sm::NaiveBayesNet hand_net() {
  sm::NaiveBayesNet net({3, 3, 3, 3, 3});
  net.set_prior(0.4);
  Eigen::MatrixXd where(2, 3), shape(2, 3), topology(2, 3);
  where << 0.1, 0.3, 0.6, 0.8, 0.15, 0.05;  // row b: P(O_i | B_i = b)
  shape << 0.3, 0.35, 0.35, 0.5, 0.3, 0.2;
  topology << 0.4, 0.35, 0.25, 0.15, 0.25, 0.6;
  net.set_o_given_b(0, where);
  net.set_o_given_b(1, shape);
  net.set_o_given_b(2, shape);
  net.set_o_given_b(3, where);
  net.set_o_given_b(4, topology);
  Eigen::Matrix2d b;
  b << 0.9, 0.1, 0.1, 0.9;
  for (std::size_t i = 0; i < 5; ++i) net.set_b_given_object(i, b);
  return net;
}

sm::ApproachLoop::Params loop_params(const tb::CanTable::Params& p, sm::WalkPolicy policy) {
  sm::ApproachLoop::Params lp;
  lp.policy = policy;
  lp.camera.fx = p.fx, lp.camera.fy = p.fy, lp.camera.cx = p.cx, lp.camera.cy = p.cy, lp.camera.size = p.size;
  lp.camera.pivot = p.neck_pivot;
  lp.camera.camera_in_head = p.camera_in_head;
  lp.face = {p.can_width, p.can_height, p.table_height + p.can_height / 2};
  lp.desired = {0.35, 0.0, lp.face.centre_height, 0.0};
  lp.detector.colour = p.face_colour;
  lp.expected_delay = p.delay_mean;
  lp.max_duration = 400.0;
  return lp;
}

// The oracle of the testbed: the candidate whose centroid lies on the target's face.
sm::HelpCallback oracle(const tb::CanTable& world, int* calls) {
  return [&world, calls](const sm::HelpRequest& r) -> std::optional<std::size_t> {
    ++*calls;
    for (std::size_t i = 0; i < r.count; ++i) {
      if (world.can_at(r.candidates[i].centroid) == world.target()) return i;
    }
    return std::nullopt;
  };
}

}  // namespace

TEST(ApproachLoop, ReachesTheTargetUnderBothPolicies) {
  const sm::Discretizer disc = hand_discretizer();
  const sm::NaiveBayesNet net = hand_net();
  for (const sm::WalkPolicy policy : {sm::WalkPolicy::step_by_step, sm::WalkPolicy::continuous}) {
    for (const int target : {0, 1}) {
      SCOPED_TRACE(::testing::Message() << "policy " << static_cast<int>(policy) << " target " << target);
      tb::DeterministicClock clock;
      tb::CanTable::Params p;
      p.seed = 11 + static_cast<std::uint64_t>(target);
      p.cans = 2;
      p.target = target;
      p.start = {-0.9, 0.05, -0.1};
      tb::CanTable world(clock, p);
      int calls = 0;
      sm::ApproachLoop loop(world.camera(), world.neck(), world.base(), clock, disc, net, loop_params(p, policy), oracle(world, &calls));
      int on_target = 0, acted = 0;
      const sm::ApproachReport r = loop.run([&](const sm::StepReport& s) {
        if (s.chosen && (s.status == sm::StepStatus::walking || s.status == sm::StepStatus::identified)) {
          ++acted;
          if (world.can_at(s.centroids[*s.chosen]) == target) ++on_target;
        }
      });
      ASSERT_TRUE(r.arrived);
      EXPECT_GE(calls, 1);  // the first identification comes from the helper
      const auto [distance, yaw] = world.goal_error(target, 0.35);
      EXPECT_LT(distance, 0.06);
      EXPECT_LT(yaw, 0.15);
      EXPECT_GT(acted, 3);
      EXPECT_GE(on_target, acted - 1);  // at most one slip onto the neighbour
      EXPECT_FALSE(world.base().moving());
    }
  }
}

TEST(ApproachLoop, DeliberationAsksWhenTheNetCannotTell) {
  const sm::Discretizer disc = hand_discretizer();
  const sm::NaiveBayesNet blind({3, 3, 3, 3, 3});  // every posterior ½: p_d = 0
  tb::DeterministicClock clock;
  tb::CanTable::Params p;
  p.seed = 5;
  p.miss_probability = 0.0;
  p.false_blob_probability = 0.0;
  tb::CanTable world(clock, p);
  int answers_left = 1;  // the first identification only
  sm::ApproachLoop loop(world.camera(), world.neck(), world.base(), clock, disc, blind,
                        loop_params(p, sm::WalkPolicy::step_by_step), [&](const sm::HelpRequest& r) -> std::optional<std::size_t> {
                          if (answers_left-- <= 0) return std::nullopt;
                          for (std::size_t i = 0; i < r.count; ++i) {
                            if (world.can_at(r.candidates[i].centroid) == world.target()) return i;
                          }
                          return std::nullopt;
                        });
  EXPECT_EQ(loop.step().status, sm::StepStatus::identified);
  for (int k = 0; k < 3; ++k) {
    const sm::StepReport& s = loop.step();
    ASSERT_TRUE(s.selection);
    EXPECT_NEAR(s.selection->p_o, 0.5, 1e-12);
    EXPECT_EQ(s.selection->p_d, 0.0);
    EXPECT_TRUE(s.asked);
    EXPECT_FALSE(s.answered);
    EXPECT_EQ(s.status, sm::StepStatus::paused);
    EXPECT_FALSE(world.base().moving());
  }
  // Deliberation off: the same net's choice is acted on without asking.
  tb::DeterministicClock clock2;
  tb::CanTable world2(clock2, p);
  sm::ApproachLoop::Params off = loop_params(p, sm::WalkPolicy::step_by_step);
  off.deliberation.enabled = false;
  int calls = 0;
  sm::ApproachLoop loop2(world2.camera(), world2.neck(), world2.base(), clock2, disc, blind, off, oracle(world2, &calls));
  EXPECT_EQ(loop2.step().status, sm::StepStatus::identified);
  for (int k = 0; k < 3; ++k) {
    const sm::StepReport& s = loop2.step();
    EXPECT_FALSE(s.asked);
    EXPECT_EQ(s.status, sm::StepStatus::walking);
  }
  EXPECT_EQ(calls, 1);
}

namespace {

// One can, no misses or reflections; the first frame's blob of the can and whether it touches
// the border (bottom: its last row is the frame's).
struct FirstView {
  bool touches_border = false, touches_bottom = false;
};
FirstView first_view(const tb::CanTable::Params& p) {
  tb::DeterministicClock clock;
  tb::CanTable world(clock, p);
  sensorimotor::robot::Frame frame;
  world.camera().grab_into(frame);
  sm::ColourBlobDetector::Params dp;
  dp.colour = p.face_colour;
  sm::ColourBlobDetector d(dp);
  FirstView v;
  for (std::size_t i = 0; i < d.detect(frame.image, p.neck_start); ++i) {
    if (world.can_at(d.blob(i).centroid) != 0) continue;
    v.touches_border = d.touches_border(i);
    const cv::Rect box = d.bounding_box(i);
    v.touches_bottom = box.y + box.height == frame.image.rows;
  }
  return v;
}

tb::CanTable::Params one_can() {
  tb::CanTable::Params p;
  p.seed = 3;
  p.cans = 1;
  p.target = 0;
  p.miss_probability = 0.0;
  p.false_blob_probability = 0.0;
  p.peak_probability = 0.0;
  return p;
}

// A step-by-step loop on `p` with the hand-set net and the oracle; the loop keeps references to
// the world, the discretiser and the net, so they live beside it.
struct OneCanLoop {
  explicit OneCanLoop(const tb::CanTable::Params& p)
      : world(clock, p), loop(world.camera(), world.neck(), world.base(), clock, disc, net, loop_params(p, sm::WalkPolicy::step_by_step),
                             oracle(world, &calls)) {}
  tb::DeterministicClock clock;
  tb::CanTable world;
  const sm::Discretizer disc = hand_discretizer();
  const sm::NaiveBayesNet net = hand_net();
  int calls = 0;
  sm::ApproachLoop loop;
};

}  // namespace

TEST(ApproachLoop, AFaceCutByTheSideTurnsTheNeckUntilItIsSeenWhole) {
  tb::CanTable::Params p = one_can();
  bool found = false;
  for (double yaw = 0.2; yaw < 0.9 && !found; yaw += 0.01) {  // the first neck yaw that cuts the face
    p.neck_start = {0.35, yaw};
    found = first_view(p).touches_border;
  }
  ASSERT_TRUE(found);
  OneCanLoop run(p);
  tb::CanTable& world = run.world;
  sm::ApproachLoop& loop = run.loop;
  const sm::StepReport& first = loop.step();
  EXPECT_EQ(first.status, sm::StepStatus::unidentified);
  EXPECT_LT(first.neck_target[1], p.neck_start[1] - 0.05);  // turned back toward the can (it lies to the right)
  const sm::ApproachReport r = loop.run();
  ASSERT_TRUE(r.arrived);
  EXPECT_LT(world.goal_error(0, 0.35).first, 0.06);
}

TEST(ApproachLoop, TooCloseToSeeTheFaceStepsBack) {
  tb::CanTable::Params p = one_can();
  p.neck_start = {p.neck_upper[0], 0.0};  // already the lowest gaze
  bool found = false;
  for (double x = -0.35; x < -0.02 && !found; x += 0.01) {  // the farthest start that cuts the face at the bottom
    p.start = {x, 0.0, 0.0};
    found = first_view(p).touches_bottom;
  }
  ASSERT_TRUE(found);
  OneCanLoop run(p);
  tb::CanTable& world = run.world;
  sm::ApproachLoop& loop = run.loop;
  const sm::StepReport& first = loop.step();
  EXPECT_EQ(first.status, sm::StepStatus::unidentified);
  EXPECT_LT(first.command.dx, 0.0);
  EXPECT_EQ(first.command.dy, 0.0);
  const double x0 = world.pose().x;
  int steps = 1;
  while (loop.step().status == sm::StepStatus::unidentified && steps < 50) ++steps;
  EXPECT_LT(steps, 50);  // the face came into view whole: identified
  EXPECT_LT(world.pose().x, x0);  // by stepping back
}

TEST(ApproachLoop, RunningStepsAllocateNothing) {
  const sm::Discretizer disc = hand_discretizer();
  const sm::NaiveBayesNet net = hand_net();
  tb::DeterministicClock clock;
  tb::CanTable::Params p;
  p.seed = 9;
  p.cans = 3;
  p.target = 1;
  tb::CanTable world(clock, p);
  int calls = 0;
  sm::ApproachLoop loop(world.camera(), world.neck(), world.base(), clock, disc, net, loop_params(p, sm::WalkPolicy::continuous),
                        oracle(world, &calls));
  sm::StepReport out;
  for (int k = 0; k < 3; ++k) loop.step(out);
  const std::size_t before = sm::test::allocation_count();
  int walking = 0;
  for (int k = 0; k < 40 && out.status != sm::StepStatus::arrived; ++k) {
    loop.step(out);
    walking += out.status == sm::StepStatus::walking ? 1 : 0;
  }
  EXPECT_EQ(sm::test::allocation_count() - before, 0u);
  EXPECT_GT(walking, 10);
}

TEST(ApproachLoop, BadConstructionThrows) {
  tb::DeterministicClock clock;
  tb::CanTable world(clock, tb::CanTable::Params{});
  const sm::ApproachLoop::Params lp = loop_params(world.params(), sm::WalkPolicy::step_by_step);
  const sm::Discretizer four({{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}});
  const sm::NaiveBayesNet net = hand_net();
  SM_EXPECT_INVALID(sm::ApproachLoop(world.camera(), world.neck(), world.base(), clock, four, net, lp), "ApproachLoop", "discretizer");
  const sm::NaiveBayesNet two_levels({2, 2, 2, 2, 2});
  SM_EXPECT_INVALID(sm::ApproachLoop(world.camera(), world.neck(), world.base(), clock, hand_discretizer(), two_levels, lp),
                    "ApproachLoop", "net");
  sm::ApproachLoop::Params bad = lp;
  bad.expected_delay = 0.0;
  SM_EXPECT_INVALID(sm::ApproachLoop(world.camera(), world.neck(), world.base(), clock, hand_discretizer(), net, bad),
                    "ApproachLoop::Params::validate", "expected_delay");
  bad = lp;
  bad.continuous_margin = 0.5;
  SM_EXPECT_INVALID(sm::ApproachLoop(world.camera(), world.neck(), world.base(), clock, hand_discretizer(), net, bad),
                    "ApproachLoop::Params::validate", "continuous_margin");
}
