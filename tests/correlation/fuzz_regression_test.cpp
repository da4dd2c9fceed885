// Regression tests of what tests/fuzz found in the correlation module (docs/fuzzing.md).

#include <sensorimotor/correlation/sliding_pearson.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>

namespace sm = sensorimotor;

// fuzz_sliding_pearson: a window of 2^40 passed validate() and failed to allocate
// (std::length_error or std::bad_alloc, not InvalidArgument); SIZE_MAX was reported as "-1".
TEST(FuzzRegression, PearsonWindowIsBounded) {
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{std::size_t{1} << 40, 0.0}),
                    "SlidingPearson::Params::validate", "window", "must be <= 1000000");
  SM_EXPECT_INVALID(sm::SlidingPearson(sm::SlidingPearson::Params{std::numeric_limits<std::size_t>::max(), 0.0}),
                    "SlidingPearson::Params::validate", "window", "got 18446744073709551615");
  EXPECT_NO_THROW(sm::SlidingPearson(sm::SlidingPearson::Params{1000, 0.0}));
}

// fuzz_sliding_pearson: a sample of 1e160 squared to Inf in the running sums; once it left
// the window the sums stayed NaN until the next periodic refresh, so a window of two
// ordinary samples had no value (and one holding it the wrong value 0).
TEST(FuzzRegression, PearsonRejectsSamplesWhoseSquaresOverflow) {
  sm::SlidingPearson s(sm::SlidingPearson::Params{2, 0.0});
  s.push(0.0, 1000300.0);
  SM_EXPECT_INVALID(s.push(1e160, 1000300.0), "SlidingPearson::push", "a");
  SM_EXPECT_INVALID(s.push(1.0, -1e151), "SlidingPearson::push", "b");
  s.push(-8.117647058823529, 82833.600366216517);
  ASSERT_TRUE(s.value().has_value());
  EXPECT_NEAR(*s.value(), 1.0, 1e-12);  // two samples, both signals decreasing
  s.push(1e150, -1e150);                 // the largest accepted
  ASSERT_TRUE(s.value().has_value());
  EXPECT_NEAR(*s.value(), -1.0, 1e-12);
}
