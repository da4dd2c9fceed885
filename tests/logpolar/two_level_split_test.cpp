#include <sensorimotor/logpolar.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sm = sensorimotor;

namespace {

// Independent reference: every split k, both means and the squared error summed directly.
sm::TwoLevelSplit brute_force(const std::vector<double>& v) {
  const int n = static_cast<int>(v.size());
  sm::TwoLevelSplit best;
  best.error = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n - 1; ++k) {
    double inner = 0.0, outer = 0.0;
    for (int i = 0; i <= k; ++i) inner += v[static_cast<std::size_t>(i)];
    for (int i = k + 1; i < n; ++i) outer += v[static_cast<std::size_t>(i)];
    inner /= k + 1;
    outer /= n - 1 - k;
    double e = 0.0;
    for (int i = 0; i < n; ++i) {
      const double b = i <= k ? inner : outer;  // B(ξ, θ; ξ') of eq. (7)
      e += (v[static_cast<std::size_t>(i)] - b) * (v[static_cast<std::size_t>(i)] - b);
    }
    if (e < best.error) {
      best.error = e;
      best.last_inner = k;
    }
  }
  double mean = 0.0;
  for (const double x : v) mean += x / n;
  for (const double x : v) best.total += (x - mean) * (x - mean);
  return best;
}

}  // namespace

TEST(TwoLevelSplit, EqualsTheBruteForceArgminOnRandomRows) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> value(-255.0, 255.0);
  std::uniform_int_distribution<int> length(2, 130);
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<double> v(static_cast<std::size_t>(length(rng)));
    // Half the rows are a noisy step (the case that matters), half pure noise.
    const int step = std::uniform_int_distribution<int>(0, static_cast<int>(v.size()) - 1)(rng);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = value(rng) * 0.2 + (trial % 2 == 0 && static_cast<int>(i) <= step ? 150.0 : 0.0);
    const sm::TwoLevelSplit fast = sm::two_level_split(v.data(), static_cast<int>(v.size()));
    const sm::TwoLevelSplit slow = brute_force(v);
    EXPECT_EQ(fast.last_inner, slow.last_inner) << "trial " << trial << " n " << v.size();
    EXPECT_NEAR(fast.error, slow.error, 1e-7 * (1.0 + slow.total)) << "trial " << trial;
    EXPECT_NEAR(fast.total, slow.total, 1e-7 * (1.0 + slow.total)) << "trial " << trial;
    EXPECT_LE(fast.error, fast.total + 1e-9);
  }
}

TEST(TwoLevelSplit, CleanStepIsSplitAtTheStepWithZeroError) {
  const std::vector<double> v{9, 9, 9, 9, 9, 2, 2, 2};
  const sm::TwoLevelSplit s = sm::two_level_split(v.data(), 8);
  EXPECT_EQ(s.last_inner, 4);
  EXPECT_NEAR(s.error, 0.0, 1e-12);
  EXPECT_NEAR(s.total, 5 * 3 * 49.0 / 8, 1e-9);  // Σ (v − mean)² of a 5:3 step of height 7
  // A constant row: every split is exact; the first one is returned.
  const std::vector<double> flat(6, 3.0);
  EXPECT_EQ(sm::two_level_split(flat.data(), 6).last_inner, 0);
  EXPECT_EQ(sm::two_level_split(flat.data(), 6).error, 0.0);
}

TEST(TwoLevelSplit, BadInputThrows) {
  const std::vector<double> v{1.0, std::numeric_limits<double>::quiet_NaN(), 2.0};
  SM_EXPECT_INVALID((void)sm::two_level_split(v.data(), 3), "two_level_split", "values[1]", "finite");
  SM_EXPECT_INVALID((void)sm::two_level_split(v.data(), 1), "two_level_split", "n", ">= 2");
  SM_EXPECT_INVALID((void)sm::two_level_split(nullptr, 4), "two_level_split", "values");
}
