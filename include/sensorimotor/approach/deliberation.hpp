#pragma once
/// \file
/// The local deliberation of 002 §4–5 (Fig. 3): act on the network's choice when it is
/// confident, otherwise pause and ask a remote helper; and the stop rule of the walk.

#include <sensorimotor/approach/ego.hpp>
#include <sensorimotor/bayes/blob_features.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/robot/camera.hpp>

#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>

namespace sensorimotor {

/// When the network's choice is acted on without help (002 §5: "a tolerance p_d > 0.2 and
/// p_o > 0.6 for the task reliability"). With `enabled` false every choice is acted on (the
/// paper's off-line runs: "the network was allowed to select the most likely blob … regardless
/// of the probability obtained").
struct DeliberationParams {
  bool enabled = true;
  double min_p_o = 0.6;  ///< in [0, 1]
  double min_p_d = 0.2;  ///< in [0, 1]
  void validate() const {
    check::in_range(min_p_o, 0.0, 1.0, "DeliberationParams::validate", "min_p_o");
    check::in_range(min_p_d, 0.0, 1.0, "DeliberationParams::validate", "min_p_d");
  }
};

/// True when `s` may be acted on without help: deliberation off, or p_o > min_p_o and p_d > min_p_d.
inline bool confident(const Selection& s, const DeliberationParams& p) {
  return !p.enabled || (s.p_o > p.min_p_o && s.p_d > p.min_p_d);
}

/// The stop rule of the walk (002 §5: stop "once all the components of the observed localization
/// error … were smaller than a given threshold": the radial distance ε_ρ = 0.05 m, the azimuth
/// ε_θ = 0.04 rad, the orientation ε_φ = 0.1 rad).
///
/// Reading: the components named are those of the localisation, so the rule compares ζ̂ with the
/// desired ζ*: |ρ̂ − ρ*| < ε_ρ, |θ̂ − θ*| < ε_θ, |φ̂ − φ*| < ε_φ (angles wrapped). The bearing τ_θ* of
/// eq. (2)'s approach error is the direction of a vector that vanishes at the goal, so it is
/// noise there and a rule on it would never hold.
struct StopTolerances {
  double rho = 0.05;    ///< m, > 0
  double theta = 0.04;  ///< rad, > 0
  double phi = 0.1;     ///< rad, > 0
  void validate() const {
    constexpr const char* fn = "StopTolerances::validate";
    check::positive(rho, fn, "rho");
    check::positive(theta, fn, "theta");
    check::positive(phi, fn, "phi");
  }
  /// True when every component of ζ̂ − ζ* is below its tolerance.
  [[nodiscard]] bool holds(const EgoLocation& observed, const EgoLocation& desired) const {
    return std::abs(observed.rho - desired.rho) < rho && std::abs(detail::wrap_angle(observed.theta - desired.theta)) < theta &&
           std::abs(detail::wrap_angle(observed.phi - desired.phi)) < phi;
  }
};

/// What the helper is asked: the frame, its candidate blobs, and the network's answer. Every
/// pointer is valid only during the call.
struct HelpRequest {
  const robot::Frame* frame = nullptr;       ///< the frame the candidates were found in
  const BlobFeatures* candidates = nullptr;  ///< `count` blobs, in frame pixels
  std::size_t count = 0;
  const double* posteriors = nullptr;        ///< P(Object | O) per candidate (−1: none); null on the first request
  std::optional<Selection> selection;        ///< the network's choice; empty on the first request
  bool initial = false;  ///< the first identification of the object (002 §5: provided remotely)
};

/// The remote process of 002 Fig. 3: answers with the index of the object's blob among the
/// candidates, or std::nullopt for "no answer".
using HelpCallback = std::function<std::optional<std::size_t>(const HelpRequest&)>;

}  // namespace sensorimotor
