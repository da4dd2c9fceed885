#include <sensorimotor/logpolar.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <limits>

namespace sm = sensorimotor;

TEST(Opponent, ChannelsOfKnownColours) {
  // r, g, b → R = r − (g+b)/2, G = g − (b+r)/2, B = b − (r+g)/2, Y = (r+g)/2 − |r−g|/2 − b, I = mean.
  const sm::OpponentValues red = sm::opponent(200, 20, 40, false);
  EXPECT_FLOAT_EQ(red[0], 170.0f);
  EXPECT_FLOAT_EQ(red[1], -100.0f);
  EXPECT_FLOAT_EQ(red[2], -70.0f);
  EXPECT_FLOAT_EQ(red[3], 110.0f - 90.0f - 40.0f);
  EXPECT_FLOAT_EQ(red[4], 260.0f / 3.0f);
  const sm::OpponentValues yellow = sm::opponent(220, 200, 30, false);
  EXPECT_FLOAT_EQ(yellow[3], 210.0f - 10.0f - 30.0f);  // = min(r, g) − b
  EXPECT_FLOAT_EQ(yellow[2], 30.0f - 210.0f);
  // Rectified: negative colour channels are 0, I unchanged.
  const sm::OpponentValues y2 = sm::opponent(220, 200, 30, true);
  EXPECT_FLOAT_EQ(y2[2], 0.0f);
  EXPECT_FLOAT_EQ(y2[3], 170.0f);
  EXPECT_FLOAT_EQ(y2[0], 220.0f - 115.0f);
  EXPECT_FLOAT_EQ(sm::opponent(10, 10, 10, true)[0], 0.0f);
  EXPECT_FLOAT_EQ(sm::opponent(10, 10, 10, true)[4], 10.0f);
  SM_EXPECT_INVALID((void)sm::opponent(std::numeric_limits<float>::quiet_NaN(), 1, 1), "opponent", "r", "finite");
  SM_EXPECT_INVALID((void)sm::opponent(1, 1, std::numeric_limits<float>::infinity()), "opponent", "b", "finite");
  EXPECT_STREQ(sm::to_string(sm::OpponentChannel::Y), "Y");
  EXPECT_STREQ(sm::to_string(sm::OpponentChannel::I), "I");
}

TEST(Opponent, ImageChannelsMatchThePixelFormula) {
  cv::Mat bgr(7, 9, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  std::array<cv::Mat, sm::kOpponentChannels> ch;
  for (const bool rectify : {false, true}) {
    sm::opponent_channels(bgr, ch, rectify);
    for (int y = 0; y < bgr.rows; ++y) {
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        const float r = p[2], g = p[1], b = p[0];
        float expected[5] = {r - (g + b) / 2, g - (b + r) / 2, b - (r + g) / 2, (r + g) / 2 - std::abs(r - g) / 2 - b,
                             (r + g + b) / 3};
        for (int c = 0; c < 5; ++c) {
          if (rectify && c < 4 && expected[c] < 0) expected[c] = 0;
          ASSERT_EQ(ch[static_cast<std::size_t>(c)].type(), CV_32FC1);
          EXPECT_NEAR(ch[static_cast<std::size_t>(c)].at<float>(y, x), expected[c], 1e-4) << c;
        }
      }
    }
  }
  SM_EXPECT_INVALID(sm::opponent_channels(cv::Mat(), ch), "opponent_channels", "bgr", "empty");
  SM_EXPECT_INVALID(sm::opponent_channels(cv::Mat(3, 3, CV_8UC1), ch), "opponent_channels", "bgr", "CV_8UC3");
}
