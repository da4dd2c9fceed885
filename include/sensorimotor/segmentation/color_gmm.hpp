#pragma once
/// \file
/// Gaussian mixture model of a colour distribution: the hand model of 001 eq. (14).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sensorimotor {

class SnapshotSegmenter;

/// A K-component Gaussian mixture over BGR colours, the hand's appearance of 001 eq. (14):
///
///   p(I | Θ_h) = Σ_k ω_k (2π)^{−3/2} det(Σ_k)^{−1/2} exp(−½ (I − Ī_k)ᵀ Σ_k⁻¹ (I − Ī_k)),  Σ_k ω_k = 1.
///
/// Eq. (14) prints the normaliser 2π√det Σ_k; for a 3-D colour it is (2π)^{3/2}√det Σ_k, which
/// this class uses. Colours are BGR grey levels (floats; the segmenter feeds it smoothed
/// frames, see smooth_bgr()). fit() is a seeded EM of our own (no opencv_ml): k-means++ seeds
/// drawn with std::mt19937_64, then EM with full covariances whose eigenvalues are floored
/// (Params::variance_floor), until the mean log-likelihood per sample improves by less than
/// Params::tolerance. Same samples and seed, same model, on every standard library. An empty
/// (default-constructed) model has no components. Copies are deep (plain values).
class ColorGmm {
 public:
  /// One mixture component.
  struct Component {
    double weight = 0.0;                                   ///< ω_k, > 0; the weights sum to 1
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();        ///< Ī_k, BGR grey levels
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< Σ_k, grey levels², symmetric positive definite
  };

  struct Params {
    int components = 3;          ///< K, in [1, max_components]
    int max_iterations = 200;    ///< EM iterations, in [1, 10000]
    double tolerance = 1e-7;     ///< stop when the mean log-likelihood gains less, nats per sample, in [0, 1]
    double variance_floor = 4.0; ///< smallest eigenvalue of each Σ_k, grey levels², in [1e-3, 1e4]
    std::size_t max_samples = 20000;  ///< fit on at most this many samples (a seeded subset; at least `components`), in [1, 1e7]
    std::uint64_t seed = 1;      ///< seeds the k-means++ draws and the subset
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };

  /// How a fit went.
  struct FitReport {
    int iterations = 0;              ///< EM iterations run
    bool converged = false;          ///< the tolerance was met before max_iterations
    double mean_log_likelihood = 0;  ///< (1/N) Σ log p(I_i | Θ_h) on the samples fitted
    std::size_t samples = 0;         ///< N
  };

  static constexpr int max_components = 16;
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;

  /// The empty model (no components).
  ColorGmm() = default;
  /// A model from its components; weights are used as given (they must sum to 1 within 1e-6).
  /// \throws InvalidArgument when there are 0 or more than max_components components, a weight
  ///         is not in (0, 1], the weights do not sum to 1, a mean is not finite or beyond
  ///         ±1e4, or a covariance is not finite, symmetric (1e-9 relative) and positive
  ///         definite with eigenvalues in [1e-6, 1e8].
  explicit ColorGmm(std::vector<Component> components);

  /// Fits the mixture to the colours of `image` (CV_8UC3 or CV_32FC3, BGR) where `mask`
  /// (CV_8UC1 of its size, empty = every pixel) is non-zero.
  /// \throws InvalidArgument on invalid params, an empty or mistyped image, a mask of another
  ///         size or type, a non-finite colour, or fewer selected pixels than components.
  [[nodiscard]] static ColorGmm fit(const cv::Mat& image, const cv::Mat& mask, const Params& params);
  [[nodiscard]] static ColorGmm fit(const cv::Mat& image, const cv::Mat& mask = cv::Mat()) {
    return fit(image, mask, Params{});
  }

  [[nodiscard]] bool empty() const { return components_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(components_.size()); }
  [[nodiscard]] const std::vector<Component>& components() const { return components_; }
  /// The last fit's report (zeros for a model made from components or loaded).
  [[nodiscard]] const FitReport& fit_report() const { return report_; }

  /// log p(I | Θ_h) of eq. (14), in log of 1 / grey level³, in double (log-sum-exp).
  /// \throws InvalidArgument when the model is empty or bgr is not finite.
  [[nodiscard]] double log_likelihood(const Eigen::Vector3d& bgr) const;

  /// log p(I_u | Θ_h) for every pixel of `image` (CV_8UC3 or CV_32FC3) into `out` (CV_32F,
  /// reallocated only when its size or type differs).
  /// \throws InvalidArgument when the model is empty, the image is empty or mistyped, holds a
  ///         colour that is not finite (CV_32FC3), or out shares pixels with image.
  void log_likelihood(const cv::Mat& image, cv::Mat& out) const;

  /// Writes the components through cv::FileStorage (YAML, JSON or XML by the extension),
  /// `format: sensorimotor.ColorGmm`, `version: 1`; doubles round-trip bit for bit.
  /// \throws InvalidArgument when the model is empty or the file cannot be written.
  void save(const std::string& path) const;

  /// Reads a file written by save().
  /// \throws InvalidArgument when the file cannot be read, is not a colour GMM, has another
  ///         version, or holds components the constructor rejects.
  [[nodiscard]] static ColorGmm load(const std::string& path);

 private:
  friend class SnapshotSegmenter;
  void precompute();

  std::vector<Component> components_;
  FitReport report_;
  // Per component: L⁻¹ (Σ_k = L Lᵀ) and log ω_k − 1.5 log 2π − ½ log det Σ_k.
  std::vector<Eigen::Matrix3d> inverse_factor_;
  std::vector<double> log_scale_;
};

}  // namespace sensorimotor
