// Regression tests of what tests/fuzz found in the body module (docs/fuzzing.md).

#include <sensorimotor/body.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstddef>
#include <limits>

namespace sm = sensorimotor;

namespace {

cv::Mat texture(int width, int height) {
  cv::Mat gray(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) gray.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x * 37 + y * 91 + (x / 4) * (y / 3) * 13) % 256);
  }
  return gray;
}

}  // namespace

// fuzz_body_definition: a window of 2^40 passed validate(); each candidate's window then failed
// to allocate (std::length_error).
TEST(FuzzRegression, BodyDefinitionWindowIsBounded) {
  sm::BodyDefinition::Params p;
  p.window = std::size_t{1} << 40;
  SM_EXPECT_INVALID(sm::BodyDefinition{p}, "BodyDefinition::Params::validate", "window", "1000000");
}

// fuzz_body_definition: a posture jump between finite postures (1.7e308 to −1.7e308) made
// V_a = |Δq_a| / Δt infinite and observe() threw SlidingPearson::push's "b must be finite".
TEST(FuzzRegression, BodyDefinitionCapsTheSpeedsItCorrelates) {
  sm::BodyDefinition body(sm::BodyDefinition::Params{});
  const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  const Eigen::VectorXd q_h = Eigen::VectorXd::Zero(6);
  (void)body.observe(frame, 0.0, q_h, Eigen::VectorXd::Constant(7, 1.7e308));
  const sm::BodyObservation* o = nullptr;
  EXPECT_NO_THROW(o = &body.observe(frame, 0.1, q_h, Eigen::VectorXd::Constant(7, -1.7e308)));
  ASSERT_NE(o, nullptr);
  EXPECT_TRUE(o->sampled);
  EXPECT_TRUE(std::isfinite(o->arm_speed));
}

// fuzz_body_definition (finding 68): stamps from −1.7e308 to 1.7e308 and a posture jump of the
// same size: Δt and |Δq_a| both overflowed, V_a = ∞ / ∞ was NaN, std::min kept it, and
// observe() threw SlidingPearson::push's "b must be finite". Both now count as the largest
// speed: the sample is taken, V_a is finite and the head counts as moving.
TEST(FuzzRegression, BodyDefinitionSpeedOfAnOverflowingIntervalIsFinite) {
  sm::BodyDefinition body(sm::BodyDefinition::Params{});
  const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  (void)body.observe(frame, -1.7e308, Eigen::VectorXd::Constant(6, -1.7e308), Eigen::VectorXd::Constant(7, 1.7e308));
  const sm::BodyObservation* o = nullptr;
  EXPECT_NO_THROW(o = &body.observe(frame, 1.7e308, Eigen::VectorXd::Constant(6, 1.7e308), Eigen::VectorXd::Constant(7, -1.7e308)));
  ASSERT_NE(o, nullptr);
  EXPECT_TRUE(o->sampled);
  EXPECT_EQ(o->arm_speed, sm::SlidingPearson::max_sample);
  EXPECT_TRUE(o->head_moving);
}

// fuzz_view_shift_estimator: head_joints = 2^31 allocated a 2^31 x 2^31 matrix (std::bad_alloc);
// min_pairs = SIZE_MAX (valid: never enough pairs) was rejected as "-1".
TEST(FuzzRegression, ViewShiftEstimatorBounds) {
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(Eigen::Index{1} << 31), "ViewShiftEstimator", "head_joints", "1000");
  sm::ViewShiftEstimator::Params p;
  p.min_pairs = std::numeric_limits<std::size_t>::max();
  EXPECT_NO_THROW(sm::ViewShiftEstimator(2, p));
}

// fuzz_view_shift_estimator: a head step of 1e300 was kept as a pair; Σ Δq Δqᵀ became Inf for
// good and jacobian() NaN.
TEST(FuzzRegression, ViewShiftEstimatorSkipsAbsurdSteps) {
  sm::ViewShiftEstimator::Params p;
  p.min_pairs = 2;
  sm::ViewShiftEstimator estimator(2, p);
  const cv::Mat view = texture(64, 48);  // a still view: every pair measures s = 0
  Eigen::Vector2d q(0.0, 0.0);
  (void)estimator.observe(view, q);
  q << 1e300, 0.0;
  EXPECT_FALSE(estimator.observe(view, q));
  q << 0.0, 0.0;
  EXPECT_FALSE(estimator.observe(view, q));  // and back
  EXPECT_EQ(estimator.pairs(), 0u);
  for (const Eigen::Vector2d& step : {Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(0.0, 0.1)}) {
    q += step;
    EXPECT_TRUE(estimator.observe(view, q));
  }
  const auto J = estimator.jacobian();
  ASSERT_TRUE(J.has_value());
  EXPECT_TRUE(J->allFinite());
  EXPECT_LT(J->cwiseAbs().maxCoeff(), 1e-6);  // a still view: s = 0 to float rounding
}

// fuzz_motor_pattern: 2π t / T overflowed to Inf for a huge t or a tiny T, and sin(Inf) made
// the sinusoidal target NaN.
TEST(FuzzRegression, PeriodicPatternAtAHugePhase) {
  sm::PeriodicPattern::Params p;
  p.shape = sm::PeriodicPattern::Shape::sinusoidal;
  p.period = 1e-300;
  p.amplitude = 0.5;
  p.head_home = sm::test::vec({0.0});
  p.arm_home = sm::test::vec({0.0, 0.2});
  sm::PeriodicPattern pattern(p);
  const sm::VisuomotorMemory memory;
  for (const double t : {1e10, 3.0e300}) {
    const sm::PostureTargets& targets = pattern.targets(t, memory);
    EXPECT_TRUE(targets.arm.allFinite()) << t;
    EXPECT_LE(targets.arm.cwiseAbs().maxCoeff(), 1.0) << t;
  }
}
