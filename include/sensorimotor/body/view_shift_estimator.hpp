#pragma once
/// \file
/// The head's image shift J_x_qh, learned from the view's own motion while the head turns
/// (beyond 000; used by VisuomotorMemory::anticipate_compensated for Exp. 3(b)).

#include <sensorimotor/core/deep_mat.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/core/hal/hal.hpp>

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace sensorimotor {
namespace detail {

/// A 2-D DFT plan of OpenCV's (cv::hal::DFT2D) for one size and direction, made on first use,
/// so that a transform allocates nothing after it (cv::dft re-plans, and allocates, on every
/// call). Plans are not shared: a copy makes its own on first use.
class DftPlan {
 public:
  DftPlan() = default;
  DftPlan(const DftPlan& /*other*/) {}
  DftPlan& operator=(const DftPlan& other) {
    if (this != &other) plan_.release();
    return *this;
  }
  DftPlan(DftPlan&&) = default;
  DftPlan& operator=(DftPlan&&) = default;
  ~DftPlan() = default;

  /// dst = DFT(src) with CV_HAL_DFT_* `flags`; src and dst CV_32F of one size, allocated
  /// (1 or 2 channels as the flags need).
  void run(const cv::Mat& src, cv::Mat& dst, int flags);

 private:
  cv::Ptr<cv::hal::DFT2D> plan_;
  cv::Size size_;
  int flags_ = 0;
};

}  // namespace detail

/// Least-squares image Jacobian of a pan/tilt head, learned from how the whole view moves.
///
/// A head rotation Δq_h seen by a camera whose optical centre stays nearly on the rotation
/// axes translates the view, to first order, by
///   s ≈ J_x_qh Δq_h,   J_x_qh: 2 × n_h, px per posture unit (x right, y down),
/// the same for every pixel (−f per rad for a pan with focal length f px). For each pair of
/// consecutive observed frames I_1, I_2 whose head posture changed by |Δq_h| ≥ min_step, s
/// is measured by phase correlation on both frames reduced by `downscale`:
///   r = F⁻¹[ F(w I_2) F(w I_1)* / |F(w I_2) F(w I_1)*| ],   w a Hanning window,
/// whose peaks sit at the translations present in the view (I_2(x) = I_1(x − s)). The arm
/// or a person moving across the view makes a peak of its own, often the highest (its edges
/// are strong and the window favours the centre), so the `peaks` highest peaks are
/// candidates, each refined to sub-pixel along x and y from its larger neighbour r_1 by
/// |δ| = r_1 / (r_1 + r_0) (the peak of a pure shift is a sampled Dirichlet kernel),
/// and the one that explains most of the view wins: the largest fraction of the overlap
/// where |I_2(x) − I_1(x − round(s))| ≤ match_tolerance. A pair whose winner explains less
/// than min_agreement of the view (no dominant translation) is skipped. Over the kept pairs,
///   J_x_qh = (Σ s Δq_hᵀ) (Σ Δq_h Δq_hᵀ)⁻¹,
/// kept as running sums (constant memory). jacobian() is empty until min_pairs pairs were
/// kept and every direction of the head moved: λ_min(Σ Δq_h Δq_hᵀ) ≥ min_step².
///
/// The model ignores parallax and lens distortion; it is exact for a view that slides over a
/// planar scene (the testbed). The frames are zero-padded to cv::getOptimalDFTSize and
/// transformed as real images (CCS-packed spectra); consecutive kept pairs share a frame, whose
/// spectrum is kept, so a pair costs one forward and one inverse DFT (0.81 ms at 320×240,
/// BM_ViewShiftPair); the candidates come from one pass over r (the k-th peak lies among its
/// 25 (k − 1) + 1 largest values), and the agreement is counted on every other row.
/// downscale = 1 by default: on the testbed with the arm moving,
/// 2 or 4 left J_x_qh 6–10 % off (the arm's peak is no longer told apart), 1 within 0.2 %.
/// Units: s px of the full frame; Δq_h posture units (rad on the testbed).
///
/// Copies are deep: a copy keeps its own previous frame and sums, so feeding one does not
/// change what the other measures. After the first kept pair of a frame size observe()
/// allocates nothing.
class ViewShiftEstimator {
 public:
  struct Params {
    int downscale = 1;              ///< frames are reduced by this factor (INTER_AREA) before correlating (>= 1)
    double min_step = 0.01;         ///< pairs with |Δq_h| below this (or above 1e100) are skipped, posture units (> 0)
    int peaks = 4;                  ///< candidate peaks of r (>= 1)
    double match_tolerance = 12.0;  ///< grey levels for a pixel to agree with a shift (>= 0)
    double min_agreement = 0.5;     ///< fraction of the overlap the winner must explain, [0, 1]
    std::size_t min_pairs = 10;     ///< kept pairs before jacobian() answers (>= 1)
    /// \throws InvalidArgument naming the offending field.
    void validate() const;
  };

  /// Most head joints (Σ Δq_h Δq_hᵀ is head_joints² doubles).
  static constexpr Eigen::Index max_head_joints = 1000;

  /// Default parameters.
  /// \throws InvalidArgument when head_joints is outside [1, max_head_joints].
  explicit ViewShiftEstimator(Eigen::Index head_joints);
  /// \throws InvalidArgument when head_joints is outside [1, max_head_joints] or `params` is invalid.
  ViewShiftEstimator(Eigen::Index head_joints, const Params& params);

  /// One frame and the head posture read at its time. The first frame (and the first after
  /// forget_frame()) only opens a pair.
  /// \param gray CV_8UC1, every frame of one size, at least 8×8 px after the downscale.
  /// \param q_h head posture, head_joints elements, finite.
  /// \returns true when this frame closed a pair that was kept.
  /// \throws InvalidArgument on a bad image, a size change, or a bad posture.
  bool observe(const cv::Mat& gray, const Eigen::VectorXd& q_h);

  /// Whether frames of `size` can be correlated: at least 8×8 px after the downscale.
  [[nodiscard]] bool fits(cv::Size size) const;

  /// J_x_qh, 2 × head_joints, px per posture unit; empty until enough pairs (see the class).
  [[nodiscard]] std::optional<Eigen::MatrixXd> jacobian() const;

  /// The view shift s (px) measured by the last kept pair, and the fraction of its overlap
  /// it explained.
  [[nodiscard]] cv::Point2d last_shift() const { return last_shift_; }
  [[nodiscard]] double last_agreement() const { return last_agreement_; }
  [[nodiscard]] std::size_t pairs() const { return pairs_; }
  [[nodiscard]] Eigen::Index head_joints() const { return head_joints_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// The next frame opens a new pair; what was learned is kept.
  void forget_frame();
  /// Forgets the frame and everything learned.
  void reset();

 private:
  Eigen::Index head_joints_;
  Params params_;
  DeepMat previous_;  // last frame, full size, CV_8UC1
  Eigen::VectorXd previous_q_, dq_;
  bool has_previous_ = false;
  bool has_spectrum_ = false;  // spectrum_[0] and small_[0] are those of previous_
  DeepMat small_[2], float_, window_, spectrum_[2], cross_, surface_;
  std::vector<std::pair<float, int>> candidates_;  // the largest values of surface_ (value, raster index)
  std::vector<cv::Point> picked_;                  // the peaks found
  detail::DftPlan forward_, inverse_;
  Eigen::MatrixXd sum_sq_;  // Σ s Δqᵀ, 2 × n_h
  Eigen::MatrixXd sum_qq_;  // Σ Δq Δqᵀ, n_h × n_h
  std::size_t pairs_ = 0;
  cv::Point2d last_shift_;
  double last_agreement_ = 0.0;
};

}  // namespace sensorimotor
