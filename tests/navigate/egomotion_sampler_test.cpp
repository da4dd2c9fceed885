// navigate: the egomotion sampler on the rendered omnidirectional arena against the closed
// form of the commanded motion (a straight run forward or backward: T_y = ±1, ω_z = 0; a turn
// in place: T = 0, ω_z the commanded rate), the first frame, bad input.
#include <sensorimotor/navigate/mapper.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/omni_robot.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace nav = sensorimotor::navigate;
namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.25;  // s between frames

// The samples of `frames` frames of a noise-free robot commanded (v, ω) from (2.5, 3, θ = −π/2),
// i.e. facing +x in the middle of the 8 × 6 m room (room for 2 m either way). `first` is what
// the first frame gave.
std::vector<Eigen::Vector2d> samples_of(const tb::OmniArena& arena, double v, double omega, int frames,
                                        std::optional<Eigen::Vector2d>* first = nullptr,
                                        std::vector<sm::egomotion::EgomotionStatus>* statuses = nullptr) {
  tb::OmniRobot::Params rp;
  rp.dt = kDt;
  tb::OmniRobot robot(arena, {2.5, 3.0, -kPi / 2}, rp);
  robot.command_velocity({v, 0.0, omega});
  nav::EgomotionSampler sampler(arena.camera(), nav::EgomotionSampler::Params{});
  std::vector<Eigen::Vector2d> out;
  sm::robot::Frame frame;
  for (int k = 0; k < frames; ++k) {
    robot.grab_into(frame);
    const std::optional<Eigen::Vector2d> s = sampler.observe(frame);
    if (k == 0 && first != nullptr) *first = s;
    if (s) out.push_back(*s);
    if (k > 0 && statuses != nullptr) statuses->push_back(sampler.last().status);
  }
  return out;
}

}  // namespace

// Forward at 0.2 m/s: the unit translation is the robot's +Y (T_y = 1) and there is no turn.
TEST(EgomotionSampler, AForwardRunGivesTyOfOneAndNoTurn) {
  const tb::OmniArena arena(tb::OmniArena::small());
  std::optional<Eigen::Vector2d> first = Eigen::Vector2d::Zero();
  const std::vector<Eigen::Vector2d> s = samples_of(arena, 0.2, 0.0, 9, &first);
  EXPECT_FALSE(first.has_value()) << "the first frame has no interval";
  ASSERT_GE(s.size(), 7u) << "an estimate for most of the 8 intervals";
  for (const Eigen::Vector2d& x : s) {
    EXPECT_GT(x.x(), 0.95) << "T_y";
    EXPECT_LT(std::abs(x.y()), 1.0 * kDeg) << "omega_z";
  }
}

// Backward at 0.2 m/s: T_y = −1.
TEST(EgomotionSampler, ABackwardRunGivesTyOfMinusOne) {
  const tb::OmniArena arena(tb::OmniArena::small());
  const std::vector<Eigen::Vector2d> s = samples_of(arena, -0.2, 0.0, 9);
  ASSERT_GE(s.size(), 7u);
  for (const Eigen::Vector2d& x : s) {
    EXPECT_LT(x.x(), -0.95) << "T_y";
    EXPECT_LT(std::abs(x.y()), 1.0 * kDeg) << "omega_z";
  }
}

// A turn in place at 0.4 rad/s counter-clockwise: no translation (rotation_only, T_y = 0) and
// ω_z = +0.4 rad/s; the other way round −0.4 rad/s.
TEST(EgomotionSampler, ATurnInPlaceGivesNoTranslationAndTheCommandedRate) {
  const tb::OmniArena arena(tb::OmniArena::small());
  for (const double omega : {0.4, -0.4}) {
    std::vector<sm::egomotion::EgomotionStatus> statuses;
    const std::vector<Eigen::Vector2d> s = samples_of(arena, 0.0, omega, 9, nullptr, &statuses);
    ASSERT_GE(s.size(), 7u) << omega;
    for (const sm::egomotion::EgomotionStatus st : statuses)
      EXPECT_EQ(st, sm::egomotion::EgomotionStatus::rotation_only) << omega;
    for (const Eigen::Vector2d& x : s) {
      EXPECT_EQ(x.x(), 0.0) << "T_y at omega " << omega;
      EXPECT_NEAR(x.y(), omega, 0.1 * std::abs(omega)) << "omega_z at omega " << omega;
    }
  }
}

// The sampler takes grey frames as well, and reset() starts a new run: the next frame gives
// no sample.
TEST(EgomotionSampler, ResetForgetsThePreviousFrame) {
  const tb::OmniArena arena(tb::OmniArena::small());
  nav::EgomotionSampler sampler(arena.camera(), nav::EgomotionSampler::Params{});
  const cv::Mat a = arena.render({2.5, 3.0, -kPi / 2}, {}, 1);
  const cv::Mat b = arena.render({2.55, 3.0, -kPi / 2}, {}, 2);  // 5 cm forward (+x)
  EXPECT_FALSE(sampler.observe({sm::DeepMat(a), 0.0}).has_value());
  const std::optional<Eigen::Vector2d> s = sampler.observe({sm::DeepMat(b), 0.25});
  ASSERT_TRUE(s.has_value());
  EXPECT_GT(s->x(), 0.95);
  EXPECT_EQ(sampler.last().status, sm::egomotion::EgomotionStatus::ok);
  sampler.reset();
  EXPECT_FALSE(sampler.observe({sm::DeepMat(a), 0.5}).has_value());
}

TEST(EgomotionSampler, BadInputThrowsNamingTheFunctionAndArgument) {
  const tb::OmniArena arena(tb::OmniArena::small());
  const cv::Size size = arena.params().image_size;
  const cv::Mat grey(size, CV_8UC1, cv::Scalar(100));
  nav::EgomotionSampler sampler(arena.camera(), nav::EgomotionSampler::Params{});
  const auto frame = [](const cv::Mat& m, double stamp) { return sm::robot::Frame{sm::DeepMat(m), stamp}; };
  SM_EXPECT_INVALID((void)sampler.observe(frame(cv::Mat(), 0.0)), "EgomotionSampler::observe", "frame.image");
  SM_EXPECT_INVALID((void)sampler.observe(frame(cv::Mat(size, CV_32FC1, cv::Scalar(0)), 0.0)),
                    "EgomotionSampler::observe", "frame.image");
  SM_EXPECT_INVALID((void)sampler.observe(frame(grey, std::nan(""))), "EgomotionSampler::observe",
                    "frame.stamp");
  SM_EXPECT_INVALID((void)sampler.observe(frame(grey, std::numeric_limits<double>::infinity())),
                    "EgomotionSampler::observe", "frame.stamp");
  ASSERT_FALSE(sampler.observe(frame(grey, 1.0)).has_value());
  SM_EXPECT_INVALID(
      (void)sampler.observe(frame(cv::Mat(size.height + 2, size.width, CV_8UC1, cv::Scalar(100)), 2.0)),
      "EgomotionSampler::observe", "frame.image");
  SM_EXPECT_INVALID((void)sampler.observe(frame(grey, 1.0)), "EgomotionSampler::observe", "frame.stamp");
  SM_EXPECT_INVALID((void)sampler.observe(frame(grey, 0.5)), "EgomotionSampler::observe", "frame.stamp");
  SM_EXPECT_INVALID((void)sampler.observe(frame(grey, std::nan(""))), "EgomotionSampler::observe",
                    "frame.stamp");
  // After the rejected frames the sampler still holds the frame at 1.0 s: a later one is accepted.
  EXPECT_NO_THROW((void)sampler.observe(frame(grey, 1.25)));
}

// A copy keeps its own previous frame: after the original has observed two more frames, the
// copy's next interval is still the one from the frame both had seen (as a fresh sampler's),
// not one from the original's latest frame.
TEST(EgomotionSampler, ACopyKeepsItsOwnPreviousFrame) {
  const tb::OmniArena arena(tb::OmniArena::small());
  tb::OmniRobot::Params rp;
  rp.dt = kDt;
  tb::OmniRobot robot(arena, {2.5, 3.0, -kPi / 2}, rp);
  robot.command_velocity({0.2, 0.0, 0.0});
  std::vector<sm::robot::Frame> frames(4);
  for (sm::robot::Frame& f : frames) robot.grab_into(f);
  nav::EgomotionSampler original(arena.camera(), nav::EgomotionSampler::Params{});
  (void)original.observe(frames[0]);
  nav::EgomotionSampler copy = original;
  (void)original.observe(frames[1]);
  (void)original.observe(frames[3]);
  const std::optional<Eigen::Vector2d> from_copy = copy.observe(frames[1]);
  nav::EgomotionSampler fresh(arena.camera(), nav::EgomotionSampler::Params{});
  (void)fresh.observe(frames[0]);
  const std::optional<Eigen::Vector2d> expected = fresh.observe(frames[1]);
  ASSERT_TRUE(expected.has_value());
  ASSERT_TRUE(from_copy.has_value());
  EXPECT_EQ(from_copy->x(), expected->x());
  EXPECT_EQ(from_copy->y(), expected->y());
}
