#pragma once
/// \file
/// Small image kernels shared by several modules.

#include <opencv2/core.hpp>

namespace sensorimotor {

/// Unweighted gray level of a BGR image: I_g = round((b + g + r) / 3) per pixel.
///
/// This is the gray image of 000 eq. (1) ("averaging the RGB components") and the I
/// channel of 000 §III-A, not OpenCV's luma-weighted COLOR_BGR2GRAY.
/// \param bgr   CV_8UC3, any size, any row stride.
/// \param gray  output, CV_8UC1 of the same size (reallocated only when needed).
/// \throws InvalidArgument when `bgr` is empty or not CV_8UC3.
void mean_gray(const cv::Mat& bgr, cv::Mat& gray);

}  // namespace sensorimotor
