#include <sensorimotor/body.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

using sensorimotor::test::vec;

// A 320×240 view of a large textured plane, sliding by J q (sub-pixel, by warpAffine): the
// closed form the estimator must recover.
struct SlidingView {
  cv::Mat plane;
  Eigen::MatrixXd J;
  SlidingView(const Eigen::MatrixXd& jacobian, std::uint64_t seed) : J(jacobian) {
    cv::cvtColor(tb::textured_background({900, 800}, seed), plane, cv::COLOR_BGR2GRAY);
  }
  // The content moves by J q: view(x) = plane(x + origin − J q).
  cv::Mat at(const Eigen::VectorXd& q) const {
    const Eigen::Vector2d s = J * q;
    const cv::Matx23d shift(1, 0, -(290.0 - s.x()), 0, 1, -(280.0 - s.y()));
    cv::Mat view;
    cv::warpAffine(plane, view, shift, {320, 240}, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return view;
  }
};

Eigen::VectorXd lissajous(double t) { return vec({0.25 * std::sin(0.9 * t), 0.2 * std::sin(1.3 * t + 0.4)}); }

double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST(ViewShiftEstimator, RecoversTheJacobianOfASlidingView) {
  Eigen::MatrixXd J(2, 2);
  J << -400.0, 35.0, -20.0, 380.0;  // px/rad, not diagonal: both columns and rows are learned
  const SlidingView world(J, 4);
  sm::ViewShiftEstimator est(2);
  int kept = 0;
  for (int i = 0; i <= 60; ++i) {
    const Eigen::VectorXd q = lissajous(0.1 * i);
    const bool pair = est.observe(world.at(q), q);
    kept += pair;
    if (pair) {
      // Each kept pair measures the closed-form shift J Δq within a small fraction of a pixel.
      const Eigen::Vector2d want = J * (q - lissajous(0.1 * (i - 1)));
      EXPECT_NEAR(est.last_shift().x, want.x(), 0.3) << i;
      EXPECT_NEAR(est.last_shift().y, want.y(), 0.3) << i;
    }
  }
  EXPECT_EQ(est.pairs(), static_cast<std::size_t>(kept));
  EXPECT_GT(kept, 40);
  const auto got = est.jacobian();
  ASSERT_TRUE(got.has_value());
  EXPECT_LT(max_abs_diff(*got, J), 0.01 * 400.0) << *got;
}

// The arm moving in view makes a phase-correlation peak of its own; choosing among the peaks
// by the share of the view they explain keeps the background's shift. With only the highest
// peak (peaks = 1, what cv::phaseCorrelate returns) the same run is several times worse.
TEST(ViewShiftEstimator, IgnoresTheArmMovingAcrossTheView) {
  const auto run = [](int peaks) {
    tb::DeterministicClock clock;
    tb::ArmWorld world(clock, tb::ArmWorld::Params{});
    sm::ViewShiftEstimator::Params p;
    p.peaks = peaks;
    sm::ViewShiftEstimator est(tb::ArmWorld::kHeadJoints, p);
    for (int i = 1; i <= 90; ++i) {
      const double t = i / 10.0;
      world.head().command_velocities(vec({0.5 * std::cos(t), 0.5 * std::sin(1.3 * t)}));
      world.arm().command_velocities(vec({std::sin(2.1 * t), std::cos(1.7 * t), std::sin(3.1 * t)}));
      clock.sleep_until(t);
      cv::Mat gray;
      cv::cvtColor(world.camera().grab()->image, gray, cv::COLOR_BGR2GRAY);
      est.observe(gray, world.head().positions());
    }
    Eigen::MatrixXd truth(2, 2);  // ArmWorld: the view centre is (520 + 400 pan, 360 − 400 tilt)
    truth << -400.0, 0.0, 0.0, 400.0;
    return max_abs_diff(est.jacobian().value(), truth);
  };
  const double voted = run(4), highest = run(1);
  EXPECT_LT(voted, 4.0);  // 1 % of 400 px/rad
  EXPECT_GT(highest, 3.0 * voted);
}

TEST(ViewShiftEstimator, AnswersOnlyOnceEveryHeadDirectionMoved) {
  const SlidingView world(Eigen::MatrixXd::Identity(2, 2) * 300.0, 5);
  sm::ViewShiftEstimator::Params p;
  p.min_pairs = 5;
  sm::ViewShiftEstimator pan_only(2, p);
  for (int i = 0; i <= 30; ++i) {
    const Eigen::VectorXd q = vec({0.2 * std::sin(0.2 * i), 0.0});
    pan_only.observe(world.at(q), q);
  }
  EXPECT_GE(pan_only.pairs(), 5u);
  EXPECT_FALSE(pan_only.jacobian().has_value());  // tilt never moved: Σ Δq Δqᵀ is singular

  sm::ViewShiftEstimator still(2, p);
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(still.observe(world.at(vec({0.1, 0.1})), vec({0.1, 0.1})));
  EXPECT_EQ(still.pairs(), 0u);  // |Δq_h| < min_step: no pair

  sm::ViewShiftEstimator few(2, p);
  for (int i = 0; i <= 3; ++i) {
    const Eigen::VectorXd q = lissajous(0.3 * i);
    few.observe(world.at(q), q);
  }
  EXPECT_EQ(few.pairs(), 3u);
  EXPECT_FALSE(few.jacobian().has_value());  // fewer than min_pairs
}

TEST(ViewShiftEstimator, ForgetFrameBreaksThePairAndResetForgetsAll) {
  const SlidingView world(Eigen::MatrixXd::Identity(2, 2) * 300.0, 6);
  sm::ViewShiftEstimator est(2);
  const Eigen::VectorXd a = vec({0.0, 0.0}), b = vec({0.05, -0.03});
  EXPECT_FALSE(est.observe(world.at(a), a));  // opens a pair
  EXPECT_TRUE(est.observe(world.at(b), b));
  est.forget_frame();
  EXPECT_FALSE(est.observe(world.at(a), a));  // opens again
  EXPECT_EQ(est.pairs(), 1u);
  // A different frame size is allowed after forget_frame() (no pair spans it).
  est.forget_frame();
  EXPECT_FALSE(est.observe(cv::Mat(100, 120, CV_8UC1, cv::Scalar(9)), a));
  est.reset();
  EXPECT_EQ(est.pairs(), 0u);
  EXPECT_FALSE(est.observe(world.at(b), b));
}

TEST(ViewShiftEstimator, BlankViewsKeepNoPair) {
  sm::ViewShiftEstimator est(2);
  cv::Mat blank(240, 320, CV_8UC1, cv::Scalar(100)), dark(240, 320, CV_8UC1, cv::Scalar(10));
  est.observe(blank, vec({0.0, 0.0}));
  EXPECT_FALSE(est.observe(dark, vec({0.1, 0.0})));  // nothing agrees within the tolerance
  EXPECT_EQ(est.pairs(), 0u);
}

TEST(ViewShiftEstimator, BadInputThrows) {
  constexpr const char* v = "ViewShiftEstimator::Params::validate";
  const auto with = [](auto edit) {
    sm::ViewShiftEstimator::Params p;
    edit(p);
    return p;
  };
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(0), "ViewShiftEstimator", "head_joints");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.downscale = 0; })), v, "downscale");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.min_step = 0.0; })), v, "min_step");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.peaks = 0; })), v, "peaks");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.match_tolerance = -1.0; })), v, "match_tolerance");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.min_agreement = 1.5; })), v, "min_agreement");
  SM_EXPECT_INVALID(sm::ViewShiftEstimator(2, with([](auto& p) { p.min_pairs = 0; })), v, "min_pairs");

  constexpr const char* f = "ViewShiftEstimator::observe";
  sm::ViewShiftEstimator est(2);
  const cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(0));
  SM_EXPECT_INVALID(est.observe(cv::Mat(), vec({0, 0})), f, "gray", "non-empty");
  SM_EXPECT_INVALID(est.observe(cv::Mat(240, 320, CV_8UC3), vec({0, 0})), f, "gray", "CV_8UC1");
  SM_EXPECT_INVALID(est.observe(cv::Mat(6, 320, CV_8UC1), vec({0, 0})), f, "gray", "8x8");
  SM_EXPECT_INVALID(est.observe(gray, vec({0, 0, 0})), f, "q_h");
  SM_EXPECT_INVALID(est.observe(gray, vec({0, std::numeric_limits<double>::quiet_NaN()})), f, "q_h", "finite");
  est.observe(gray, vec({0, 0}));
  SM_EXPECT_INVALID(est.observe(cv::Mat(120, 160, CV_8UC1), vec({0, 0})), f, "gray", "320x240");
}

// A copy keeps its own previous frame: feeding the copy does not change what the original
// measures next (with shared buffers the original would correlate against the copy's frame).
TEST(ViewShiftEstimator, CopiesAreIndependent) {
  Eigen::MatrixXd J(2, 2);
  J << -400.0, 0.0, 0.0, 400.0;
  const SlidingView world(J, 9);
  sm::ViewShiftEstimator original(2);
  const Eigen::VectorXd q0 = vec({0.0, 0.0}), q1 = vec({0.03, -0.02}), q_copy = vec({-0.05, 0.04});
  original.observe(world.at(q0), q0);
  sm::ViewShiftEstimator copy = original;
  ASSERT_TRUE(copy.observe(world.at(q_copy), q_copy));
  sm::ViewShiftEstimator assigned(2);
  assigned = copy;
  ASSERT_TRUE(original.observe(world.at(q1), q1));
  const Eigen::Vector2d want = J * (q1 - q0);  // from the original's own previous frame
  EXPECT_NEAR(original.last_shift().x, want.x(), 0.3);
  EXPECT_NEAR(original.last_shift().y, want.y(), 0.3);
  EXPECT_EQ(original.pairs(), 1U);
  EXPECT_EQ(copy.pairs(), 1U);
  ASSERT_TRUE(assigned.observe(world.at(q1), q1));  // from the copy's previous frame, q_copy
  const Eigen::Vector2d want_assigned = J * (q1 - q_copy);
  EXPECT_NEAR(assigned.last_shift().x, want_assigned.x(), 0.3);
  EXPECT_NEAR(assigned.last_shift().y, want_assigned.y(), 0.3);
}

// Consecutive pairs share a frame, whose windowed spectrum is kept from the pair before: a
// stream (with pairs skipped for a too small step, and a downscale) measures every pair as an
// estimator that sees only that pair does.
TEST(ViewShiftEstimator, AStreamMeasuresEachPairAsAFreshEstimatorDoes) {
  Eigen::MatrixXd J(2, 2);
  J << -400.0, 35.0, -20.0, 380.0;
  const SlidingView world(J, 9);
  for (const int downscale : {1, 2}) {
    sm::ViewShiftEstimator::Params p;
    p.downscale = downscale;
    sm::ViewShiftEstimator stream(2, p);
    Eigen::VectorXd q_prev;
    cv::Mat prev;
    int compared = 0;
    for (int i = 0; i <= 30; ++i) {
      // Every fifth step is too small to keep (|Δq| < min_step): the next pair must not use
      // a spectrum of a frame it did not transform.
      const Eigen::VectorXd q = i % 5 == 3 && i > 0 ? Eigen::VectorXd(q_prev + vec({0.001, 0.0})) : lissajous(0.1 * i);
      const cv::Mat view = world.at(q);
      const bool kept = stream.observe(view, q);
      if (i > 0) {
        sm::ViewShiftEstimator fresh(2, p);
        fresh.observe(prev, q_prev);
        ASSERT_EQ(fresh.observe(view, q), kept) << i;
        if (kept) {
          EXPECT_EQ(stream.last_shift(), fresh.last_shift()) << i;
          EXPECT_EQ(stream.last_agreement(), fresh.last_agreement()) << i;
          ++compared;
        }
      }
      prev = view;
      q_prev = q;
    }
    EXPECT_GE(compared, 20) << downscale;
  }
}

// A frame size cv::dft transforms slowly is zero-padded to getOptimalDFTSize: 317 × 233 px
// (prime and 233 = prime) still recovers the closed-form shift J Δq.
TEST(ViewShiftEstimator, PadsFramesToFastTransformSizes) {
  Eigen::MatrixXd J(2, 2);
  J << -400.0, 35.0, -20.0, 380.0;
  const SlidingView world(J, 5);
  sm::ViewShiftEstimator est(2);
  int kept = 0;
  for (int i = 0; i <= 25; ++i) {
    const Eigen::VectorXd q = lissajous(0.1 * i);
    const cv::Mat view = world.at(q)(cv::Rect(2, 3, 317, 233)).clone();
    if (est.observe(view, q)) {
      const Eigen::Vector2d want = J * (q - lissajous(0.1 * (i - 1)));
      EXPECT_NEAR(est.last_shift().x, want.x(), 0.3) << i;
      EXPECT_NEAR(est.last_shift().y, want.y(), 0.3) << i;
      ++kept;
    }
  }
  EXPECT_GT(kept, 20);
}

// The candidate peaks come from the surface's largest values: kept in a sorted list for up
// to 11 peaks (256 candidates), by a partial sort beyond. Either way, on a view with one
// translation every pair measures the closed-form shift J Δq.
TEST(ViewShiftEstimator, FewAndManyCandidatePeaksMeasureTheSameShift) {
  Eigen::MatrixXd J(2, 2);
  J << -400.0, 35.0, -20.0, 380.0;
  const SlidingView world(J, 6);
  for (const int peaks : {1, 4, 11, 12, 40}) {
    sm::ViewShiftEstimator::Params p;
    p.peaks = peaks;
    sm::ViewShiftEstimator est(2, p);
    int kept = 0;
    for (int i = 0; i <= 12; ++i) {
      const Eigen::VectorXd q = lissajous(0.1 * i);
      if (est.observe(world.at(q), q)) {
        const Eigen::Vector2d want = J * (q - lissajous(0.1 * (i - 1)));
        EXPECT_NEAR(est.last_shift().x, want.x(), 0.3) << peaks << " " << i;
        EXPECT_NEAR(est.last_shift().y, want.y(), 0.3) << peaks << " " << i;
        ++kept;
      }
    }
    EXPECT_GE(kept, 10) << peaks;
  }
}
