#pragma once
/// \file
/// Anticipation features (002 Table 2): how well a blob agrees with the localisation and the
/// features predicted from the last observation and the motion made since.

#include <sensorimotor/bayes/blob_features.hpp>
#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace sensorimotor {

/// What the motion predicts for the tracked object, the same for every candidate blob of a frame.
///
/// Ego-cylinder coordinates (002 Fig. 1b): ρ the horizontal distance from the ground frame's z
/// axis (m), θ the azimuth (rad, counter-clockwise from the heading), ι the height (m).
struct Expectation {
  BlobFeatures last;                                 ///< F(k−1): the tracked blob at the last observation ζ̂
  Eigen::Vector3d predicted = Eigen::Vector3d::Zero();  ///< ζ̃ = (ρ, θ, ι), m, rad, m
  double last_distance = 1.0;                        ///< ζ̂_ρ, m, > 0
  double displacement_rho = 0.0;                     ///< m_ρ = ζ̃_ρ − ζ̂_ρ, m (ζ̂_ρ + m_ρ > 0)
  Eigen::Vector2d predicted_neck = Eigen::Vector2d::Zero();  ///< F̃4: neck posture (α, β) centring ζ̃, rad
};

/// Per candidate blob, what the caller's geometry says about it.
struct BlobCue {
  Eigen::Vector3d ego = Eigen::Vector3d::Zero();     ///< F1': the blob's centroid on the ego-cylinder ρ = ζ̂_ρ, (ρ, θ, ι)
  Eigen::Vector2d centring_neck = Eigen::Vector2d::Zero();  ///< F̌4: neck posture (α, β) that would centre the blob, rad
};

/// The weights σ of Table 2's F1, per ego component (ρ, θ, ι): 1/m, 1/rad, 1/m. The default
/// leaves out ρ (every blob is projected at ζ̂_ρ, so Δρ = m_ρ for all) and weighs one radian of
/// azimuth like one metre of height.
struct AnticipationParams {
  Eigen::Vector3d sigma{0.0, 1.0, 1.0};  ///< each in [0, 1e6]
  void validate() const {
    constexpr const char* fn = "AnticipationParams::validate";
    for (int i = 0; i < 3; ++i) check::in_range(sigma[i], 0.0, 1e6, fn, "sigma");
  }
};

/// The five anticipation features of Table 2, in order F1 … F5.
using AnticipationVector = Eigen::Matrix<double, 5, 1>;

/// Table 2 for one blob:
///   F1 = |σ ⊙ (F1' − ζ̃)|                 weighted Euclidean distance, Δθ wrapped to (−π, π]
///   F2 = |1 − F2 / (F2(k−1) (ζ̂_ρ / (ζ̂_ρ + m_ρ))²)|  area against the area the motion predicts
///   F3 = |F3(k) − F3(k−1)|               aspect change
///   F4 = |F̌4 − F̃4|                       Euclidean, rad
///   F5 = Σ_{i ∈ {left, right, up, down}} δ(F5(k−1)_i, F5_i)   agreeing topology bits, 0 … 4
/// Reading of F2 (the printed fraction is garbled): an object's image area goes as the inverse
/// square of its distance, so the area expected after the motion is F2(k−1) (ζ̂_ρ / (ζ̂_ρ + m_ρ))²;
/// F2 is the relative departure from it, unsigned like F1, F3 and F4 (0 = as anticipated).
/// No allocation.
/// \throws InvalidArgument on a non-finite input, last_distance <= 0, ζ̂_ρ + m_ρ <= 0, a last
/// area <= 0 or invalid params.
inline AnticipationVector anticipation_features(const BlobFeatures& blob, const BlobCue& cue, const Expectation& e,
                                                const AnticipationParams& params = {}) {
  constexpr const char* fn = "anticipation_features";
  params.validate();
  check::finite(cue.ego, fn, "cue.ego");
  check::finite(cue.centring_neck, fn, "cue.centring_neck");
  check::finite(e.predicted, fn, "expectation.predicted");
  check::finite(e.predicted_neck, fn, "expectation.predicted_neck");
  check::positive(e.last_distance, fn, "expectation.last_distance");
  check::finite(e.displacement_rho, fn, "expectation.displacement_rho");
  const double next_distance = e.last_distance + e.displacement_rho;
  if (!(next_distance > 0.0)) {
    check::fail(fn, "expectation.displacement_rho", "must keep ζ̂_ρ + m_ρ > 0", check::to_text(e.displacement_rho));
  }
  check::positive(e.last.area, fn, "expectation.last.area");
  check::non_negative(blob.area, fn, "blob.area");
  check::non_negative(blob.aspect, fn, "blob.aspect");
  check::non_negative(e.last.aspect, fn, "expectation.last.aspect");

  AnticipationVector f;
  Eigen::Vector3d d = cue.ego - e.predicted;
  d[1] = std::remainder(d[1], 2.0 * 3.14159265358979323846);  // Δθ in [−π, π]
  f[0] = params.sigma.cwiseProduct(d).norm();
  const double ratio = e.last_distance / next_distance;
  const double expected_area = e.last.area * ratio * ratio;
  f[1] = expected_area > 0.0 ? std::abs(1.0 - blob.area / expected_area) : 0.0;
  f[2] = std::abs(blob.aspect - e.last.aspect);
  f[3] = (cue.centring_neck - e.predicted_neck).norm();
  const unsigned agree = ~static_cast<unsigned>(blob.topology ^ e.last.topology) & 0xFu;
  f[4] = static_cast<double>((agree & 1u) + ((agree >> 1) & 1u) + ((agree >> 2) & 1u) + ((agree >> 3) & 1u));
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(f[i])) {  // finite inputs near 1e308 can overflow a difference or a ratio
      check::fail(fn, "blob", "must give finite features", "F" + std::to_string(i + 1) + " = " + check::to_text(f[i]));
    }
  }
  return f;
}

}  // namespace sensorimotor
