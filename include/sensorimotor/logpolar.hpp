#pragma once
/// \file
/// logpolar: blob segmentation around a point on a log-polar grid (000 §III-A, eq. 4–7):
/// R, G, B, Y, I opponent channels, O(ρ) two-level split per θ row, minimum-error channel,
/// smoothed border, blob mask and motor-correlated image I_b.

#include <sensorimotor/logpolar/log_polar_segmenter.hpp>
#include <sensorimotor/logpolar/opponent.hpp>
#include <sensorimotor/logpolar/split_kernel.hpp>
#include <sensorimotor/logpolar/two_level_split.hpp>
