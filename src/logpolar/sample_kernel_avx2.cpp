// The log-polar sampler for AVX2 (see sample_kernel.hpp), chosen at run time when the CPU
// has AVX2. Eight neighbouring θ rows of one ρ bin per step: one 8-byte load per pixel row of
// each sample (its left and right pixel, b g r b g r · ·), a byte shuffle into 16-bit (left,
// right) pairs per colour, pairwise multiply-adds with the packed 5-bit weights of each row,
// and the five channels of opponent() computed in the same registers. (vpgatherdd of 32-bit
// words was tried first: the gathers alone cost more than the whole sampler does now.)
#include "sample_kernel.hpp"

#include "../common/isa_x86.hpp"

#include <cstring>

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS
#include <immintrin.h>
#include <opencv2/core/utility.hpp>

namespace sensorimotor::detail {
namespace {

// Four bytes a sample, the fourth overwritten by bin i + 1 later; three for the last bin.
inline void write_display(std::uint8_t* display, std::size_t display_row, int rho_bins, int theta_bins, int i, int j0,
                          const std::uint32_t* packed) {
  const int lanes = theta_bins - j0 < 8 ? theta_bins - j0 : 8;
  std::uint8_t* out = display + static_cast<std::size_t>(j0) * display_row + 3 * static_cast<std::size_t>(i);
  if (i + 1 < rho_bins) {
    for (int l = 0; l < lanes; ++l, out += display_row) std::memcpy(out, packed + l, 4);
  } else {
    for (int l = 0; l < lanes; ++l, out += display_row) {
      std::memcpy(out, packed + l, 2);
      out[2] = static_cast<std::uint8_t>(packed[l] >> 16);
    }
  }
}

#define SM_AVX2 __attribute__((target("avx2"), always_inline)) inline

SM_AVX2 __m256i load_live(const std::int32_t* p, __m256i live) {
  return _mm256_and_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)), live);
}

// Four 8-byte loads at `at[0..3]` from `base` as one register (two 128-bit halves).
SM_AVX2 __m256i load4x8(const std::uint8_t* base, const std::int32_t* at) {
  const __m128i lo = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + at[0]));
  const __m128i hi = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + at[2]));
  long long second = 0, fourth = 0;
  std::memcpy(&second, base + at[1], 8);
  std::memcpy(&fourth, base + at[3], 8);
  return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_insert_epi64(lo, second, 1)), _mm_insert_epi64(hi, fourth, 1), 1);
}

// v += w · pixel pairs of four taps, each 8 bytes b0 g0 r0 b1 g1 r1 · · (the left and right
// pixel of one row): bg = dwords (b, g) of taps A, B | C, D as words (x0, x1), r = (r) of A, B | C, D.
SM_AVX2 void blend4(__m256i px, __m256i w_bg, __m256i w_r, __m256i& bg, __m256i& r) {
  // Per 128-bit half (two taps): words b0 b1 g0 g1 of A, of B; words r0 r1 of A, of B.
  const __m256i pick_bg = _mm256_setr_epi8(0, -1, 3, -1, 1, -1, 4, -1, 8, -1, 11, -1, 9, -1, 12, -1,  //
                                           0, -1, 3, -1, 1, -1, 4, -1, 8, -1, 11, -1, 9, -1, 12, -1);
  const __m256i pick_r = _mm256_setr_epi8(2, -1, 5, -1, 10, -1, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1,  //
                                          2, -1, 5, -1, 10, -1, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  bg = _mm256_add_epi32(bg, _mm256_madd_epi16(_mm256_shuffle_epi8(px, pick_bg), w_bg));
  r = _mm256_add_epi32(r, _mm256_madd_epi16(_mm256_shuffle_epi8(px, pick_r), w_r));
}

}  // namespace

bool avx2_sampler_available() { return cv::checkHardwareSupport(CV_CPU_AVX2); }

__attribute__((target("avx2"))) void sample_avx2(const Avx2SampleArgs& a) {
  const __m256i round_fine = _mm256_set1_epi32(16), round_coarse = _mm256_set1_epi32(512);
  const __m256i limit = _mm256_set1_epi32(static_cast<std::int32_t>(a.limit));
  const __m256 scale = _mm256_set1_ps(1.0f / 32.0f), half = _mm256_set1_ps(0.5f), third = _mm256_set1_ps(1.0f / 3.0f);
  const __m256 zero = _mm256_setzero_ps();
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  alignas(32) std::uint32_t packed[8];
  alignas(32) std::int32_t top_live[8], bottom_live[8];
  // (Locals: the stores below could alias the argument block for the compiler.)
  const std::uint8_t* const origin = a.origin;
  const std::int32_t* const offset = a.offset;
  const std::int32_t* const bottoms = a.bottom;
  const std::int32_t* const w_top = a.w_top;
  const std::int32_t* const w_bottom = a.w_bottom;
  float* const planes[5] = {a.planes[0], a.planes[1], a.planes[2], a.planes[3], a.planes[4]};
  const bool rectify = a.rectify;
  std::uint8_t* const display = a.display;
  const std::size_t display_row = a.display_row;
  const int rho_bins = a.rho_bins, theta_bins = a.theta_bins;
  const std::size_t stride = static_cast<std::size_t>(a.stride);
  // Eight neighbouring rays from the centre outward: their samples lie close together.
  for (int j0 = 0; j0 < theta_bins; j0 += 8) {
    const __m256i valid = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a.valid + j0));
    for (int i = 0; i < rho_bins; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) * stride + static_cast<std::size_t>(j0);
      const __m256i live = _mm256_cmpgt_epi32(valid, _mm256_set1_epi32(i));
      // Dead lanes (beyond a row's valid bins) read the centre with weight 0.
      const bool all_live = _mm256_movemask_epi8(live) == -1;
      const std::int32_t* top = offset + k;
      const std::int32_t* bottom = bottoms + k;
      __m256i o10 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bottom));  // the larger offset
      if (!all_live) {
        o10 = _mm256_and_si256(o10, live);
        _mm256_store_si256(reinterpret_cast<__m256i*>(top_live), load_live(top, live));
        _mm256_store_si256(reinterpret_cast<__m256i*>(bottom_live), o10);
        top = top_live;
        bottom = bottom_live;
      }
      __m256i v[3];
      if (_mm256_movemask_epi8(_mm256_cmpgt_epi32(o10, limit)) != 0) {
        // An 8-byte read (or a dead lane's read at the centre) would pass the frame's last byte.
        alignas(32) std::int32_t lanes[3][8];
        alignas(32) std::int32_t alive[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(alive), live);
        for (int l = 0; l < 8; ++l) {
          int c3[3] = {0, 0, 0};
          if (alive[l] != 0) blend_cell(a, k + static_cast<std::size_t>(l), c3);
          for (int c = 0; c < 3; ++c) lanes[c][l] = c3[c];
        }
        for (int c = 0; c < 3; ++c) v[c] = _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes[c]));
      } else {
        // Weights per lane layout of blend4: (A, A, B, B | C, C, D, D) and (A, B, ·, · | C, D, ·, ·).
        const __m256i wt = load_live(w_top + k, live), wb = load_live(w_bottom + k, live);
        const __m256i dup_lo = _mm256_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3), dup_hi = _mm256_setr_epi32(4, 4, 5, 5, 6, 6, 7, 7);
        const __m256i pair_lo = _mm256_setr_epi32(0, 1, 0, 0, 2, 3, 0, 0), pair_hi = _mm256_setr_epi32(4, 5, 0, 0, 6, 7, 0, 0);
        __m256i bg0 = _mm256_setzero_si256(), bg1 = bg0, r0 = bg0, r1 = bg0;
        blend4(load4x8(origin, top), _mm256_permutevar8x32_epi32(wt, dup_lo), _mm256_permutevar8x32_epi32(wt, pair_lo), bg0, r0);
        blend4(load4x8(origin, top + 4), _mm256_permutevar8x32_epi32(wt, dup_hi), _mm256_permutevar8x32_epi32(wt, pair_hi), bg1, r1);
        blend4(load4x8(origin, bottom), _mm256_permutevar8x32_epi32(wb, dup_lo), _mm256_permutevar8x32_epi32(wb, pair_lo), bg0, r0);
        blend4(load4x8(origin, bottom + 4), _mm256_permutevar8x32_epi32(wb, dup_hi), _mm256_permutevar8x32_epi32(wb, pair_hi), bg1, r1);
        // bg0 = b0 g0 b1 g1 | b2 g2 b3 g3, bg1 the same for 4–7; r0 = r0 r1 · · | r2 r3 · ·.
        const __m256 f0 = _mm256_castsi256_ps(bg0), f1 = _mm256_castsi256_ps(bg1);
        v[0] = _mm256_permute4x64_epi64(_mm256_castps_si256(_mm256_shuffle_ps(f0, f1, 0x88)), 0xD8);
        v[1] = _mm256_permute4x64_epi64(_mm256_castps_si256(_mm256_shuffle_ps(f0, f1, 0xDD)), 0xD8);
        v[2] = _mm256_permute4x64_epi64(_mm256_unpacklo_epi64(r0, r1), 0xD8);
      }
      __m256 ch[3];
      __m256i coarse[3];
      for (int c = 0; c < 3; ++c) {
        ch[c] = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(_mm256_add_epi32(v[c], round_fine), 5)), scale);
        coarse[c] = _mm256_srli_epi32(_mm256_add_epi32(v[c], round_coarse), 10);
      }
      // The channels, as opponent() (000 §III-A), in the operations of the baseline path.
      const __m256 vb = ch[0], vg = ch[1], vr = ch[2];
      __m256 out[4] = {_mm256_sub_ps(vr, _mm256_mul_ps(_mm256_add_ps(vg, vb), half)),
                       _mm256_sub_ps(vg, _mm256_mul_ps(_mm256_add_ps(vb, vr), half)),
                       _mm256_sub_ps(vb, _mm256_mul_ps(_mm256_add_ps(vr, vg), half)),
                       _mm256_sub_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_add_ps(vr, vg), half),
                                                   _mm256_mul_ps(_mm256_and_ps(_mm256_sub_ps(vr, vg), abs_mask), half)),
                                     vb)};
      for (int c = 0; c < 4; ++c) {
        if (rectify) out[c] = _mm256_max_ps(out[c], zero);
        _mm256_storeu_ps(planes[c] + k, out[c]);
      }
      _mm256_storeu_ps(planes[4] + k, _mm256_mul_ps(_mm256_add_ps(_mm256_add_ps(vr, vg), vb), third));
      const __m256i bgr = _mm256_or_si256(_mm256_or_si256(coarse[0], _mm256_slli_epi32(coarse[1], 8)), _mm256_slli_epi32(coarse[2], 16));
      _mm256_store_si256(reinterpret_cast<__m256i*>(packed), bgr);
      write_display(display, display_row, rho_bins, theta_bins, i, j0, packed);
    }
  }
}

#undef SM_AVX2

}  // namespace sensorimotor::detail

#else  // no AVX2 path in this build

namespace sensorimotor::detail {

bool avx2_sampler_available() { return false; }
void sample_avx2(const Avx2SampleArgs& /*a*/) {}

}  // namespace sensorimotor::detail

#endif
