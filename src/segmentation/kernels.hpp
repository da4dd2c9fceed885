#pragma once
// Private glue of the segmentation module: the smoothing taps, the plane layout, scratch
// sizes and the run-time choice of the compiled pass.

#include "pixel_pass_args.hpp"

#include <sensorimotor/segmentation/smoothing.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <vector>

namespace sensorimotor::detail {

// w_0 … w_r of the normalised Gaussian of smooth_bgr, r = ceil(3σ) (r = 0, w_0 = 1 for σ = 0).
std::vector<float> gaussian_taps(double sigma);

// Floats per row of an own plane: width rounded up to kPlaneAlign.
int plane_stride(int width);

// Floats of scratch the smoothing of rows of `stride` floats needs (ring, padded row, output row).
std::size_t smoothing_scratch_floats(int stride, int radius);

// Points s.ring, s.padded and s.out_row into `scratch` (smoothing_scratch_floats floats).
void bind_smoothing_scratch(SmoothArgs& s, float* scratch);

// Checks shared by smooth_bgr and BackgroundModel: sigma in range, the path available.
void check_smoothing(SegmentationSimd path, double sigma, const char* function);

// The compiled pass for `path` (must be available).
void run_smooth_image(SegmentationSimd path, SmoothImageArgs& args);
void run_ratio_pass(SegmentationSimd path, RatioArgs& args);
void run_em_pass(SegmentationSimd path, EmArgs& args);

// smooth_bgr into out (CV_32FC3, frame size) with caller-owned scratch (grown as needed, so a
// repeated call of one size allocates nothing). Inputs must be checked.
void smooth_into(SegmentationSimd path, const cv::Mat& bgr, const std::vector<float>& taps, cv::Mat& scratch,
                 cv::Mat& out);

}  // namespace sensorimotor::detail
