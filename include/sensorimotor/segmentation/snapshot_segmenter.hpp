#pragma once
/// \file
/// Bayesian figure/ground segmentation of a held object by per-pixel EM (001 §III, eq. 12–22).

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>
#include <sensorimotor/segmentation/smoothing.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace sensorimotor {

/// Prior (mixture) probabilities ω of the four processes of eq. (16); they sum to 1.
struct MixtureWeights {
  double background = 0.5;  ///< ω_b
  double hand = 0.1;        ///< ω_h
  double object = 0.3;      ///< ω_o
  double outlier = 0.1;     ///< ω_t
};

/// A spatial Gaussian of the object (eq. 15), px: where the EM of one frame starts.
struct ObjectPrior {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();            ///< ū, px (x right, y down)
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  ///< Σ̄, px², symmetric positive definite
};

/// What SnapshotSegmenter::segment() finds in one frame. Copies are deep (DeepMat images).
struct Segmentation {
  /// P(Θ_o | I_u, u) of eq. (19) at the final parameters, CV_32F of the frame's size, in [0, 1];
  /// 0 at excluded pixels.
  DeepMat probability;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();            ///< ū of eq. (20), px
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  ///< Σ̄ of eq. (21), px²
  MixtureWeights weights;         ///< ω after the last M-step (eq. 22; the initial ones when not estimated)
  int iterations = 0;             ///< EM iterations (M-steps) run
  bool converged = false;         ///< the parameters settled within Params::tolerance
  /// The object kept at least Params::min_object_mass px of responsibility. When false, mean
  /// and covariance are the last ones it had (or the start) and the window is still drawn.
  bool found = false;
  double object_mass = 0.0;       ///< Σ_u P(Θ_o | I_u, u), px
  long long pixels = 0;           ///< pixels used, n (not excluded)
  /// The enclosing ellipse: the k-σ ellipse of (ū, Σ̄), k = Params::ellipse_scale; size is the
  /// full axes 2k√λ₁ × 2k√λ₂ (λ₁ >= λ₂ the eigenvalues of Σ̄), angle (degrees, from x toward y)
  /// the major axis, in (−90, 90].
  cv::RotatedRect ellipse;
  /// Mean of P(Θ_o | I_u, u) over the non-excluded pixels inside the ellipse, in [0, 1]: near 1
  /// when the object fills its ellipse solidly, lower for holes or a spread-out label.
  double fill = 0.0;
  /// The object warped into a constant window (Params::window_size, Fig. 5): the ellipse's
  /// centre at the window's centre, its major axis along the window's x axis, scaled by the
  /// same factor along both axes so that the ellipse just fits; each pixel is the frame's
  /// colour times P(Θ_o | I_u, u) (bilinear), CV_8UC3. Scale and in-plane rotation cancel (up
  /// to a half turn: the major axis points to +x in the frame).
  DeepMat window;
  /// P(Θ_o | I_u, u) warped likewise, CV_32F.
  DeepMat window_probability;
  /// L of eq. (18) at every E-step, nats, when Params::record_likelihood: entry k at the
  /// parameters after k M-steps (iterations + 1 entries). Empty otherwise.
  std::vector<double> negative_log_likelihood;
};

/// Figure/ground segmentation of an object held by the robot, from 001 §III: every pixel u
/// stems from one of four processes Θ = {Θ_b, Θ_h, Θ_o, Θ_t} — the still background
/// (BackgroundModel, eq. 12–13), the hand (ColorGmm, eq. 14), the unknown object, whose
/// colour is not modelled but whose position is a Gaussian {ū, Σ̄} (eq. 15), and an outlier
/// of constant probability (the rest of the arm, anything unexpected):
///
///   P(I_u, u | Θ) = ω_b P(I_u, D_u, u | Θ_b) + ω_h P(I_u | Θ_h) + ω_o P(u | Θ_o) + ω_t P(Θ_t)   (eq. 16)
///
/// EM maximises Π_u P(I_u, u | Θ) (eq. 17), i.e. minimises L = −Σ_u log P(I_u, u | Θ) (eq. 18):
///
///   E: P(Θ_x | I_u, u) = ω_x p_x(u) / Σ_y ω_y p_y(u)                                   (eq. 19)
///   M: ū = Σ_u r_u u / Σ_u r_u,  Σ̄ = Σ_u r_u (u − ū)(u − ū)ᵀ / Σ_u r_u,  r_u = P(Θ_o | I_u, u)   (eq. 20–21)
///      ω_x = (1/n) Σ_u P(Θ_x | I_u, u)   (optional)                                     (eq. 22)
///
/// Readings chosen (the paper is ambiguous; docs/segmentation.md):
/// - Eq. (20)–(21) print the weights P(u | Θ_b); the M-step of the object's Gaussian must use
///   the object responsibilities r_u = P(Θ_o | I_u, u), as here.
/// - The four terms of eq. (16) are densities over different spaces (colour, position or
///   nothing). Each is read as a joint density over (colour, position), the missing factor
///   uniform: colour uniform over [0, 256)³, position uniform over the image's N pixels, and
///   the outlier uniform over both times Params::outlier_density. Dividing by the joint
///   uniform density 1 / (256³ N) gives the ratios the EM uses:
///     ℓ_b = 256³ p(I_u | Θ_b1) [D_max p(D_u | Θ_b2)],  ℓ_h = 256³ p(I_u | Θ_h),
///     ℓ_o = N p(u | Θ_o),  ℓ_t = outlier_density,
///   and L = n log(256³ N) − Σ_u log Σ_x ω_x ℓ_x(u). The disparity factor applies where both
///   the model and the frame have a disparity (other processes: uniform on [0, D_max)).
/// - Eq. (12) and (14) print 2π for the 3-D normaliser (2π)^{3/2}.
/// - Pixel u has coordinates (x, y) of its centre, x right, y down, (0, 0) the top-left pixel.
/// - Log-ratios are clamped to [−60, 60] (no float underflow or denormals; a process 26
///   orders of magnitude below the outlier changes nothing).
///
/// Beyond the paper (Params::hand_border, off by default): after smoothing, the pixels on the
/// hand's outline blend skin with the background behind them, so they fit neither eq. (12)
/// nor eq. (14) and, being near the object, would be labelled object. The hand process gets
/// a border term: a colour drawn uniformly on the segment from Ī_u to the hand's mean colour
/// h̄ = Σ_k ω_k Ī_k, blurred by an isotropic σ_m:
///     p(I_u | Θ_h) = (1 − β) eq. (14) + β |h̄ − Ī_u|⁻¹ (2π σ_m²)⁻¹ exp(−|r_u|² / 2σ_m²),
/// r_u the residual of I_u − Ī_u off the segment (its nearest point, α clamped to [0, 1]).
///
/// Beyond the paper (Params::refine_outline, off by default): the object's outline. The
/// optics and the smoothing blend a pixel just outside the object with the object's colour,
/// I_u ≈ α O + (1 − α) Ī_u with α up to ½; it fits eq. (12) badly and lies inside the object's
/// Gaussian, so eq. (19) labels it object: a ring 1–2 px wide around every object. After the
/// final E-step, each pixel u of the label L = {P(Θ_o | I_u, u) > ½} whose 5 × 5 neighbourhood
/// is not all in L is tested as such a mixed pixel:
///     O_u = mean raw colour of the interior pixels of L (5 × 5 neighbourhood all in L) within
///           the (2r + 1)² window of u, r = Params::outline_radius (no test when there is none),
///     d = O_u − Ī_u,  α = (I_u − Ī_u)·d / |d|²,  ρ = I_u − Ī_u − α d   (I_u the smoothed colour),
/// and when |d| >= 10 grey levels, α < ½ and |ρ|² <= τ² |d|² + 10², τ = Params::outline_tolerance,
/// the pixel is nearer the background than the object on the segment between them: its
/// P(Θ_o | I_u, u) is set to 0 and object_mass and fill lose its share. A pixel whose colour
/// is off that segment (a texture of the object at its edge) keeps its label. Pixels beyond
/// the image count as outside L. responsibilities() stays eq. (19) alone.
///
/// Beyond the paper (Params::track_gain, off by default): a global lighting gain. The model of
/// eq. (12) is learned in one light; when the light drifts by a few per cent, a bright
/// background pixel leaves its Gaussian (4 % of 220 grey levels is 3σ at the default variance
/// floor) and, inside the object's Gaussian, is labelled object. With track_gain, eq. (12) is
/// read at the mean g Ī_u (Σ_u unchanged), and after each frame g is re-estimated by least
/// squares over the pixels that fit it, m_u = |L_u⁻¹ (I_u − g Ī_u)|² <= 16, not excluded:
///     g ← Σ_u I_u·Ī_u / Σ_u Ī_u·Ī_u   (I_u the smoothed colour),
/// clamped to [0.5, 2] and kept when fewer than max(100, 5 % of the valid pixels) fit. The
/// estimate of one frame is used by the next (the light drifts over seconds); it starts at 1
/// and reset() sets it back to 1.
///
/// Beyond the paper (Params::em_subsample = s > 1, off by default): the EM iterations read the
/// grid G_s of every s-th pixel of every s-th row (x, y both multiples of s, ℓ_b and ℓ_h copied
/// there once per frame) instead of every pixel: eq. (19)–(21) over G_s, eq. (22) with n the
/// valid pixels of G_s, the object lost when s² Σ_{G_s} r_u < min_object_mass, and the
/// likelihood entries of those iterations s² times G_s's L. The moments of eq. (20)–(21) are
/// sample estimates over n / s² pixels (for an object of thousands of pixels their error is far
/// below a pixel); the final E-step at the returned parameters reads every pixel, so the
/// probability image, object_mass and fill are eq. (19) at every pixel. It divides the EM's
/// memory traffic by about s². When G_s holds no valid pixel (all excluded), the iterations
/// read every pixel.
///
/// The background and hand ratios do not depend on the EM's parameters, so they are computed
/// once per frame, in one vectorised pass fused with the smoothing (the paper's trick for
/// 30 Hz); each EM iteration is then one vectorised pass over two float planes. Pixels in the
/// excluded mask (e.g. the arm, projected from proprioception) are left out of every sum.
/// The object's Gaussian starts from the prior given to segment(), else (Params::track) from
/// the previous frame's result with σ grown by Params::track_inflation, else at the image
/// centre with σ = Params::initial_extent × (width, height). After the first frame, segment()
/// allocates nothing. Copies are deep.
class SnapshotSegmenter {
 public:
  struct Params {
    /// ω at the start of the first frame (then the previous frame's when tracking); each in
    /// (0, 1), summing to 1 within 1e-6.
    MixtureWeights initial_weights;
    /// Re-estimate ω by eq. (22) at every M-step (else ω stays as started).
    bool estimate_weights = true;
    /// P(Θ_t) as a multiple of the uniform density over colour and position, in [1e-6, 1e6].
    double outlier_density = 1.0;
    /// Beyond the paper: β, the share of the hand process given to the hand's border (mixed
    /// pixels whose colour lies between the hand's mean colour and the background mean Ī_u
    /// behind it), in [0, 1); 0 (the default) gives eq. (14) alone. See the class: it keeps
    /// the hand's outline out of the object, but an object whose colours lie between skin and
    /// the background behind it (a beige box) is then partly taken for the hand.
    double hand_border = 0.0;
    /// σ_m of the border colours about that segment, grey levels, in [0.5, 100].
    double hand_border_sigma = 4.0;
    /// Beyond the paper: give the mixed pixels of the object's outline that lie nearer the
    /// background back to it (see the class). Off by default (eq. 19 alone).
    bool refine_outline = false;
    /// r of the (2r + 1)² window in which the outline test averages the object's colour, px,
    /// in [2, 16].
    int outline_radius = 4;
    /// τ of the outline test: how far off the segment Ī_u → O_u a mixed pixel's colour may lie,
    /// as a fraction of |O_u − Ī_u|, in [0, 1].
    double outline_tolerance = 0.35;
    /// Beyond the paper: track a global lighting gain g and read eq. (12) at g Ī_u (see the
    /// class). Off by default (eq. 12 alone).
    bool track_gain = false;
    /// σ of the initial object Gaussian as a fraction of the image width and height, in [0.01, 10].
    double initial_extent = 0.25;
    /// Start from the previous frame's object (when it was found) instead of the image centre.
    bool track = true;
    /// The previous frame's σ is multiplied by this when tracking, in [1, 10].
    double track_inflation = 1.5;
    /// EM iterations per frame, in [1, 1000].
    int max_iterations = 30;
    /// Beyond the paper: s, the EM iterations (eq. 19–22) read every s-th pixel of every s-th
    /// row (see the class); the final E-step, and so the probability image, object_mass and
    /// fill, reads every pixel. In [1, 4]; 1 (the default) is the paper.
    int em_subsample = 1;
    /// Converged when ū moves less than this and Σ̄ changes by less than 2 · tolerance · √λ₁
    /// (Frobenius norm; each σ by about `tolerance`), px, in [1e-6, 100]; and, when weights
    /// are estimated, no ω changes by more than 1e-3.
    double tolerance = 0.05;
    /// The object is lost below this responsibility mass, px, in [0, 1e9].
    double min_object_mass = 25.0;
    /// Smallest σ of the object Gaussian, px, in [0.1, 1e4].
    double min_extent = 1.0;
    /// k of the enclosing ellipse (Mahalanobis radius), in [0.1, 10]; 2 is the edge of a
    /// uniformly filled ellipse.
    double ellipse_scale = 2.0;
    /// Size of the warped window, px, each side in [8, 1024].
    cv::Size window_size{128, 128};
    /// Fill Segmentation::negative_log_likelihood (one log per pixel and iteration more).
    bool record_likelihood = false;
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };

  /// \param background a frozen model (copied: the segmenter holds its own).
  /// \param hand a non-empty hand colour model (copied).
  /// \throws InvalidArgument on invalid params, an unfrozen background model or an empty hand model.
  SnapshotSegmenter(BackgroundModel background, ColorGmm hand, const Params& params);
  SnapshotSegmenter(BackgroundModel background, ColorGmm hand)
      : SnapshotSegmenter(std::move(background), std::move(hand), Params{}) {}

  /// Segments one frame; the result is the segmenter's own, valid until the next call.
  /// \param frame     CV_8UC3 BGR of the background model's size (raw: it is smoothed here).
  /// \param disparity empty, or CV_32F of the frame's size, px (NaN, <= 0 or > BackgroundModel::max_disparity: none); only
  ///                  for a model learned with disparity.
  /// \param excluded  empty, or CV_8UC1 of the frame's size: non-zero pixels are left out.
  /// \param prior     where the object's Gaussian starts (overrides tracking).
  /// \throws InvalidArgument on an empty, mistyped or mis-sized image, disparity given to a
  ///         model without it, a prior that is not finite, beyond ±1e6 px, or whose covariance
  ///         is not symmetric positive definite with eigenvalues in [1e-6, 1e12].
  const Segmentation& segment(const cv::Mat& frame, const cv::Mat& disparity = cv::Mat(),
                              const cv::Mat& excluded = cv::Mat(),
                              const std::optional<ObjectPrior>& prior = std::nullopt);

  /// The same into a caller-owned result, reusing its buffers (no allocation once they have
  /// the sizes); later calls do not touch it. The segmenter's own result is left unchanged.
  void segment(const cv::Mat& frame, const cv::Mat& disparity, const cv::Mat& excluded,
               const std::optional<ObjectPrior>& prior, Segmentation& out);

  /// Forgets the previous frame: the next frame starts at the image centre (and, with
  /// Params::track_gain, at the lighting gain 1).
  void reset();

  /// The lighting gain g the next frame's eq. (12) is read at (Params::track_gain; always 1
  /// without it): 1 after construction and reset(), then each frame's estimate.
  [[nodiscard]] double gain() const { return gain_; }

  /// All four responsibilities P(Θ_x | I_u, u) of eq. (19) for the last frame, at the
  /// parameters of `at` (normally that frame's result): CV_32FC4 (background, hand, object,
  /// outlier) of the frame's size, summing to 1 at every pixel, zeros at excluded pixels.
  /// Computed in double from the last frame's ratios (a reference pass for pictures and
  /// checks, not for the per-frame loop: it allocates `out` when needed).
  /// \throws InvalidArgument when at's covariance is not positive definite or its weights
  ///         are not valid mixture weights.
  void responsibilities(const Segmentation& at, cv::Mat& out) const;

  /// The last result of segment() (the segmenter's own).
  [[nodiscard]] const Segmentation& result() const { return result_; }
  [[nodiscard]] const Params& params() const { return params_; }
  [[nodiscard]] const BackgroundModel& background() const { return background_; }
  [[nodiscard]] const ColorGmm& hand() const { return hand_; }
  [[nodiscard]] cv::Size size() const { return background_.size(); }

  /// ℓ_b and ℓ_h of the last frame (see the class): CV_32F views of the frame's size into the
  /// segmenter's planes (no copy), overwritten by the next segment(); −1 in ℓ_b marks an
  /// excluded pixel.
  [[nodiscard]] cv::Mat background_ratio() const;
  [[nodiscard]] cv::Mat hand_ratio() const;

  /// Chooses the compiled pass (tests and benchmarks compare them; default: the fastest).
  /// \throws InvalidArgument when the path is not available on this CPU.
  void set_simd(detail::SegmentationSimd path);

 private:
  void ensure_buffers();
  void run(const cv::Mat& frame, const cv::Mat& disparity, const cv::Mat& excluded,
           const std::optional<ObjectPrior>& prior, Segmentation& out);

  Params params_;
  BackgroundModel background_;
  ColorGmm hand_;
  detail::SegmentationSimd simd_;
  std::vector<float> hand_constants_;  // per component: mean (3), L⁻¹ (6), log scale
  std::vector<float> taps_;            // smoothing taps w_0..w_r
  Eigen::Vector3d border_mean_ = Eigen::Vector3d::Zero();  // h̄ = Σ_k ω_k Ī_k
  // Per-frame planes (rows of the model's stride): ℓ_b, ℓ_h; scratch rows of the fused pass.
  DeepMat ratios_, scratch_;
  // Params::em_subsample > 1: ℓ_b and ℓ_h at every s-th pixel of every s-th row.
  DeepMat grid_;
  int grid_width_ = 0, grid_height_ = 0, grid_stride_ = 0;
  // Params::refine_outline: L, its rows eroded by 5 px, and its 5 × 5 interior (frame size).
  std::vector<std::uint8_t> outline_label_, outline_rows_, outline_interior_;
  Segmentation result_;
  bool have_previous_ = false;
  double gain_ = 1.0;  // Params::track_gain
  Eigen::Vector2d previous_mean_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d previous_covariance_ = Eigen::Matrix2d::Identity();
  MixtureWeights previous_weights_;
};

}  // namespace sensorimotor
