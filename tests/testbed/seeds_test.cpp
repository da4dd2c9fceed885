// parse_seed_range: the `--seeds` option of the examples, against hand-written cases.
#include <sensorimotor/testbed/seeds.hpp>

#include <gtest/gtest.h>

namespace tb = sensorimotor::testbed;

TEST(SeedRange, ReadsARangeOrOneSeed) {
  const auto r = tb::parse_seed_range("6-25");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->first, 6);
  EXPECT_EQ(r->last, 25);
  EXPECT_EQ(r->count(), 20);
  const auto one = tb::parse_seed_range("7");
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->first, 7);
  EXPECT_EQ(one->last, 7);
  const auto zero = tb::parse_seed_range("0-0");
  ASSERT_TRUE(zero.has_value());
  EXPECT_EQ(zero->count(), 1);
  const auto big = tb::parse_seed_range("1000000000");
  ASSERT_TRUE(big.has_value());
  EXPECT_EQ(big->first, 1000000000);
}

TEST(SeedRange, RejectsAnythingElse) {
  for (const char* text : {"", "-", "5-", "-5", "a", "1-b", "3-2", "1-2-3", " 1", "1 ", "+1", "1.5", "1000000001",
                           "99999999999", "0x10"}) {
    EXPECT_FALSE(tb::parse_seed_range(text).has_value()) << "'" << text << "'";
  }
}

TEST(SeedRange, OptionNamesTheProgramOnBadText) {
  testing::internal::CaptureStderr();
  EXPECT_FALSE(tb::seeds_option("07_example", "3-1").has_value());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "07_example: --seeds wants A-B or A (0 <= A <= B), got '3-1'\n");
  const auto r = tb::seeds_option("07_example", "2-4");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->count(), 3);
}
