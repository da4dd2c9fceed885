#pragma once
/// \file
/// The colour-opponent and intensity channels of 000 §III-A (Fig. 5).

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace sensorimotor {

/// The five channels the blob is segmented on, in this order.
enum class OpponentChannel { R = 0, G = 1, B = 2, Y = 3, I = 4 };

/// Number of opponent channels.
inline constexpr int kOpponentChannels = 5;

/// "R", "G", "B", "Y" or "I".
[[nodiscard]] inline const char* to_string(OpponentChannel channel);

/// Channel values of one colour, indexed by OpponentChannel.
using OpponentValues = std::array<float, kOpponentChannels>;

namespace detail {

/// opponent() without the input check (the per-sample path of LogPolarSegmenter).
[[nodiscard]] inline OpponentValues opponent_unchecked(float r, float g, float b, bool rectify) {
  OpponentValues v{r - 0.5f * (g + b), g - 0.5f * (b + r), b - 0.5f * (r + g), 0.5f * (r + g) - 0.5f * std::abs(r - g) - b,
                   (r + g + b) * (1.0f / 3.0f)};
  if (rectify) {
    for (std::size_t c = 0; c < 4; ++c) v[c] = v[c] > 0.0f ? v[c] : 0.0f;
  }
  return v;
}

}  // namespace detail

/// The channels of one colour (r, g, b in grey levels, 0–255), 000 §III-A:
///   R = r − (g + b)/2,  G = g − (b + r)/2,  B = b − (r + g)/2,
///   Y = (r + g)/2 − |r − g|/2 − b,  I = (r + g + b)/3.
/// With `rectify`, negative R, G, B, Y are set to 0 (the broadly tuned colour channels of
/// Itti, Koch and Niebur, which these formulas are): a colour then excites only its own
/// channel, e.g. yellow raises Y (and R, G by half) but no longer drives B negative.
/// \throws InvalidArgument when r, g or b is not finite or not in [−1e30, 1e30].
[[nodiscard]] inline OpponentValues opponent(float r, float g, float b, bool rectify = true);

/// The channels of every pixel of a BGR image: five CV_32FC1 images of its size, indexed by
/// OpponentChannel (each reallocated only when needed).
/// \throws InvalidArgument when `bgr` is empty or not CV_8UC3.
inline void opponent_channels(const cv::Mat& bgr, std::array<cv::Mat, kOpponentChannels>& channels,
                              bool rectify = true);

// ---- implementation ----

inline const char* to_string(OpponentChannel channel) {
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
inline OpponentValues opponent(float r, float g, float b, bool rectify) {
  check::finite(r, "opponent", "r");
  check::finite(g, "opponent", "g");
  check::finite(b, "opponent", "b");
  // Bounded too: the float sums of values near FLT_MAX overflow to ±Inf.
  check::in_range(r, -1e30, 1e30, "opponent", "r");
  check::in_range(g, -1e30, 1e30, "opponent", "g");
  check::in_range(b, -1e30, 1e30, "opponent", "b");
  return detail::opponent_unchecked(r, g, b, rectify);
}

inline void opponent_channels(const cv::Mat& bgr, std::array<cv::Mat, kOpponentChannels>& channels, bool rectify) {
  check::image_type(bgr, CV_8UC3, "opponent_channels", "bgr");
  // A header of its own keeps the input's pixels when `bgr` is one of `channels`: create()
  // then reallocates it.
  const cv::Mat input = bgr;
  for (cv::Mat& c : channels) c.create(input.size(), CV_32FC1);
  for (int y = 0; y < input.rows; ++y) {
    const std::uint8_t* p = input.ptr<std::uint8_t>(y);
    float* out[kOpponentChannels];
    for (int c = 0; c < kOpponentChannels; ++c) out[c] = channels[static_cast<std::size_t>(c)].ptr<float>(y);
    for (int x = 0; x < input.cols; ++x) {
      const OpponentValues v = detail::opponent_unchecked(p[3 * x + 2], p[3 * x + 1], p[3 * x], rectify);
      for (int c = 0; c < kOpponentChannels; ++c) out[c][x] = v[static_cast<std::size_t>(c)];
    }
  }
}

}  // namespace sensorimotor
