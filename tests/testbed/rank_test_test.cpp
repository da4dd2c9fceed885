// mann_whitney_less: the exact one-sided rank-sum test of the paper examples, against brute
// force over every split of the pooled values and against hand-counted cases.
#include <sensorimotor/testbed/rank_test.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

namespace tb = sensorimotor::testbed;

namespace {

// P(U_x' <= U_x) over every way of calling n of the pooled values "x", with U counted
// pairwise (a smaller x scores 1, a tie 1/2): no ranks, no dynamic programme.
double brute_force(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> pooled(x);
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::size_t n = x.size(), N = pooled.size();
  const auto u = [&](const std::vector<bool>& in_x) {
    double score = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t j = 0; j < N; ++j) {
        if (!in_x[i] || in_x[j]) continue;
        score += pooled[i] > pooled[j] ? 1.0 : pooled[i] == pooled[j] ? 0.5 : 0.0;  // x above y
      }
    }
    return score;
  };
  std::vector<bool> mine(N, false);
  std::fill(mine.begin(), mine.begin() + static_cast<long>(n), true);
  const double observed = u(mine);
  std::vector<bool> pick(N, false);
  std::fill(pick.end() - static_cast<long>(n), pick.end(), true);
  double below = 0.0, total = 0.0;
  do {
    total += 1.0;
    below += u(pick) <= observed + 1e-9 ? 1.0 : 0.0;
  } while (std::next_permutation(pick.begin(), pick.end()));
  return below / total;
}

}  // namespace

TEST(MannWhitney, HandCountedCases) {
  // Every x below every y: 1 of the C(6, 3) = 20 splits is as extreme.
  EXPECT_DOUBLE_EQ(tb::mann_whitney_less({1, 2, 3}, {4, 5, 6}), 1.0 / 20.0);
  // Every x above every y: every split is at most as extreme.
  EXPECT_DOUBLE_EQ(tb::mann_whitney_less({4, 5, 6}, {1, 2, 3}), 1.0);
  // All tied: one rank sum, p = 1.
  EXPECT_DOUBLE_EQ(tb::mann_whitney_less({7, 7}, {7, 7, 7}), 1.0);
  // x = {1}, y = {2, 3}: x is the smallest in 1 of 3 splits.
  EXPECT_DOUBLE_EQ(tb::mann_whitney_less({1}, {2, 3}), 1.0 / 3.0);
}

TEST(MannWhitney, EqualsBruteForceWithAndWithoutTies) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 1 + rng() % 6, m = 1 + rng() % 7;
    std::uniform_int_distribution<int> level(0, trial % 2 == 0 ? 4 : 1000);  // many ties, or few
    std::vector<double> x(n), y(m);
    for (double& v : x) v = level(rng);
    for (double& v : y) v = level(rng) + (trial % 3 == 0 ? 1.5 : 0.0);
    EXPECT_NEAR(tb::mann_whitney_less(x, y), brute_force(x, y), 1e-12) << "trial " << trial;
  }
}

TEST(MannWhitney, TwentyAgainstTwentySeparatedIsTiny) {
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i) {
    x.push_back(i);
    y.push_back(100 + i);
  }
  // 1 / C(40, 20).
  EXPECT_NEAR(tb::mann_whitney_less(x, y), 1.0 / 137846528820.0, 1e-22);
  // A censored tail (values equal to the duration) still gives a probability.
  y.assign(20, 400.0);
  const double p = tb::mann_whitney_less(x, y);
  EXPECT_NEAR(p, 1.0 / 137846528820.0, 1e-22);
}

TEST(MannWhitney, BadInput) {
  EXPECT_THROW((void)tb::mann_whitney_less({}, {1.0}), std::invalid_argument);
  EXPECT_THROW((void)tb::mann_whitney_less({1.0}, {}), std::invalid_argument);
  EXPECT_THROW((void)tb::mann_whitney_less({1.0, std::nan("")}, {2.0}), std::invalid_argument);
  EXPECT_THROW((void)tb::mann_whitney_less(std::vector<double>(300, 1.0), std::vector<double>(201, 2.0)), std::invalid_argument);
}
