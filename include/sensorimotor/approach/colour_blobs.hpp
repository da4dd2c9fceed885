#pragma once
/// \file
/// A colour-blob detector: the salient set S of 002 §4 for a uniformly coloured object.

#include <sensorimotor/approach/face_localiser.hpp>
#include <sensorimotor/bayes/blob_features.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace sensorimotor {

/// Finds the blobs of one colour in a BGR frame and their features F1–F5 (002 Table 1).
///
/// A pixel is salient when every channel is within `tolerance` grey levels of `colour` (a box
/// in BGR; 002 uses an MRF colour segmentation, which any detector that yields blobs can
/// replace). Salient pixels are grouped into 8-connected components by a two-pass run labelling
/// (runs of each row, union–find over runs that touch in the row above); each component's
/// moments (eq. 5) and box along γ are accumulated run by run. Components smaller than
/// `min_area` px are dropped and the `max_blobs` largest kept (largest first, equal areas in
/// raster order of their first pixel); F5 is assigned over the kept set.
///
/// All storage grows with the frame size on the first frame and is then reused: detect()
/// allocates nothing for frames of a size seen before. blob(i), blobs() and mask() are the
/// detector's own, valid until the next detect(); BlobFeatures are plain values, so a copy is
/// independent. Copies of the detector are deep (cv::Mat members are cloned).
class ColourBlobDetector {
 public:
  struct Params {
    cv::Vec3b colour{40, 40, 200};  ///< BGR of the salient colour
    int tolerance = 50;             ///< grey levels per channel, in [0, 255]
    int min_area = 25;              ///< px, in [1, 1e8]
    std::size_t max_blobs = 16;     ///< in [1, max_blobs_limit]
    TopologyParams topology;        ///< F5's neighbourhood
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };
  static constexpr std::size_t max_blobs_limit = 64;
  /// Largest frame side accepted, px.
  static constexpr int max_side = 8192;

  /// \throws InvalidArgument when params are invalid.
  explicit ColourBlobDetector(const Params& params);
  ColourBlobDetector(const ColourBlobDetector& other);
  ColourBlobDetector& operator=(const ColourBlobDetector& other);
  ColourBlobDetector(ColourBlobDetector&&) noexcept = default;
  ColourBlobDetector& operator=(ColourBlobDetector&&) noexcept = default;
  ~ColourBlobDetector() = default;

  /// Detects the blobs of `bgr` seen with the neck at `neck` = (α, β) rad (F4); returns how many.
  /// \throws InvalidArgument when bgr is empty, not CV_8UC3 or larger than max_side, or neck is
  /// not finite.
  std::size_t detect(const cv::Mat& bgr, const Eigen::Vector2d& neck);

  [[nodiscard]] std::size_t count() const { return count_; }
  /// Blob i of the last detect(). \throws InvalidArgument when i >= count().
  [[nodiscard]] const BlobFeatures& blob(std::size_t i) const;
  /// The count() blobs of the last detect() (contiguous).
  [[nodiscard]] const BlobFeatures* blobs() const { return blobs_.data(); }
  /// True when blob i has a pixel on the frame's border. \throws InvalidArgument when i >= count().
  [[nodiscard]] bool touches_border(std::size_t i) const;
  /// The pixel bounding box of blob i. \throws InvalidArgument when i >= count().
  [[nodiscard]] cv::Rect bounding_box(std::size_t i) const;
  /// The face trapezoid of blob i (FaceLocaliser::fit_extents over its own pixels, not those of
  /// other blobs in its box); no allocation. \throws InvalidArgument when i >= count().
  [[nodiscard]] std::optional<FaceTrapezoid> face(std::size_t i);
  /// The salient-pixel mask of the last frame (CV_8UC1, 255 = salient).
  [[nodiscard]] const cv::Mat& mask() const { return mask_; }
  [[nodiscard]] const Params& params() const { return params_; }

 private:
  struct Run {
    int y, x0, x1;
  };
  void check_index(std::size_t i, const char* function) const;
  void reserve(cv::Size size);
  int find(int r);

  Params params_;
  cv::Size size_;
  cv::Mat mask_;
  std::vector<Run> runs_;
  std::vector<int> row_start_;   // first run of each row, size rows + 1
  std::vector<int> parent_;      // union–find over runs
  std::vector<int> component_;   // run → component
  std::vector<BlobMoments> moments_;  // per component
  std::vector<cv::Rect> boxes_;       // per component
  std::vector<int> order_;            // components by area
  std::vector<int> slot_;             // component → kept slot or −1
  std::vector<BlobFeatures> blobs_;   // kept, max_blobs
  std::vector<int> kept_component_;   // slot → component
  std::vector<int> top_, bottom_;     // column extents for face()
  std::vector<int> left_, right_;     // row extents for face()
  std::size_t count_ = 0;
};

}  // namespace sensorimotor
