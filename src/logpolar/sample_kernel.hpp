#pragma once
// Interface between log_polar_segmenter.cpp and its AVX2 sampler (sample_kernel_avx2.cpp).

#include <cstddef>
#include <cstdint>

namespace sensorimotor::detail {

// The log-polar grid's taps in structure-of-arrays form, one entry per cell i · stride + j
// (ρ bin i, θ row j; rows j >= n_θ are padding with valid 0). A sample of cell k blends
//   v_c = w00 p00_c + w01 p01_c + w10 p10_c + w11 p11_c   (grey levels × 1024),
// p00 = origin + offset, p01 = p00 + right, p10 = origin + bottom, p11 = p10 + right, with the
// 5-bit weights packed in pairs: w_top = w00 | w01 << 16, w_bottom = w10 | w11 << 16.
struct Avx2SampleArgs {
  const std::uint8_t* origin;  // the centre pixel
  std::ptrdiff_t limit;        // largest offset from origin at which 8 bytes can be read
  int rho_bins, theta_bins, stride;
  const std::int32_t* offset;  // to p00
  const std::int32_t* bottom;  // to p10 (offset + below)
  const std::int32_t* right;
  const std::int32_t* w_top;
  const std::int32_t* w_bottom;
  const std::int32_t* valid;  // per θ row (stride entries): bins inside the frame
  float* planes[5];           // the channels R, G, B, Y, I of opponent(), n_ρ × stride each
  bool rectify;
  std::uint8_t* display;  // CV_8UC3, θ rows × ρ columns, grey levels
  std::size_t display_row;
};

// One cell by scalar arithmetic: v_b, v_g, v_r in grey levels × 1024.
inline void blend_cell(const Avx2SampleArgs& a, std::size_t k, int v[3]) {
  const std::uint8_t* p00 = a.origin + a.offset[k];
  const std::uint8_t* p10 = a.origin + a.bottom[k];
  const int rt = a.right[k];
  const int w00 = a.w_top[k] & 0xFFFF, w01 = a.w_top[k] >> 16, w10 = a.w_bottom[k] & 0xFFFF, w11 = a.w_bottom[k] >> 16;
  for (int c = 0; c < 3; ++c) v[c] = w00 * p00[c] + w01 * p00[rt + c] + w10 * p10[c] + w11 * p10[rt + c];
}

// True when the AVX2 sampler is compiled in and the CPU runs it.
bool avx2_sampler_available();

// Every cell, eight θ rows at a time (cells outside a row's valid bins are 0): the integers
// of blend_cell, rounded to grey levels × 32 for the channels, (v + 16) >> 5, and to grey
// levels for the display, (v + 512) >> 10; the channels in the float operations of the
// baseline path, so both give the same bits.
void sample_avx2(const Avx2SampleArgs& a);

}  // namespace sensorimotor::detail
