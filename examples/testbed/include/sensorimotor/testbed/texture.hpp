#pragma once
/// \file
/// Deterministic textured backgrounds for synthetic scenes.

#include <opencv2/core.hpp>

#include <cstdint>

namespace sensorimotor::testbed {

/// A BGR CV_8UC3 image of low-saturation blobs and fine grain, like a cluttered lab wall:
/// smooth random colour patches (Gaussian-blurred noise at two scales) plus per-pixel grain
/// of amplitude `grain` (grey levels, rounded to an integer). The same seed gives the same image.
/// \throws InvalidArgument when size is empty or grain is negative.
cv::Mat textured_background(cv::Size size, std::uint64_t seed, double grain = 6.0);

}  // namespace sensorimotor::testbed
