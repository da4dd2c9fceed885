#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core/hal/intrin.hpp>

#include <cstdint>

namespace sensorimotor {
namespace {

// round(s / 3) for integer s in [0, 765]: no tie exists, so it is floor((s + 1) / 3), which
// equals ((s + 1) * 21846) >> 16 on this range (error of the constant < 0.008 < 1/3).
constexpr std::uint32_t kThirdQ16 = 21846;

inline std::uint8_t mean3(unsigned b, unsigned g, unsigned r) {
  return static_cast<std::uint8_t>(((b + g + r + 1U) * kThirdQ16) >> 16);
}

void mean_gray_row(const std::uint8_t* bgr, std::uint8_t* gray, int width) {
  int x = 0;
#if CV_SIMD
  const int step = cv::v_uint8::nlanes;
  const cv::v_uint16 one = cv::vx_setall_u16(1);
  const cv::v_uint16 third = cv::vx_setall_u16(static_cast<std::uint16_t>(kThirdQ16));
  for (; x + step <= width; x += step) {
    cv::v_uint8 b, g, r;
    cv::v_load_deinterleave(bgr + 3 * x, b, g, r);
    cv::v_uint16 b0, b1, g0, g1, r0, r1;
    cv::v_expand(b, b0, b1);
    cv::v_expand(g, g0, g1);
    cv::v_expand(r, r0, r1);
    const cv::v_uint16 lo = cv::v_mul_hi(b0 + g0 + r0 + one, third);
    const cv::v_uint16 hi = cv::v_mul_hi(b1 + g1 + r1 + one, third);
    cv::v_store(gray + x, cv::v_pack(lo, hi));
  }
#endif
  for (; x < width; ++x) gray[x] = mean3(bgr[3 * x], bgr[3 * x + 1], bgr[3 * x + 2]);
}

}  // namespace

void mean_gray(const cv::Mat& bgr, cv::Mat& gray) {
  check::image_type(bgr, CV_8UC3, "mean_gray", "bgr");
  // A header of its own keeps the input's pixels when `gray` is the same cv::Mat (in place):
  // create() then reallocates it.
  const cv::Mat input = bgr;
  gray.create(input.size(), CV_8UC1);
  for (int y = 0; y < input.rows; ++y) mean_gray_row(input.ptr<std::uint8_t>(y), gray.ptr<std::uint8_t>(y), input.cols);
}

}  // namespace sensorimotor
