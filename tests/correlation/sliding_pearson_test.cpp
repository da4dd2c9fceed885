#include <sensorimotor/correlation.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <vector>

namespace sm = sensorimotor;

namespace {

// Reference: eq. (12)-(14) evaluated literally by two passes over the window in long double.
// Empty when the window is not full or either signal is constant.
std::optional<double> naive_pearson(const std::deque<double>& a, const std::deque<double>& b) {
  const std::size_t n = a.size();
  long double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  long double sab = 0, saa = 0, sbb = 0;
  bool a_constant = true, b_constant = true;
  for (std::size_t i = 0; i < n; ++i) {
    const long double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
    a_constant = a_constant && a[i] == a[0];
    b_constant = b_constant && b[i] == b[0];
  }
  if (a_constant || b_constant) return std::nullopt;
  return static_cast<double>(sab / std::sqrt(saa * sbb));
}

// Feeds (a, b) to SlidingPearson and to the naive loop, checking every sample; returns the
// largest absolute difference seen.
struct Comparison {
  sm::SlidingPearson pearson;
  std::deque<double> wa, wb;
  double worst = 0.0;
  std::size_t compared = 0, mismatched_presence = 0;

  explicit Comparison(std::size_t window) : pearson(sm::SlidingPearson::Params{window, 0.0}) {}

  void push(double a, double b) {
    pearson.push(a, b);
    wa.push_back(a);
    wb.push_back(b);
    if (wa.size() > pearson.window()) {
      wa.pop_front();
      wb.pop_front();
    }
    const std::optional<double> got = pearson.value();
    if (wa.size() < pearson.window()) {
      if (got.has_value()) ++mismatched_presence;
      return;
    }
    const std::optional<double> want = naive_pearson(wa, wb);
    if (got.has_value() != want.has_value()) {
      ++mismatched_presence;
      return;
    }
    if (got) {
      EXPECT_FALSE(std::isnan(*got));
      EXPECT_LE(std::abs(*got), 1.0);
      worst = std::max(worst, std::abs(*got - *want));
      ++compared;
    }
  }
};

}  // namespace

TEST(SlidingPearson, DefaultsAreTableII) {
  const sm::SlidingPearson::Params p;
  EXPECT_EQ(p.window, 10u);  // N_c = 10
  EXPECT_EQ(p.min_variance, 0.0);
  sm::SlidingPearson s;
  EXPECT_EQ(s.window(), 10u);
  EXPECT_EQ(s.size(), 0u);
  EXPECT_FALSE(s.full());
}

TEST(SlidingPearson, EmptyUntilFullThenKnownValues) {
  sm::SlidingPearson s(sm::SlidingPearson::Params{4, 0.0});
  const double a[] = {1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 3; ++i) {
    s.push(a[i], 2 * a[i] + 7);
    EXPECT_FALSE(s.value().has_value());
    EXPECT_EQ(s.size(), static_cast<std::size_t>(i + 1));
  }
  s.push(a[3], 2 * a[3] + 7);
  ASSERT_TRUE(s.full());
  ASSERT_TRUE(s.value().has_value());
  EXPECT_NEAR(*s.value(), 1.0, 1e-15);  // b an increasing affine function of a
  // b = -a over the window: C = -1.
  for (int i = 0; i < 4; ++i) s.push(a[i], -a[i]);
  EXPECT_NEAR(*s.value(), -1.0, 1e-15);
  // Hand value: a = (1, 2, 3, 4), b = (1, 3, 2, 5): a' = (-1.5, -.5, .5, 1.5), b' = (-1.75, .25, -.75, 2.25)
  // Σa'b' = 2.625 + -.125 + -.375 + 3.375 = 5.5, Σa'² = 5, Σb'² = 8.75 → C = 5.5 / sqrt(43.75).
  const double b[] = {1, 3, 2, 5};
  for (int i = 0; i < 4; ++i) s.push(a[i], b[i]);
  EXPECT_NEAR(*s.value(), 5.5 / std::sqrt(43.75), 1e-15);
  EXPECT_EQ(s.size(), 4u);
}

TEST(SlidingPearson, MatchesNaiveLoopOnRandomData) {
  for (const std::size_t window : {2u, 3u, 10u, 37u, 256u}) {
    Comparison cmp(window);
    std::mt19937_64 rng(window);
    std::normal_distribution<double> noise(0.0, 1.0);
    double walk = 0.0;
    for (int i = 0; i < 20000; ++i) {
      walk += noise(rng);
      const double a = noise(rng) * 3.0 + 0.1 * walk;
      const double b = 0.5 * a + noise(rng);
      cmp.push(a, b);
    }
    EXPECT_EQ(cmp.mismatched_presence, 0u) << "window " << window;
    EXPECT_GT(cmp.compared, 19000u);
    EXPECT_LT(cmp.worst, 1e-12) << "window " << window;
  }
}

// 000's signals are speeds with an offset far above their fluctuation in the worst case: a
// plain running Σx, Σx² scheme loses every digit there. Millions of pushes, checked each time.
TEST(SlidingPearson, NoDriftOnLargeOffsetOverMillionsOfPushes) {
  for (const double sigma : {1.0, 1e-3}) {
    Comparison cmp(10);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> noise(0.0, sigma);
    const int pushes = 3'000'000;
    for (int i = 0; i < pushes; ++i) {
      const double common = noise(rng);
      cmp.push(1e6 + common + noise(rng), -2e6 + 0.7 * common + noise(rng));
    }
    EXPECT_EQ(cmp.mismatched_presence, 0u);
    EXPECT_EQ(cmp.compared, static_cast<std::size_t>(pushes - 9));
    EXPECT_LT(cmp.worst, 1e-9) << "sigma " << sigma;
  }
}

// The offset test discriminates: plain running sums of a, a², ab give errors far above 1e-9
// on the same data (so the test above would catch a drifting implementation).
TEST(SlidingPearson, PlainRunningSumsFailTheOffsetCase) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::deque<double> wa, wb;
  double sa = 0, saa = 0, sb = 0, sbb = 0, sab = 0, worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double common = noise(rng);
    const double a = 1e6 + common + noise(rng), b = -2e6 + 0.7 * common + noise(rng);
    wa.push_back(a);
    wb.push_back(b);
    sa += a, saa += a * a, sb += b, sbb += b * b, sab += a * b;
    if (wa.size() > 10) {
      const double oa = wa.front(), ob = wb.front();
      wa.pop_front();
      wb.pop_front();
      sa -= oa, saa -= oa * oa, sb -= ob, sbb -= ob * ob, sab -= oa * ob;
    }
    if (wa.size() == 10) {
      const double c = (sab - sa * sb / 10) / std::sqrt((saa - sa * sa / 10) * (sbb - sb * sb / 10));
      const std::optional<double> want = naive_pearson(wa, wb);
      if (!std::isfinite(c)) {
        worst = std::numeric_limits<double>::infinity();
      } else {
        worst = std::max(worst, std::abs(c - *want));
      }
    }
  }
  EXPECT_GT(worst, 1e-6);
}

TEST(SlidingPearson, StepsAndConstantStretches) {
  // Still stretches (exactly constant), jumps of 1e8, and values that are not exact in binary.
  Comparison cmp(10);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int block = 0; block < 400; ++block) {
    const int kind = block % 5;
    for (int i = 0; i < 25; ++i) {
      double a = 0, b = 0;
      switch (kind) {
        case 0: a = 0.1, b = noise(rng); break;                   // a still
        case 1: a = 1e8 + noise(rng), b = 0.3; break;             // b still, a far away
        case 2: a = noise(rng), b = a + 0.01 * noise(rng); break; // strongly correlated
        case 3: a = 0.0, b = 0.0; break;                          // both still
        default: a = 1e-6 * noise(rng), b = -1e6 + noise(rng); break;
      }
      cmp.push(a, b);
    }
  }
  EXPECT_EQ(cmp.mismatched_presence, 0u);
  EXPECT_GT(cmp.compared, 3000u);
  EXPECT_LT(cmp.worst, 1e-9);
}

TEST(SlidingPearson, ConstantWindowIsEmptyNeverNaN) {
  sm::SlidingPearson s;
  for (int i = 0; i < 30; ++i) s.push(3.3, i % 2);  // still blob, moving arm
  EXPECT_FALSE(s.value().has_value());
  for (int i = 0; i < 30; ++i) s.push(i % 3, 0.0);  // still arm
  EXPECT_FALSE(s.value().has_value());
  s.push(1.0, 1.0);  // one sample of motion in the window: defined again
  ASSERT_TRUE(s.value().has_value());
  EXPECT_FALSE(std::isnan(*s.value()));
}

TEST(SlidingPearson, MinVarianceGatesSmallFluctuation) {
  sm::SlidingPearson s(sm::SlidingPearson::Params{10, 0.01});
  for (int i = 0; i < 10; ++i) s.push(0.01 * (i % 2), 0.01 * (i % 2));  // var(a) = 2.5e-5 <= 0.01
  EXPECT_FALSE(s.value().has_value());
  for (int i = 0; i < 10; ++i) s.push(i % 2, i % 2);  // var = 0.25 > 0.01
  ASSERT_TRUE(s.value().has_value());
  EXPECT_NEAR(*s.value(), 1.0, 1e-15);
}

TEST(SlidingPearson, ResetForgetsEverything) {
  sm::SlidingPearson s(sm::SlidingPearson::Params{3, 0.0});
  for (int i = 0; i < 5; ++i) s.push(i, -i);
  ASSERT_TRUE(s.value().has_value());
  s.reset();
  EXPECT_EQ(s.size(), 0u);
  EXPECT_FALSE(s.full());
  EXPECT_FALSE(s.value().has_value());
  s.push(0, 0);
  s.push(1, 1);
  s.push(2, 4);
  // a = (0, 1, 2), b = (0, 1, 4): a' = (-1, 0, 1), b' = (-5/3, -2/3, 7/3) → C = 4 / sqrt(2 · 26/3).
  EXPECT_NEAR(*s.value(), 4.0 / std::sqrt(2.0 * 26.0 / 3.0), 1e-15);
}

TEST(SlidingPearson, BadInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{1, 0.0}), "SlidingPearson::Params::validate",
                    "window", "must be >= 2", "got 1");
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{0, 0.0}), "SlidingPearson::Params::validate",
                    "window");
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{10, -1.0}), "SlidingPearson::Params::validate",
                    "min_variance");
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{10, nan}), "SlidingPearson::Params::validate",
                    "min_variance");
  sm::SlidingPearson s;
  SM_EXPECT_INVALID(s.push(nan, 0.0), "SlidingPearson::push", "a must be finite");
  SM_EXPECT_INVALID(s.push(0.0, inf), "SlidingPearson::push", "b must be finite");
  EXPECT_EQ(s.size(), 0u);  // a rejected sample is not pushed
}
