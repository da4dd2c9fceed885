#pragma once
/// \file
/// The walk law with its holonomic blend (002 eq. 3) and the look-at law (eq. 4).

#include <sensorimotor/approach/ego.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/robot/mobile_base.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace sensorimotor {

/// The walk task of 002 eq. (3): a planar velocity from the approach error ê = (ê_ρ, ê_θ, ê_φ),
///   ẋ = λ k1 ê_ρ + γ k2 cos(ê_θ) ê_ρ
///   ẏ =            γ k3 sin(ê_θ) ê_ρ
///   ω = λ (k4 sin(ê_θ − ê_φ) + ê_φ) + γ k5 ê_φ
/// with λ = 1 / (1 + exp(s1 (ê_ρ − s2))) and γ = 1 − λ. Units: ê_ρ in m, angles in rad; k1, k2,
/// k3 in 1/s (m/s per m), k4 and k5 in 1/s (rad/s per rad); s1 in 1/m, s2 in m.
///
/// Readings: 002 does not define γ; it is 1 − λ, so the law blends a non-holonomic walk (λ: no
/// lateral motion, steering toward the goal) and a holonomic one (γ: independent corrections of
/// the three degrees of freedom). The text wants the non-holonomic walk far from the object and
/// the holonomic one near it, i.e. λ → 1 as ê_ρ grows: with λ as printed that needs s1 < 0, which
/// validate() requires (the default s1 = −40 /m puts the switch at s2 = 0.12 m, λ(0) ≈ 0.008).
/// The gains are ours (002 gives none): k3 > k2 corrects the lateral offset (which the stop rule
/// holds to 0.04 rad of the object's azimuth, 1.4 cm at 0.35 m) faster than the distance, and
/// every k times the longest step (1.7 s) stays below 1.6 so that the steps of step() converge.
class WalkLaw {
 public:
  struct Params {
    double k1 = 0.5, k2 = 0.4, k3 = 0.9, k4 = 0.5, k5 = 0.6;  ///< each in [0, 1e3]
    double s1 = -40.0;  ///< 1/m, in [−1e6, 0)
    double s2 = 0.12;   ///< m, in [0, 1e3]
    void validate() const {
      constexpr const char* fn = "WalkLaw::Params::validate";
      for (const double k : {k1, k2, k3, k4, k5}) check::in_range(k, 0.0, 1e3, fn, "k");
      check::in_range(s1, -1e6, -1e-300, fn, "s1");
      check::in_range(s2, 0.0, 1e3, fn, "s2");
    }
  };

  WalkLaw() : WalkLaw(Params()) {}
  /// \throws InvalidArgument when params are invalid.
  explicit WalkLaw(const Params& params) : params_((params.validate(), params)) {}

  /// λ(ê_ρ), the weight of the non-holonomic walk, in [0, 1], increasing in ê_ρ.
  [[nodiscard]] double lambda(double e_rho) const {
    const double z = params_.s1 * (e_rho - params_.s2);
    return z > 0.0 ? std::exp(-z) / (1.0 + std::exp(-z)) : 1.0 / (1.0 + std::exp(z));  // no overflow
  }

  /// The velocity of eq. (3) in the base frame.
  /// \throws InvalidArgument on a non-finite error or ê_ρ < 0.
  [[nodiscard]] robot::PlanarVelocity command(const ApproachError& e) const {
    constexpr const char* fn = "WalkLaw::command";
    check::non_negative(e.rho, fn, "e.rho");
    check::finite(e.theta, fn, "e.theta");
    check::finite(e.phi, fn, "e.phi");
    const Params& p = params_;
    const double l = lambda(e.rho), g = 1.0 - l;
    robot::PlanarVelocity v;
    v.vx = l * p.k1 * e.rho + g * p.k2 * std::cos(e.theta) * e.rho;
    v.vy = g * p.k3 * std::sin(e.theta) * e.rho;
    v.omega = l * (p.k4 * std::sin(e.theta - e.phi) + e.phi) + g * p.k5 * e.phi;
    return v;
  }

  /// The displacement of one walk command (002 §5: "a motion request is sent by the walk task,
  /// according to Eq. (3), under the assumption of constant velocity motion"): eq. (3) saturated at
  /// `limit` (saturate()), walked for `duration` s (constant_velocity_motion()), then limited so
  /// that a step never overshoots: its translation is at most ê_ρ long, and in the holonomic regime
  /// (λ < ½) its turn is at most |ê_φ|. Without the limit a long delay makes the step an unstable
  /// Euler step of eq. (3) (k · duration > 1: at 1.7 s the walker oscillates about the goal).
  /// \throws InvalidArgument as command() and saturate(), or when duration is negative or not finite.
  [[nodiscard]] robot::PlanarDisplacement step(const ApproachError& e, const robot::PlanarVelocity& limit, double duration) const;

  [[nodiscard]] const Params& params() const { return params_; }

 private:
  Params params_;
};

/// Scales v uniformly so that no component exceeds its limit (|ẋ| <= limit.vx, …): the walk
/// keeps its direction and slows down as a whole. Limits must be > 0.
/// \throws InvalidArgument on a non-finite velocity or a limit that is not > 0.
inline robot::PlanarVelocity saturate(const robot::PlanarVelocity& v, const robot::PlanarVelocity& limit) {
  constexpr const char* fn = "saturate";
  for (const double c : {v.vx, v.vy, v.omega}) check::finite(c, fn, "v");
  check::positive(limit.vx, fn, "limit.vx");
  check::positive(limit.vy, fn, "limit.vy");
  check::positive(limit.omega, fn, "limit.omega");
  const double s = std::max({1.0, std::abs(v.vx) / limit.vx, std::abs(v.vy) / limit.vy, std::abs(v.omega) / limit.omega});
  return {v.vx / s, v.vy / s, v.omega / s};
}

inline robot::PlanarDisplacement WalkLaw::step(const ApproachError& e, const robot::PlanarVelocity& limit, double duration) const {
  check::in_range(duration, 0.0, 1e6, "WalkLaw::step", "duration");
  robot::PlanarDisplacement d = constant_velocity_motion(saturate(command(e), limit), duration);
  const double length = std::hypot(d.dx, d.dy);
  if (length > e.rho) {
    const double k = e.rho / length;
    d.dx *= k;
    d.dy *= k;
  }
  if (lambda(e.rho) < 0.5 && std::abs(d.dyaw) > std::abs(e.phi)) d.dyaw = std::copysign(std::abs(e.phi), d.dyaw);
  return d;
}

/// The look-at task of 002 eq. (4): the neck correction that turns the optical axis toward an
/// object at ζ,
///   Δα = atan2(l_ι, cos(l_θ) ρ_c),   Δβ = l_θ,
/// where l_θ is the azimuth of the object from the optical axis, seen from the optical centre C
/// in the horizontal plane. Reading of l_ι and of the distance (002 names them "the height
/// correction desired" and "the observed distance ζ̂_ρ"): in the vertical plane of the view, the
/// object lies at horizontal distance D = cos(l_θ) ρ_c from C (ρ_c its horizontal distance from
/// C) and h = C_z − ι below it; l_ι is its offset perpendicular to the optical axis,
/// h cos α − D sin α, and the distance is taken along the axis, D cos α + h sin α. So read the
/// pitch correction is exact in that plane (Δα > 0 looks further down, as α does); what remains
/// comes from the camera's offset from the neck pivot and from the yaw, and the loop applies the
/// correction every frame. The gaze counts as centred when both corrections are below the
/// tolerance (002: 0.03 rad).
class LookAt {
 public:
  struct Params {
    double tolerance = 0.03;  ///< rad, in (0, π]
    void validate() const { check::in_range(tolerance, 1e-12, 3.14159265358979323846, "LookAt::Params::validate", "tolerance"); }
  };

  LookAt() : LookAt(Params()) {}
  /// \throws InvalidArgument when params are invalid.
  explicit LookAt(const Params& params) : params_((params.validate(), params)) {}

  /// (Δα, Δβ), rad, toward the object at `object` (its ρ, θ, ι) for the neck posture `neck`.
  /// \throws InvalidArgument on a non-finite input, or an object at the optical centre's vertical.
  [[nodiscard]] Eigen::Vector2d correction(const NeckCamera& camera, const EgoLocation& object, const Eigen::Vector2d& neck) const {
    constexpr const char* fn = "LookAt::correction";
    detail::check_location(object, fn, "object");
    check::finite(neck, fn, "neck");
    const Eigen::Vector3d c = camera.centre(neck);
    const Eigen::Vector3d d = object.position() - c;
    const double rho_c = d.head<2>().norm();
    if (!(rho_c > 1e-9)) check::fail(fn, "object", "must not lie on the optical centre's vertical", check::to_text(rho_c) + " m away");
    const double l_theta = detail::wrap_angle(std::atan2(d.y(), d.x()) - neck[1]);
    const double D = std::cos(l_theta) * rho_c, h = c.z() - object.iota;
    const double ca = std::cos(neck[0]), sa = std::sin(neck[0]);
    const double l_iota = h * ca - D * sa, along = D * ca + h * sa;
    return {std::atan2(l_iota, along), l_theta};
  }

  /// True when both corrections are below the tolerance.
  [[nodiscard]] bool converged(const Eigen::Vector2d& correction) const {
    return std::abs(correction[0]) < params_.tolerance && std::abs(correction[1]) < params_.tolerance;
  }

  [[nodiscard]] const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace sensorimotor
