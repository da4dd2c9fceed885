#pragma once
/// \file
/// Frame-difference motion saliency (000 §III-A, eq. 1–3) with tracked moving regions.

#include <sensorimotor/saliency/motion_kernel.hpp>

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sensorimotor {

/// A connected moving region of the difference image, tracked from frame to frame.
///
/// Regions are found on the grid of 8×8-pixel cells: a cell moves when its mean I_f reaches
/// Params::region_cell_mean; moving cells at most 2 · region_link empty cells apart belong to
/// one region (8-connected components of the moving cells dilated by region_link cells, so
/// that the leading and trailing edges of a uniformly coloured object stay together). Its
/// position and mass are the exact centre of mass and Σ I_f of all pixels of the dilated
/// component, so an isolated object's faint edges count too.
struct MotionRegion {
  int id = 0;              ///< kept while the region is tracked; never reused by one MotionSaliency
  cv::Point2d position;    ///< centre of mass of I_f over the region, px (held when missed)
  cv::Point2d velocity;    ///< change of position between matched frames / Δt, px/s; 0 when held or new
  double speed = 0.0;      ///< |velocity|, px/s
  double mass = 0.0;       ///< Σ I_f over the region, grey levels · px; 0 when not seen this frame
  cv::Rect bbox;           ///< bounding box of its moving cells (clipped to the image), px, last seen
  int cells = 0;           ///< number of moving 8×8 cells, last seen
  int age = 0;             ///< frames since first seen (0 on the frame it appears)
  int missed = 0;          ///< consecutive frames not seen (0 = seen this frame)
  bool fresh = false;      ///< seen this frame
};

/// What MotionSaliency::update() returns for one frame.
struct SaliencyResult {
  double stamp = 0.0;           ///< the frame's time, s
  cv::Point2d position;         ///< X_s, px: this frame's centre of mass of I_f (eq. 2) when fresh, else the
                                ///< previous X_s; the image centre until a first point exists (valid = false)
  cv::Point2d velocity_vector;  ///< dX_s/dt between this frame and the previous one, px/s
  double velocity = 0.0;        ///< V_s = |dX_s/dt|, px/s (eq. 3); 0 while the point is held
  double mass = 0.0;            ///< optical mass Σ_X I_f, grey levels · px
  bool fresh = false;           ///< the mass reached the threshold: position is new this frame
  bool valid = false;           ///< a salient point has been found since construction or reset()
  std::vector<MotionRegion> regions;  ///< tracked regions (seen or held), sorted by id, at most max_regions
};

/// Motion saliency of 000 §III-A: the salient point is the centre of mass of the absolute
/// frame difference of the unweighted grey image.
///
///   I_g = (r + g + b) / 3 (rounded),  I_f(X, t) = |I_g(X, t) − I_g(X, t − Δt)|            (eq. 1)
///   X_s(t) = Σ_X X I_f(X, t) / Σ_X I_f(X, t)  when Σ_X I_f ≥ threshold, else X_s(t − Δt)   (eq. 2)
///   V_s(t) = |dX_s/dt|, by the finite difference over the frame stamps                      (eq. 3)
///
/// Pixel coordinates: x right, y down, pixel (i, j) centred at (i, j). Differences at or below
/// Params::noise_floor count as 0 (camera noise); the threshold is a mean difference per
/// pixel, so it does not depend on the image size. Beyond the paper, the difference image is
/// also split into up to Params::max_regions moving regions, tracked with stable ids and a
/// per-region velocity (px/s), so that a caller can pick the region whose motion correlates
/// with its arm when several things move (000 §IV-B, Table IV: a single centre of mass is
/// pulled between the arm and a waved ball).
///
/// One fused pass over the pixels computes grey, difference, mass and the moments (SIMD:
/// baseline, AVX2 or AVX-512, chosen at run time); after the first frame update() allocates
/// nothing.
class MotionSaliency {
 public:
  struct Params {
    /// Fresh point when Σ I_f ≥ min_mean_difference × (pixel count), grey levels per pixel.
    double min_mean_difference = 0.1;
    /// Differences ≤ noise_floor are set to 0, grey levels in [0, 254] (0: eq. 1 unchanged).
    int noise_floor = 10;
    /// At most this many tracked regions, K in [0, 256] (0: no regions).
    int max_regions = 4;
    /// An 8×8 cell moves when its mean I_f ≥ this, grey levels (> 0).
    double region_cell_mean = 2.0;
    /// Moving cells up to 2 · region_link empty cells apart are one region, in [0, 100].
    int region_link = 2;
    /// Regions of fewer moving cells are ignored, ≥ 1.
    int region_min_cells = 2;
    /// Largest distance between a region's predicted and measured centre for it to keep its
    /// id, px (> 0).
    double region_gate = 40.0;
    /// Frames a region may go unseen (stopped, occluded) and keep its id, ≥ 0.
    int region_hold_frames = 5;

    /// \throws InvalidArgument naming the offending field.
    void validate() const;
  };

  MotionSaliency();
  explicit MotionSaliency(const Params& params);
  // Movable, not copyable: the image buffers would be shared (cv::Mat copies are shallow).
  MotionSaliency(const MotionSaliency&) = delete;
  MotionSaliency& operator=(const MotionSaliency&) = delete;
  MotionSaliency(MotionSaliency&&) = default;
  MotionSaliency& operator=(MotionSaliency&&) = default;
  ~MotionSaliency() = default;

  /// Processes one frame. The first frame (after construction or reset()) only stores its
  /// grey image: no fresh point, zero mass. Later frames must have the first frame's size.
  /// \param frame BGR CV_8UC3.
  /// \param stamp its time, s: finite and at least 1e-9 s after the previous frame's.
  /// \returns the result, valid until the next update() or reset() (copies are deep, or use
  /// the overload below).
  /// \throws InvalidArgument on an empty, non-CV_8UC3 or differently sized frame, a
  /// non-finite stamp, or a stamp less than 1e-9 s after the previous one.
  const SaliencyResult& update(const cv::Mat& frame, double stamp);

  /// The same, written into the caller-owned `out` (its region vector is reused: no allocation
  /// once it has held max_regions regions).
  /// \throws InvalidArgument as update(); `out` is then unchanged.
  void update(const cv::Mat& frame, double stamp, SaliencyResult& out) { out = update(frame, stamp); }

  /// The last result (default-constructed before the first update()).
  [[nodiscard]] const SaliencyResult& result() const { return result_; }

  /// I_f of the last frame, CV_8UC1 (zero after the first frame; empty before any); a view of
  /// the saliency's buffer, overwritten by the next update().
  [[nodiscard]] const cv::Mat& difference() const { return diff_; }

  /// I_g of the last frame, CV_8UC1 (empty before the first frame); overwritten by the update
  /// after next (the two grey images alternate).
  [[nodiscard]] const cv::Mat& gray() const { return gray_[current_]; }

  /// Cell moments of the last frame (see detail::MotionCells).
  [[nodiscard]] const detail::MotionCells& cells() const { return cells_; }

  [[nodiscard]] const Params& params() const { return params_; }

  /// Forgets the previous frame, the salient point and the regions; the next frame may have
  /// any size. Region ids continue to increase.
  void reset();

 private:
  struct Component {
    double mass = 0.0;
    double sx = 0.0;
    double sy = 0.0;
    int cells = 0;
    int c0 = 0, r0 = 0, c1 = 0, r1 = 0;  // cell bounds, inclusive
  };
  struct Pair {
    double distance = 0.0;
    int track = 0;
    int component = 0;
  };

  void find_components();
  void track_regions(double dt);

  Params params_;
  detail::SimdPath path_;
  cv::Size size_;
  bool have_frame_ = false;
  int current_ = 0;
  cv::Mat gray_[2];
  cv::Mat diff_;
  detail::MotionCells cells_;
  detail::MotionScratch scratch_;
  SaliencyResult result_;
  int next_id_ = 1;
  // Region search buffers, sized on the first frame.
  std::vector<std::uint8_t> moving_, dilated_, linked_;
  std::vector<int> stack_;
  std::vector<Component> components_;  // the largest, at most max_regions, by decreasing mass
  std::vector<Pair> pairs_;
  std::vector<std::uint8_t> matched_;
};

}  // namespace sensorimotor
