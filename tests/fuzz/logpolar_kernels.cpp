// Fuzz target: the small log-polar entry points — opponent(), opponent_channels()
// (logpolar/opponent.hpp) and two_level_split() (logpolar/two_level_split.hpp).
//
// opponent: any floats (NaN, ±Inf, FLT_MAX, denormals). InvalidArgument exactly when one is
// not finite or beyond ±1e30; otherwise five finite channels equal (to float rounding) to the formulas of
// 000 §III-A, the colour channels >= 0 when rectified.
// opponent_channels: any image and any prior content of the five outputs, including the
// input being one of them. InvalidArgument exactly on an empty or non-CV_8UC3 image;
// otherwise five CV_32FC1 images of its size holding opponent() of every pixel.
// two_level_split: any n (negative, 0, 1, … 300), a null pointer, any values. InvalidArgument
// exactly when the pointer is null, n < 2 or a value is not finite or beyond ±1e100; otherwise k in [0, n − 2],
// 0 <= error <= total, both finite, and the error equals the brute-force minimum of eq. (7).

#include "fuzz_support.hpp"

#include <sensorimotor/logpolar/opponent.hpp>
#include <sensorimotor/logpolar/two_level_split.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

void fuzz_opponent(fz::Input& in) {
  const float r = in.number_f(0.0f, 255.0f), g = in.number_f(0.0f, 255.0f), b = in.number_f(0.0f, 255.0f);
  const bool rectify = in.boolean();
  sm::OpponentValues v{};
  const bool ok = fz::attempt([&] { v = sm::opponent(r, g, b, rectify); }, {"opponent"});
  const auto bounded = [](float v) { return std::abs(static_cast<double>(v)) <= 1e30; };  // NaN fails too
  fz::require(ok == (bounded(r) && bounded(g) && bounded(b)), "opponent throws exactly when r, g or b is not in [-1e30, 1e30]");
  if (!ok) return;
  for (float c : v) fz::require(std::isfinite(c), "opponent channels are finite");
  // The formulas of 000 §III-A in double precision.
  const double R = r, G = g, B = b;
  std::array<double, 5> expected{R - 0.5 * (G + B), G - 0.5 * (B + R), B - 0.5 * (R + G),
                                 0.5 * (R + G) - 0.5 * std::abs(R - G) - B, (R + G + B) / 3.0};
  const double scale = std::max({std::abs(R), std::abs(G), std::abs(B), 1.0});
  for (std::size_t c = 0; c < 5; ++c) {
    double e = expected[c];
    if (rectify && c < 4 && e < 0.0) e = 0.0;
    fz::require(std::abs(v[c] - e) <= 4e-7 * scale * 4.0, "opponent channel = the formula of 000 §III-A");
    if (rectify && c < 4) fz::require(v[c] >= 0.0f, "rectified colour channels are >= 0");
  }
}

void fuzz_opponent_channels(fz::Input& in) {
  cv::Mat bgr = in.image(in.image_type(CV_8UC3), cv::Size(in.integer(0, 40), in.integer(0, 24)));
  std::array<cv::Mat, sm::kOpponentChannels> channels;
  for (cv::Mat& c : channels) {
    if (in.chance(96)) c = in.image(in.image_type(CV_32FC1), cv::Size(in.integer(0, 40), in.integer(0, 24)));
  }
  const bool valid = !bgr.empty() && bgr.type() == CV_8UC3;
  const cv::Mat before = bgr.clone();
  const bool rectify = in.boolean();
  bool ok = false;
  if (valid && in.chance(48)) {
    const std::size_t k = in.index(channels.size());
    channels[k] = bgr;  // the input is one of the outputs (the same cv::Mat object)
    ok = fz::attempt([&] { sm::opponent_channels(channels[k], channels, rectify); }, {"opponent_channels"});
  } else {
    ok = fz::attempt([&] { sm::opponent_channels(bgr, channels, rectify); }, {"opponent_channels"});
  }
  fz::require(ok == valid, "opponent_channels throws exactly on an empty or non-CV_8UC3 image");
  if (!ok) return;
  for (const cv::Mat& c : channels) {
    fz::require(c.type() == CV_32FC1 && c.size() == before.size(), "each channel is CV_32FC1 of the image's size");
  }
  for (int y = 0; y < before.rows; ++y) {
    const auto* p = before.ptr<cv::Vec3b>(y);
    for (int x = 0; x < before.cols; ++x) {
      const sm::OpponentValues v = sm::opponent(p[x][2], p[x][1], p[x][0], rectify);
      for (std::size_t c = 0; c < 5; ++c) {
        fz::require(std::abs(channels[c].ptr<float>(y)[x] - v[c]) <= 1e-4f, "channel pixel = opponent() of the pixel");
      }
    }
  }
}

void fuzz_two_level_split(fz::Input& in) {
  const int n = in.integer(-2, 300);
  const int kind = in.integer(0, 3);
  const double offset = in.pick<double>({0.0, 100.0, 1e6, -1e3});
  const double scale = in.pick<double>({1.0, 255.0, 1e-3, 1e3, 1e100});
  std::vector<double> values(static_cast<std::size_t>(std::max(n, 0)));
  for (std::size_t i = 0; i < values.size(); ++i) {
    switch (kind) {
      case 0: values[i] = in.number(0.0, 255.0); break;
      case 1: values[i] = offset + scale * in.uniform(-1.0, 1.0); break;
      case 2: values[i] = offset + (i < values.size() / 2 ? scale : -scale) + in.uniform(-1.0, 1.0); break;
      default: values[i] = offset + scale * static_cast<double>(in.byte() & 1); break;
    }
  }
  const bool null = in.chance(8);
  const double* pointer = null ? nullptr : values.data();
  bool finite = true;
  for (double v : values) finite = finite && std::isfinite(v) && std::abs(v) <= 1e100;
  sm::TwoLevelSplit s;
  const bool ok = fz::attempt([&] { s = sm::two_level_split(pointer, n); }, {"two_level_split"});
  fz::require(ok == (!null && n >= 2 && finite),
              "two_level_split throws exactly on null, n < 2 or a value that is not finite or beyond 1e100");
  if (!ok) return;
  fz::require(s.last_inner >= 0 && s.last_inner <= n - 2, "last_inner in [0, n - 2]");
  fz::require(std::isfinite(s.error) && std::isfinite(s.total), "error and total are finite");
  fz::require(s.error >= 0.0 && s.error <= s.total, "0 <= error <= total");
  // Brute force in long double: E(k) = Σ (v_i − B_i)², B the mean of each part (eq. 7).
  long double mean = 0.0L;
  for (double v : values) mean += v;
  mean /= n;
  long double total = 0.0L, magnitude = 0.0L;
  for (double v : values) total += (v - mean) * (v - mean), magnitude = std::max(magnitude, std::abs(static_cast<long double>(v)));
  long double best = -1.0L;
  for (int k = 0; k + 1 < n; ++k) {
    long double in_mean = 0.0L, out_mean = 0.0L;
    for (int i = 0; i <= k; ++i) in_mean += values[static_cast<std::size_t>(i)];
    for (int i = k + 1; i < n; ++i) out_mean += values[static_cast<std::size_t>(i)];
    in_mean /= k + 1;
    out_mean /= n - 1 - k;
    long double e = 0.0L;
    for (int i = 0; i < n; ++i) {
      const long double d = values[static_cast<std::size_t>(i)] - (i <= k ? in_mean : out_mean);
      e += d * d;
    }
    if (best < 0.0L || e < best) best = e;
  }
  // Rounding of the O(n) prefix-sum form: relative to the data's magnitude squared.
  const long double slack = 1e-9L * n * (magnitude * magnitude) + 1e-300L;
  fz::require(std::abs(static_cast<long double>(s.total) - total) <= slack, "total = sum of squared deviations");
  fz::require(std::abs(static_cast<long double>(s.error) - best) <= slack, "error = the minimum of E over k (eq. 6-7)");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const int calls = in.integer(1, 4);
  for (int c = 0; c < calls && !in.empty(); ++c) {
    switch (in.integer(0, 2)) {
      case 0: fuzz_opponent(in); break;
      case 1: fuzz_opponent_channels(in); break;
      default: fuzz_two_level_split(in); break;
    }
  }
  return 0;
}
