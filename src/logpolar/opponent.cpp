#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/logpolar/opponent.hpp>

#include <cstdint>

namespace sensorimotor {

const char* to_string(OpponentChannel channel) {
  switch (channel) {
    case OpponentChannel::R:
      return "R";
    case OpponentChannel::G:
      return "G";
    case OpponentChannel::B:
      return "B";
    case OpponentChannel::Y:
      return "Y";
    case OpponentChannel::I:
      return "I";
  }
  return "?";
}

// 000 §III-A, Fig. 5.
OpponentValues opponent(float r, float g, float b, bool rectify) {
  check::finite(r, "opponent", "r");
  check::finite(g, "opponent", "g");
  check::finite(b, "opponent", "b");
  return detail::opponent_unchecked(r, g, b, rectify);
}

void opponent_channels(const cv::Mat& bgr, std::array<cv::Mat, kOpponentChannels>& channels, bool rectify) {
  check::image_type(bgr, CV_8UC3, "opponent_channels", "bgr");
  for (cv::Mat& c : channels) c.create(bgr.size(), CV_32FC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    float* out[kOpponentChannels];
    for (int c = 0; c < kOpponentChannels; ++c) out[c] = channels[static_cast<std::size_t>(c)].ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const OpponentValues v = detail::opponent_unchecked(p[3 * x + 2], p[3 * x + 1], p[3 * x], rectify);
      for (int c = 0; c < kOpponentChannels; ++c) out[c][x] = v[static_cast<std::size_t>(c)];
    }
  }
}

}  // namespace sensorimotor
