#pragma once
// Raw-pointer interface between the segmentation module and its per-ISA translation units
// (pixel_kernels_{baseline,avx2,avx512}.cpp, each compiling pixel_pass.inl).
//
// Own planes are rows of `stride` floats (stride = width rounded up to kPlaneAlign), one plane
// after another; lanes past `width` are computed on padding and left out of every sum.
// Caller images (the frame, the disparity, the excluded mask, the probability output) are
// read and written only within their rows.

#include <cstddef>
#include <cstdint>

namespace sensorimotor::detail {

// Floats per row of an own plane are a multiple of this (one 512-bit register).
constexpr int kPlaneAlign = 16;
// Most smoothing radius (ceil(3 · kMaxSmoothingSigma)).
constexpr int kMaxRadius = 24;
// Log-ratios are clamped to [−kLogClamp, kLogClamp].
constexpr float kLogClamp = 60.0f;
// Background plane order (BackgroundModel::planes_).
enum BackgroundPlane { kMeanB, kMeanG, kMeanR, kL00, kL10, kL11, kL20, kL21, kL22, kLogNorm, kDisparityMean, kBackgroundPlanes };
// Floats per hand component: mean (3), L⁻¹ (6), log scale.
constexpr int kHandFloats = 10;

// The separable Gaussian of smooth_bgr: taps[0..radius] (taps[k] weighs offsets ±k).
struct SmoothArgs {
  const std::uint8_t* bgr = nullptr;
  std::size_t bgr_step = 0;
  int width = 0;
  int height = 0;
  int stride = 0;            // floats per scratch row
  const float* taps = nullptr;
  int radius = 0;
  float* ring = nullptr;     // (2 radius + 1) rows × 3 planes × stride: horizontally filtered rows
  float* padded = nullptr;   // 3 × (stride + 2 radius + kPlaneAlign): one deinterleaved row, borders replicated
  float* out_row = nullptr;  // 3 × stride: the smoothed row (B, G, R planes)
};

// smooth_bgr: every smoothed row interleaved into out (CV_32FC3).
struct SmoothImageArgs {
  SmoothArgs smooth;
  float* out = nullptr;
  std::size_t out_step = 0;  // bytes
};

// The once-per-frame pass: ℓ_b and ℓ_h (see SnapshotSegmenter) from the smoothed frame.
struct RatioArgs {
  SmoothArgs smooth;
  const float* background = nullptr;  // kBackgroundPlanes planes of plane_floats
  std::size_t plane_floats = 0;       // height × stride
  bool use_disparity = false;
  const float* disparity = nullptr;   // caller image, CV_32F
  std::size_t disparity_step = 0;     // bytes
  float disparity_gain = 0.0f;        // 1 / (2 σ_D²)
  float disparity_log = 0.0f;         // log D_max − ½ log(2π σ_D²)
  const std::uint8_t* excluded = nullptr;  // caller mask, CV_8UC1, or null
  std::size_t excluded_step = 0;
  int components = 0;
  const float* hand = nullptr;        // components × kHandFloats
  // The hand's border: colours on the segment from Ī_u to the hand's mean colour h̄, blurred
  // by σ_m: ℓ += border_scale · |h̄ − Ī_u|⁻¹ · exp(−|r|² / 2σ_m²), r the residual off the segment.
  bool border = false;
  float border_mean[3] = {0, 0, 0};   // h̄ (B, G, R)
  float border_gain = 0.0f;           // 1 / (2 σ_m²)
  float border_scale = 0.0f;          // β 256³ / (2π σ_m²)
  float border_min_length2 = 1.0f;    // |h̄ − Ī_u|² is taken as at least this (σ_m²)
  // The lighting gain g (SnapshotSegmenter::Params::track_gain): eq. (12) at the mean g Ī_u;
  // with gain_sums, the sums of the next estimate over the pixels that fit it (m <= gain_inlier,
  // not excluded, within the width): Σ I·Ī, Σ Ī·Ī and their count.
  float gain = 1.0f;
  bool gain_sums = false;
  float gain_inlier = 0.0f;
  double gain_num = 0.0, gain_den = 0.0, gain_count = 0.0;  // out
  float* ratio_b = nullptr;           // plane: ℓ_b, −1 at excluded pixels and past the width
  float* ratio_h = nullptr;           // plane: ℓ_h
  float* row_disparity = nullptr;     // scratch: stride floats
  std::uint8_t* row_excluded = nullptr;  // scratch: stride bytes
  long long valid = 0;                // out: pixels not excluded
  // SnapshotSegmenter::Params::em_subsample = grid_step > 1: ℓ_b, ℓ_h at every grid_step-th
  // pixel of every grid_step-th row copied into grid planes (rows of grid_stride floats).
  int grid_step = 1;
  int grid_width = 0;
  int grid_stride = 0;
  float* grid_b = nullptr;
  float* grid_h = nullptr;
  long long grid_valid = 0;           // out: grid pixels not excluded
};

// One E-step over the ratio planes at the object Gaussian (mx, my, Σ⁻¹ = [a b; b c]),
// log ℓ_o = log_k − q / 2, q = (u − ū)ᵀ Σ⁻¹ (u − ū). Sums are relative to (mx, my).
struct EmArgs {
  const float* ratio_b = nullptr;
  const float* ratio_h = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;
  int step = 1;  // the planes hold every step-th pixel of every step-th row (Params::em_subsample)
  float mx = 0, my = 0, a = 0, b = 0, c = 0, log_k = 0;
  float wb = 0, wh = 0, wo = 0, wt = 0;  // ω_b, ω_h, ω_o and ω_t ℓ_t
  bool likelihood = false;  // sum log Σ_x ω_x ℓ_x
  bool write = false;       // write P(Θ_o | I_u, u) and the inside-ellipse sums
  float inside_q = 0;       // q <= inside_q is inside the ellipse (k²)
  float* probability = nullptr;  // caller image, CV_32F
  std::size_t probability_step = 0;
  // Sums over valid pixels (out).
  double s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;  // r_o, r_o dx, r_o dy, ...
  double sb = 0, sh = 0;     // r_b, r_h
  double sum_log = 0;        // log Σ_x ω_x ℓ_x
  double inside_mass = 0, inside_count = 0;
};

void smooth_image_baseline(SmoothImageArgs& args);
void ratio_pass_baseline(RatioArgs& args);
void em_pass_baseline(EmArgs& args);

// Defined in pixel_kernels_avx2.cpp and pixel_kernels_avx512.cpp; *_compiled() is false when
// that file is built without its path (not x86-64, or no target pragmas).
bool segmentation_avx2_compiled();
void smooth_image_avx2(SmoothImageArgs& args);
void ratio_pass_avx2(RatioArgs& args);
void em_pass_avx2(EmArgs& args);
bool segmentation_avx512_compiled();
void smooth_image_avx512(SmoothImageArgs& args);
void ratio_pass_avx512(RatioArgs& args);
void em_pass_avx512(EmArgs& args);

}  // namespace sensorimotor::detail
