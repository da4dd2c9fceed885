#pragma once
/// \file
/// The image a topological map holds for a camera frame (003 §4: omnidirectional images
/// "subsampled to 166 × 166"), smoothed so that the SSD between places varies over metres.

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace sensorimotor::navigate {

/// Parameters of MapImager.
struct MapImageParams {
  cv::Size size{166, 166};  ///< the map's image size, 1 to 4096 px a side
  double blur_sigma = 4.0;  ///< Gaussian σ after resizing, px, in [0, 64] (0: none)
  void validate() const;
};

/// Turns a camera frame into a map image: grey (cv::COLOR_BGR2GRAY bit for bit, in its own loop,
/// for CV_8UC3; as is for CV_8UC1), resized to `size` by pixel-area averaging, then blurred by a Gaussian of σ =
/// blur_sigma px. With the 2-20 cm textures of an indoor scene, the unsmoothed SSD saturates
/// within about 0.3 m and 5° of a node (docs/navigate.md); at σ = 4 px it rises smoothly over
/// about a metre and 10°, so a robot that runs a word open-loop still meets the valley of the
/// next node. Allocates nothing after the first frame of a size.
class MapImager {
 public:
  MapImager() : MapImager(MapImageParams{}) {}
  explicit MapImager(const MapImageParams& params);

  [[nodiscard]] const MapImageParams& params() const { return p_; }

  /// The map image of `frame` (non-empty CV_8UC3 BGR or CV_8UC1) into `out` (CV_8UC1 of size).
  /// \throws InvalidArgument on an empty image or another type.
  void convert(const cv::Mat& frame, cv::Mat& out);
  /// As above into the imager's own image: valid until the next call.
  const cv::Mat& convert(const cv::Mat& frame) {
    convert(frame, out_);
    return out_;
  }

 private:
  void resize_area(const cv::Mat& in, cv::Mat& out);
  void blur(const cv::Mat& in, cv::Mat& out);

  MapImageParams p_;
  std::vector<float> taps_;  // g_0 … g_R of the Gaussian, normalised over −R … R
  DeepMat gray_, resized_, out_;
  std::vector<float> padded_, horizontal_, accumulator_;  // a row, the horizontal pass, a row's sums
  cv::Size area_from_;  // the input size of the resize weights below
  std::vector<int> x_first_, x_index_, y_first_, y_index_;
  std::vector<float> x_weight_, y_weight_;
};

}  // namespace sensorimotor::navigate
