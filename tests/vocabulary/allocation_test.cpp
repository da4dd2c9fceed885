// classify(), nearest(), dual() and sign_class() — the per-frame calls of mapping and
// navigation — allocate nothing. Counted by the heap-allocation counter
// (support/allocation_counter.cpp).
#include "allocation_counter.hpp"

#include <sensorimotor/vocabulary.hpp>

#include <gtest/gtest.h>

#include <random>

namespace sm = sensorimotor;
using sensorimotor::vocabulary::MotorVocabulary;

TEST(VocabularyAllocation, ClassifyNearestAndDualAllocateNothing) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.1);
  Eigen::MatrixXd s(300, 2);
  for (int i = 0; i < 300; ++i) s.row(i) << (i % 3 == 0 ? 1.0 : i % 3 == 1 ? -1.0 : 0.0) + g(rng), (i % 2 ? 3.0 : -3.0) + g(rng);
  const MotorVocabulary v = MotorVocabulary::learn(s, 6, 1, 2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  long long found = 0;
  const std::size_t before = sm::test::allocation_count();
  for (int n = 0; n < 1000; ++n) {
    const Eigen::Vector2d x(u(rng), 2.0 * u(rng));
    found += v.classify(x).value_or(-1) + v.nearest(x).word + v.sign_class(x).sum();
    found += v.dual(n % v.size()).value_or(-1);
  }
  EXPECT_EQ(sm::test::allocation_count() - before, 0u);
  EXPECT_NE(found, 0);
}
