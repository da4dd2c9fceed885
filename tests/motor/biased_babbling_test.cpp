#include "allocation_counter.hpp"

#include <sensorimotor/motor.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace sm = sensorimotor;

namespace {

sm::BiasedBabbling::Params params(double rate, std::uint64_t seed = 1) {
  sm::BiasedBabbling::Params p;
  p.head_home = Eigen::Vector2d(0.0, 0.2);
  p.arm_home = Eigen::Vector3d(-0.1, 0.0, 0.3);
  p.attraction_rate = rate;
  p.seed = seed;
  return p;
}

struct Moments {
  Eigen::VectorXd mean, sd;
};

Moments moments(const std::vector<Eigen::VectorXd>& xs) {
  const Eigen::Index n = xs.front().size();
  Moments m{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  for (const auto& x : xs) m.mean += x;
  m.mean /= static_cast<double>(xs.size());
  for (const auto& x : xs) m.sd += (x - m.mean).cwiseAbs2();
  m.sd = (m.sd / static_cast<double>(xs.size() - 1)).cwiseSqrt();
  return m;
}

// Standard normal cdf.
double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace

TEST(BiasedBabbling, DefaultsAreThePapers) {
  const sm::BiasedBabbling::Params p;
  EXPECT_EQ(p.head_sigma, 0.3);
  EXPECT_EQ(p.arm_sigma_global, 0.3);
  EXPECT_EQ(p.arm_sigma_local, 0.1);
  EXPECT_EQ(p.command_interval_s, 0.1);
  EXPECT_EQ(p.attraction_rate, 0.25);
}

TEST(BiasedBabbling, GlobalModeStatistics) {
  // 10 000 draws of S_g: per joint mean = home, σ = 0.3 (clamping at |n| = 1 is > 3σ away:
  // its effect on mean and σ is < 1e-3).
  sm::BiasedBabbling b(params(0.0, 5));
  std::vector<Eigen::VectorXd> heads, arms;
  for (int i = 0; i < 10000; ++i) {
    const sm::BabblingTarget t = b.next();
    EXPECT_EQ(t.mode, sm::BabblingMode::global);
    EXPECT_LE(t.head.cwiseAbs().maxCoeff(), 1.0);
    EXPECT_LE(t.arm.cwiseAbs().maxCoeff(), 1.0);
    heads.push_back(t.head);
    arms.push_back(t.arm);
  }
  const Moments h = moments(heads), a = moments(arms);
  // Standard errors: mean 0.3 / 100 = 0.003, σ 0.3 / sqrt(2e4) = 0.0021; tolerances ≈ 4 SE.
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(h.mean[i], params(0).head_home[i], 0.012);
    EXPECT_NEAR(h.sd[i], 0.3, 0.009);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.mean[i], params(0).arm_home[i], 0.012);
    EXPECT_NEAR(a.sd[i], 0.3, 0.009);
  }
  // Gaussian shape: P(|z| > 2σ) = 4.55 %.
  int tails = 0;
  for (const auto& x : arms) tails += std::abs(x[1] - 0.0) > 0.6;
  EXPECT_NEAR(tails / 10000.0, 2 * (1 - phi(2.0)), 0.008);
}

TEST(BiasedBabbling, LocalModeFrequencyAndStatistics) {
  // Attraction 0.5 with a memory that always recalls: S_l half of the time, its arm around
  // the recalled posture with σ = 0.1, its head still around home with σ = 0.3; the recall
  // sees the head target that is returned.
  const Eigen::Vector3d remembered(0.5, -0.4, 0.1);
  sm::BiasedBabbling b(params(0.5, 9));
  Eigen::VectorXd seen;
  const sm::BiasedBabbling::Recall recall = [&](const Eigen::VectorXd& head, Eigen::VectorXd& arm) {
    seen = head;
    arm = remembered;
    return true;
  };
  std::vector<Eigen::VectorXd> local_arms, global_arms, heads;
  for (int i = 0; i < 10000; ++i) {
    seen.resize(0);
    const sm::BabblingTarget t = b.next(recall);
    heads.push_back(t.head);
    if (t.mode == sm::BabblingMode::local) {
      EXPECT_EQ(seen, t.head);
      local_arms.push_back(t.arm);
    } else {
      EXPECT_EQ(seen.size(), 0);  // no recall asked for in global mode
      global_arms.push_back(t.arm);
    }
  }
  EXPECT_NEAR(local_arms.size() / 10000.0, 0.5, 0.02);  // SE 0.005
  const Moments l = moments(local_arms), g = moments(global_arms), h = moments(heads);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(l.mean[i], remembered[i], 0.006);
    EXPECT_NEAR(l.sd[i], 0.1, 0.005);
    EXPECT_NEAR(g.mean[i], params(0).arm_home[i], 0.017);
    EXPECT_NEAR(g.sd[i], 0.3, 0.013);
  }
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(h.sd[i], 0.3, 0.009);
}

TEST(BiasedBabbling, AttractionRateExtremesAndEmptyRecall) {
  const auto recall = [](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm.setZero();
    return true;
  };
  const auto nothing = [](const Eigen::VectorXd&, Eigen::VectorXd&) { return false; };
  sm::BiasedBabbling always(params(1.0)), never(params(0.0)), empty(params(1.0)), no_memory(params(1.0));
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(always.next(recall).mode, sm::BabblingMode::local);
    EXPECT_EQ(never.next(recall).mode, sm::BabblingMode::global);
    EXPECT_EQ(empty.next(nothing).mode, sm::BabblingMode::global);  // nothing remembered: global
    EXPECT_EQ(no_memory.next().mode, sm::BabblingMode::global);
  }
  sm::BiasedBabbling null_function(params(1.0));
  EXPECT_EQ(null_function.next(sm::BiasedBabbling::Recall{}).mode, sm::BabblingMode::global);
}

TEST(BiasedBabbling, ClampingAtTheJointRange) {
  // Home at ±0.8, σ = 0.3: the target sits exactly at the limit with probability
  // P(z > a) = 1 − Φ(a), a = (1 − 0.8) / 0.3, and the clamped mean has a closed form (below).
  sm::BiasedBabbling::Params p = params(0.0, 3);
  p.arm_home = Eigen::Vector3d(0.8, -0.8, 0.0);
  sm::BiasedBabbling b(p);
  int at_top = 0, at_bottom = 0;
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const sm::BabblingTarget t = b.next();
    at_top += t.arm[0] == 1.0;
    at_bottom += t.arm[1] == -1.0;
    sum += t.arm[0];
    EXPECT_GE(t.arm[0], -1.0);
    EXPECT_LE(t.arm[0], 1.0);
  }
  const double a = (1.0 - 0.8) / 0.3;
  const double density = std::exp(-0.5 * a * a) / std::sqrt(2 * M_PI);
  EXPECT_NEAR(at_top / 10000.0, 1 - phi(a), 0.015);     // 0.2525, SE 0.0043
  EXPECT_NEAR(at_bottom / 10000.0, 1 - phi(a), 0.015);
  // E[min(X, 1)] for X ~ N(μ, σ) (lower clamp at −1 is 6σ away): μ − σ (φ(a) − a (1 − Φ(a))).
  EXPECT_NEAR(sum / 10000.0, 0.8 - 0.3 * (density - a * (1 - phi(a))), 0.008);
}

TEST(BiasedBabbling, InactiveJointsStayHome) {
  sm::BiasedBabbling::Params p = params(1.0, 4);
  p.head_active = {false, false};
  p.arm_active = {true, false, false};  // Exp. 1: a single shoulder joint
  sm::BiasedBabbling b(p);
  const auto recall = [](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm = Eigen::Vector3d(0.9, 0.9, 0.9);
    return true;
  };
  int moved = 0;
  for (int i = 0; i < 200; ++i) {
    const sm::BabblingTarget t = i % 2 ? b.next() : b.next(recall);
    EXPECT_EQ(t.head, p.head_home);
    EXPECT_EQ(t.arm[1], p.arm_home[1]);
    EXPECT_EQ(t.arm[2], p.arm_home[2]);
    moved += t.arm[0] != p.arm_home[0];
  }
  EXPECT_EQ(moved, 200);
}

TEST(BiasedBabbling, SameSeedSameSequence) {
  const auto recall = [](const Eigen::VectorXd& h, Eigen::VectorXd& arm) {
    arm = Eigen::Vector3d(h[0], -h[1], 0.5);
    return true;
  };
  sm::BiasedBabbling a(params(0.5, 77)), b(params(0.5, 77)), c(params(0.5, 78)), d(params(0.0, 77));
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const sm::BabblingTarget ta = a.next(recall), tb = b.next(recall), tc = c.next(recall), td = d.next(recall);
    ASSERT_EQ(ta.head, tb.head);
    ASSERT_EQ(ta.arm, tb.arm);
    ASSERT_EQ(ta.mode, tb.mode);
    differ += ta.head != tc.head;
    EXPECT_EQ(ta.head, td.head);  // the head stream does not depend on the attraction rate
  }
  EXPECT_EQ(differ, 1000);
}

TEST(BiasedBabbling, NewTargetEveryCommandInterval) {
  sm::BiasedBabbling timed(params(0.0, 12)), reference(params(0.0, 12));
  sm::BabblingTarget expected = reference.next();
  int draws = 1;
  Eigen::VectorXd previous;
  // A 20 ms loop for 3 s: a redraw at t = 0, 0.1, 0.2, ... (every fifth tick).
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.02 * k;
    const sm::BabblingTarget& got = timed.target_at(t);
    if (k > 0 && k % 5 == 0) {
      expected = reference.next();
      ++draws;
    }
    ASSERT_EQ(got.head, expected.head) << "t " << t;
    ASSERT_EQ(got.arm, expected.arm);
  }
  EXPECT_EQ(draws, 31);
  EXPECT_EQ(timed.current().head, expected.head);
}

TEST(BiasedBabbling, BadInputThrows) {
  const char* f = "BiasedBabbling::Params::validate";
  using P = sm::BiasedBabbling::Params;
  SM_EXPECT_INVALID(sm::BiasedBabbling(P{}), f, "head_home size");
  P p = params(0.0);
  p.arm_home.resize(0);
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "arm_home size");
  p = params(0.0);
  p.head_home[1] = 1.5;
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "head_home[1]", "[-1, 1]");
  p = params(0.0);
  p.arm_home[0] = std::nan("");
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "arm_home[0]");
  p = params(0.0);
  p.head_sigma = -0.1;
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "head_sigma");
  p = params(0.0);
  p.arm_sigma_global = INFINITY;
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "arm_sigma_global");
  p = params(0.0);
  p.arm_sigma_local = std::nan("");
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "arm_sigma_local");
  SM_EXPECT_INVALID(sm::BiasedBabbling(params(1.01)), f, "attraction_rate");
  SM_EXPECT_INVALID(sm::BiasedBabbling(params(-0.5)), f, "attraction_rate");
  p = params(0.0);
  p.command_interval_s = 0.0;
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "command_interval_s");
  p = params(0.0);
  p.head_active = {true};
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "head_active", "must be empty or have 2 elements", "got 1 elements");
  p = params(0.0);
  p.arm_active = {true, true, true, true};
  SM_EXPECT_INVALID(sm::BiasedBabbling{p}, f, "arm_active");

  sm::BiasedBabbling b(params(1.0));
  const auto wrong_size = [](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm = Eigen::Vector2d::Zero();
    return true;
  };
  const auto not_finite = [](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm = Eigen::Vector3d(0, NAN, 0);
    return true;
  };
  const sm::BabblingTarget before = b.current();
  SM_EXPECT_INVALID(b.next(wrong_size), "BiasedBabbling::next", "recall result", "must have 3 elements");
  SM_EXPECT_INVALID(b.next(not_finite), "BiasedBabbling::next", "recall result", "finite");
  EXPECT_EQ(b.current().head, before.head);  // a rejected recall leaves the target alone
  EXPECT_EQ(b.current().arm, before.arm);
  SM_EXPECT_INVALID(b.target_at(std::nan("")), "BiasedBabbling::target_at", "time_s", "finite");
  b.target_at(1.0);
  SM_EXPECT_INVALID(b.target_at(0.5), "BiasedBabbling::target_at", "time_s", "previous time");
  SM_EXPECT_INVALID(b.target_at(INFINITY, wrong_size), "BiasedBabbling::target_at", "time_s");
}

// A draw, with or without a recall, allocates nothing: the recall writes into the generator's
// own vector, and the target is returned by reference.
TEST(BiasedBabbling, DrawsAllocateNothing) {
  sm::BiasedBabbling b(params(0.5, 31));
  const Eigen::Vector3d remembered(0.2, -0.1, 0.4);
  const sm::BiasedBabbling::Recall recall = [&remembered](const Eigen::VectorXd&, Eigen::VectorXd& arm) {
    arm = remembered;
    return true;
  };
  (void)b.next(recall);
  const std::size_t before = sm::test::allocation_count();
  int local = 0;
  for (int i = 0; i < 200; ++i) {
    local += b.next(recall).mode == sm::BabblingMode::local;
    (void)b.next();
    (void)b.target_at(0.1 * i, recall);
  }
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_GT(local, 50);
}
