#pragma once
// Raw-pointer interface between motion_kernel.cpp and the per-ISA translation units.

#include <cstddef>
#include <cstdint>

namespace sensorimotor::detail {

struct MotionPassArgs {
  const std::uint8_t* bgr;
  std::size_t bgr_step;
  const std::uint8_t* prev;
  std::size_t prev_step;
  std::uint8_t* gray;
  std::size_t gray_step;
  std::uint8_t* diff;
  std::size_t diff_step;
  int width;
  int height;
  int noise_floor;
  std::uint16_t* sum;  // padded_cols column sums of the current band, zero beyond width
  std::uint16_t* cum;  // padded_cols cumulative column sums
  int padded_cols;     // multiple of kPassBlock
  std::uint32_t* mass;
  std::uint32_t* mx;
  std::uint32_t* my;
  int cell_cols;
  int cell_stride;  // padded_cols / 8
  std::int64_t total_mass;
  std::int64_t total_x;
  std::int64_t total_y;
};

// Column padding: one band-reduction block of the widest path (4 vectors of 32 u16 lanes).
constexpr int kPassBlock = 128;

void motion_pass_baseline(MotionPassArgs& args);

// Defined in motion_kernel_avx2.cpp and motion_kernel_avx512.cpp; false when that file is
// compiled without its path (not x86-64, or a compiler without target pragmas).
bool motion_pass_avx2_compiled();
void motion_pass_avx2(MotionPassArgs& args);
bool motion_pass_avx512_compiled();
void motion_pass_avx512(MotionPassArgs& args);

}  // namespace sensorimotor::detail
