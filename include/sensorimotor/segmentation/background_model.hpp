#pragma once
/// \file
/// Per-pixel Gaussian model of a still background: colour (001 eq. 12) and disparity (eq. 13).

#include <sensorimotor/core/deep_mat.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace sensorimotor {

class SnapshotSegmenter;

/// How much of the per-pixel colour covariance Σ_u is kept.
enum class CovarianceMode {
  full,      ///< the 3×3 covariance of eq. (12)
  diagonal,  ///< its diagonal only (channels independent)
};

/// Per-pixel background model of 001 §III: a colour Gaussian {Ī_u, Σ_u} at every pixel u
/// (eq. 12) and, when disparity images are given, a disparity Gaussian {D̄_u, σ_D²} with σ_D a
/// constant (eq. 13), learned from a stream of frames of the still background (the paper:
/// about 10 s just before the object is brought into view).
///
///   p(I_u | Θ_b1) = (2π)^{−3/2} det(Σ_u)^{−1/2} exp(−½ (I_u − Ī_u)ᵀ Σ_u⁻¹ (I_u − Ī_u))   (eq. 12)
///   p(D_u | Θ_b2) = (2π σ_D²)^{−1/2} exp(−(D_u − D̄_u)² / 2σ_D²)                         (eq. 13)
///
/// Eq. (12) prints the normaliser 2π√det Σ; for a 3-D colour it is (2π)^{3/2}√det Σ, which this
/// class uses. Colours are the frame's BGR grey levels after smooth_bgr() with
/// Params::smoothing_sigma (the paper: smoothing is essential), as floats. Ī_u and Σ_u are the
/// sample mean and the maximum-likelihood covariance (divided by the frame count n, not n − 1)
/// of the smoothed colours; Σ_u is then floored: its eigenvalues are raised to at least
/// Params::variance_floor and kMinEigenvalueRatio times the largest (diagonal mode: each
/// variance to the floor). D̄_u is the mean of the valid
/// disparities seen at u; a pixel where fewer than Params::min_disparity_fraction of the
/// frames had one keeps no disparity model (NaN). Disparity images are CV_32F, px; a NaN, a
/// value <= 0 or above max_disparity (1e6 px, an infinity included) means no disparity there.
///
/// Use: add() frames (each with or without a disparity image, but the same choice for all),
/// then freeze(); a frozen model is what SnapshotSegmenter reads. reset() starts a new one
/// (001: background models are needed only for short periods and can be learned anew).
/// Copies are deep.
class BackgroundModel {
 public:
  /// Full mode: Σ_u's eigenvalues are raised to at least this fraction of its largest too, so
  /// that Σ_u stays positive definite once stored in float.
  static constexpr double kMinEigenvalueRatio = 1e-5;

  struct Params {
    /// σ of the smoothing applied to every frame, px, in [0, kMaxSmoothingSigma] (0: none).
    /// The paper asks for significant smoothing without a value; 1 px keeps object edges
    /// within about a pixel (docs/segmentation.md: larger σ blurs the edges into the object).
    double smoothing_sigma = 1.0;
    /// Full 3×3 Σ_u (eq. 12) or its diagonal.
    CovarianceMode covariance = CovarianceMode::full;
    /// Smallest eigenvalue of Σ_u, grey levels², in [1e-3, 1e4]. Smoothing leaves little
    /// sensor noise, so the floor sets how far a background colour may drift (lighting).
    double variance_floor = 9.0;
    /// σ_D of eq. (13), px, in [1e-3, 1e3].
    double disparity_sigma = 1.0;
    /// The other processes' disparity is uniform on [0, disparity_range) px, which makes
    /// eq. (13) a density ratio comparable with them; > 0, <= 1e6.
    double disparity_range = 128.0;
    /// A pixel keeps a disparity model when at least this fraction of the frames had a valid
    /// disparity there, in (0, 1].
    double min_disparity_fraction = 0.5;
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };

  /// Largest width × height of a model (2560 × 1600); the learning sums take 80 bytes a pixel.
  static constexpr long long max_pixels = 1LL << 22;
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;
  /// Largest valid disparity, px: larger values (and NaN, <= 0) count as no disparity.
  static constexpr double max_disparity = 1e6;
  /// Largest |grey level| log_likelihood() takes (the quadratic form of a colour near DBL_MAX
  /// overflows); the stored means are bounded the same way.
  static constexpr double max_colour = 1e4;

  /// Default parameters.
  BackgroundModel();
  /// \throws InvalidArgument when `params` is invalid.
  explicit BackgroundModel(const Params& params);

  /// Adds one frame of the still background. The first frame fixes the size and whether
  /// disparity is modelled. Allocates the learning sums on the first frame only.
  /// \throws InvalidArgument when the model is frozen, frame is empty or not CV_8UC3, has more
  ///         than max_pixels pixels or another size than the first, disparity is not CV_32F of
  ///         the frame's size, or is given (or missing) unlike the first frame.
  void add(const cv::Mat& frame, const cv::Mat& disparity = cv::Mat());

  /// Ends learning: computes Ī_u, the floored Σ_u and D̄_u, and releases the learning sums.
  /// \throws InvalidArgument when fewer than 2 frames were added or the model is frozen.
  void freeze();

  /// Forgets everything (frames, size, the frozen model); parameters are kept.
  void reset();

  [[nodiscard]] bool frozen() const { return frozen_; }
  /// Frames added since construction or reset().
  [[nodiscard]] std::size_t frames() const { return frames_; }
  /// Image size, px (empty before the first frame).
  [[nodiscard]] cv::Size size() const { return size_; }
  /// True when disparity is modelled (the frames came with disparity images).
  [[nodiscard]] bool has_disparity() const { return has_disparity_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// Ī_u: CV_32FC3 (B, G, R), grey levels. Empty unless frozen.
  [[nodiscard]] const cv::Mat& mean() const { return mean_; }
  /// Σ_u after the floor: CV_32FC(6), the upper triangle (bb, bg, br, gg, gr, rr), grey
  /// levels² (off-diagonal zero in diagonal mode). Empty unless frozen.
  [[nodiscard]] const cv::Mat& covariance() const { return covariance_; }
  /// D̄_u: CV_32F, px, NaN where the pixel has no disparity model. Empty unless frozen with
  /// disparity.
  [[nodiscard]] const cv::Mat& disparity_mean() const { return disparity_mean_; }

  /// log p(I_u, D_u | Θ_b) = log p(I_u | Θ_b1) + log p(D_u | Θ_b2) of eq. (12)–(13) at pixel
  /// (x, y), in log of 1 / (grey level³ · px): a reference evaluation in double, from the
  /// stored mean and covariance. `bgr` is an already smoothed colour; the disparity term is
  /// added only where both the model and `disparity` (NaN, <= 0 or > max_disparity: none) have one.
  /// \throws InvalidArgument when the model is not frozen, (x, y) lies outside it, or bgr is
  ///         not finite and within ±max_colour grey levels.
  [[nodiscard]] double log_likelihood(int x, int y, const cv::Vec3d& bgr, double disparity = -1.0) const;

  /// Writes the frozen model through cv::FileStorage (YAML, JSON or XML by the extension,
  /// optionally + .gz), with `format: sensorimotor.BackgroundModel` and `version: 1`.
  /// Floats round-trip bit for bit.
  /// \throws InvalidArgument when the model is not frozen or the file cannot be written.
  void save(const std::string& path) const;

  /// Reads a file written by save().
  /// \throws InvalidArgument when the file cannot be read, is not a background model, has
  ///         another version, or holds a missing, mistyped or out-of-range field (a size
  ///         beyond max_pixels, a matrix of another size or type, a covariance that is not
  ///         positive definite, a non-finite mean).
  [[nodiscard]] static BackgroundModel load(const std::string& path);

 private:
  friend class SnapshotSegmenter;
  void build_planes();

  Params params_;
  bool frozen_ = false;
  bool has_disparity_ = false;
  std::size_t frames_ = 0;
  cv::Size size_;
  std::vector<float> taps_;  // smoothing taps w_0 … w_r
  // Learning sums (double): Σ I (3 channels), Σ I Iᵀ (6), count and Σ of valid disparities.
  DeepMat sum_, sum_sq_, disparity_count_, disparity_sum_;
  DeepMat smoothed_, smooth_scratch_;  // scratch of add(): the smoothed frame (CV_32FC3), the smoothing rows
  DeepMat mean_, covariance_, disparity_mean_;
  // The segmenter's kernel planes, height rows of `stride_` floats each (width rounded up to
  // 16): Ī_u (B, G, R); the inverse Cholesky factor Σ_u⁻¹ᐟ² = L⁻¹ (Σ_u = L Lᵀ, L lower
  // triangular) as l00, l10, l11, l20, l21, l22; the log-normaliser
  // log 256³ − 1.5 log 2π − ½ log det Σ_u; then D̄_u (NaN: none).
  DeepMat planes_;
  int stride_ = 0;
};

}  // namespace sensorimotor
