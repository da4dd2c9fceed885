#pragma once
/// \file
/// Ego-cylinder localisation (002 Fig. 1b), the approach error (eq. 2), constant-velocity
/// anticipation, and the neck camera's geometry.

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/robot/mobile_base.hpp>
#include <sensorimotor/robot/walking_base.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <optional>

namespace sensorimotor {

/// The localisation ζ = (ρ, θ, ι, φ) of an object in the ground frame G (002 Fig. 1b).
///
/// G lies on the ground between the feet: x forward (the heading), y left, z up, m. ρ is the
/// horizontal distance of the object's centre from G's z axis (m), θ its azimuth from the
/// heading (rad, counter-clockwise positive), ι its height (m), φ the yaw of the tracked face's
/// inward normal (pointing into the object) relative to the heading (rad): φ = 0 when the agent
/// squarely faces the face. (002 measures φ with "the mean normal direction to the tracked
/// face"; the inward sense makes the desired φ* of an agent in front of the face 0.)
struct EgoLocation {
  double rho = 0.0;
  double theta = 0.0;
  double iota = 0.0;
  double phi = 0.0;

  [[nodiscard]] Eigen::Vector3d position() const { return {rho * std::cos(theta), rho * std::sin(theta), iota}; }
};

/// The approach error e = (τ_ρ*, τ_θ*, τ_φ*) of 002 eq. (2): the desired configuration τ* of the
/// body in the current ego-centric frame, as the polar position of the desired ground frame
/// (distance ρ, m, and bearing θ, rad) and its yaw φ (rad).
struct ApproachError {
  double rho = 0.0;
  double theta = 0.0;
  double phi = 0.0;
};

/// A planar rigid motion of G: the new frame's origin (dx, dy, m) and yaw (rad) in the old one.
using PlanarMotion = robot::PlanarDisplacement;

namespace detail {
inline double wrap_angle(double a) { return std::remainder(a, 2.0 * 3.14159265358979323846); }
inline void check_location(const EgoLocation& z, const char* function, const char* argument) {
  for (const double v : {z.rho, z.theta, z.iota, z.phi}) check::finite(v, function, argument);
  // Beyond 1e6 m (the ego-cylinder's largest radius) the planar sums of eq. (2) lose meaning and overflow near 1e154.
  if (!(z.rho >= 0.0 && z.rho <= 1e6)) check::fail(function, argument, "must have rho in [0, 1e6] m", check::to_text(z.rho));
  // Angles and heights beyond 1e6 (rad, m) overflow their differences near DBL_MAX.
  for (const double v : {z.theta, z.iota, z.phi}) {
    if (!(std::abs(v) <= 1e6)) check::fail(function, argument, "must have theta, iota, phi within +-1e6", check::to_text(v));
  }
}
// a = sin θ / θ, b = (1 − cos θ) / θ of V(θ) = [a, −b; b, a], which maps a constant planar
// twist [ẋ; ẏ] over a turn θ to its displacement (series near θ = 0).
inline void twist_coefficients(double th, double& a, double& b) {
  if (std::abs(th) < 1e-6) {
    a = 1.0 - th * th / 6.0;
    b = th / 2.0 - th * th * th / 24.0;
  } else {
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th;
  }
}
inline void check_motion(const PlanarMotion& m, const char* function, const char* argument) {
  for (const double v : {m.dx, m.dy, m.dyaw}) {
    check::finite(v, function, argument);
    if (!(std::abs(v) <= 1e6)) check::fail(function, argument, "must have dx, dy, dyaw within +-1e6 (m, rad)", check::to_text(v));
  }
}
}  // namespace detail

/// e (eq. 2) from the observed ζ̂ and the desired perception ζ* (the object's localisation when
/// the agent stands where it should, shown by demonstration in 002 §5). The object's planar pose
/// in the current frame is (ρ̂ cos θ̂, ρ̂ sin θ̂, φ̂), in the desired frame (ρ* cos θ*, ρ* sin θ*, φ*);
/// the desired frame in the current one is G_T_obj · (G*_T_obj)⁻¹, whose position in polar
/// form is (τ_ρ*, τ_θ*) and whose yaw is τ_φ* = φ̂ − φ* (wrapped to [−π, π]). ι is not used
/// (002: assumed constant). At τ_ρ* = 0 the bearing is 0.
/// \throws InvalidArgument on a non-finite component or ρ < 0.
inline ApproachError approach_error(const EgoLocation& observed, const EgoLocation& desired) {
  constexpr const char* fn = "approach_error";
  detail::check_location(observed, fn, "observed");
  detail::check_location(desired, fn, "desired");
  const Eigen::Vector2d o(observed.rho * std::cos(observed.theta), observed.rho * std::sin(observed.theta));
  const Eigen::Vector2d o_star(desired.rho * std::cos(desired.theta), desired.rho * std::sin(desired.theta));
  const double yaw = detail::wrap_angle(observed.phi - desired.phi);  // G_R_obj · obj_R_G*
  const Eigen::Rotation2Dd R(yaw);
  const Eigen::Vector2d t = o - R * o_star;  // G*'s origin: o + R_obj (−R_obj*ᵀ o*) = o − R(φ̂ − φ*) o*
  ApproachError e;
  e.rho = t.norm();
  e.theta = e.rho > 0.0 ? std::atan2(t.y(), t.x()) : 0.0;
  e.phi = yaw;
  return e;
}

/// The motion of G over dt at the constant velocity v (002 §4: "an ideal noise-free robot,
/// moving at constant velocity v = [ẋ, ẏ, ω] along the time interval Δt"): the exact planar
/// exponential, of which 002's m = v Δt is the first-order form (equal when ω = 0).
/// \throws InvalidArgument on a non-finite velocity or dt < 0, or a motion beyond double's range.
inline PlanarMotion constant_velocity_motion(const robot::PlanarVelocity& v, double dt) {
  constexpr const char* fn = "constant_velocity_motion";
  for (const double c : {v.vx, v.vy, v.omega}) check::finite(c, fn, "v");
  check::non_negative(dt, fn, "dt");
  const double th = v.omega * dt;
  // V(θ) [ẋ; ẏ] dt (detail::twist_coefficients).
  double a, b;
  detail::twist_coefficients(th, a, b);
  PlanarMotion m;
  m.dx = (a * v.vx - b * v.vy) * dt;
  m.dy = (b * v.vx + a * v.vy) * dt;
  m.dyaw = th;
  if (!(std::isfinite(m.dx) && std::isfinite(m.dy) && std::isfinite(m.dyaw))) {  // finite v and dt whose product overflows
    check::fail(fn, "v, dt", "must give a finite motion v dt", "v = (" + check::to_text(v.vx) + ", " + check::to_text(v.vy) + ", " +
                                                                   check::to_text(v.omega) + "), dt = " + check::to_text(dt));
  }
  return m;
}

/// Composition: the motion `first` followed by `second` (second expressed in the frame first reached).
inline PlanarMotion compose(const PlanarMotion& first, const PlanarMotion& second) {
  const double c = std::cos(first.dyaw), s = std::sin(first.dyaw);
  PlanarMotion m;
  m.dx = first.dx + c * second.dx - s * second.dy;
  m.dy = first.dy + s * second.dx + c * second.dy;
  m.dyaw = detail::wrap_angle(first.dyaw + second.dyaw);
  return m;
}

/// ζ̃: the localisation of a static object after G moves by m (002 §4, Table 2's prediction):
/// p' = R(−m_yaw) (p − m_xy), φ' = φ − m_yaw, ι unchanged.
/// \throws InvalidArgument on a non-finite input, ρ outside [0, 1e6] m, an angle, ι or motion
/// component beyond ±1e6.
inline EgoLocation anticipate(const EgoLocation& last, const PlanarMotion& m) {
  constexpr const char* fn = "anticipate";
  detail::check_location(last, fn, "last");
  detail::check_motion(m, fn, "m");
  const double px = last.rho * std::cos(last.theta) - m.dx, py = last.rho * std::sin(last.theta) - m.dy;
  const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
  const double x = c * px + s * py, y = -s * px + c * py;
  EgoLocation out;
  out.rho = std::hypot(x, y);
  if (!std::isfinite(out.rho)) {  // a finite motion near 1e308 whose difference with the location overflows
    check::fail(fn, "m", "must give a finite location (|m| within double's range of the object)", "dx = " + check::to_text(m.dx));
  }
  out.theta = out.rho > 0.0 ? std::atan2(y, x) : 0.0;
  out.iota = last.iota;
  out.phi = detail::wrap_angle(last.phi - m.dyaw);
  return out;
}

/// A calibrated pinhole camera on a pan/tilt neck (Nao-like: 002 §5).
///
/// Frames: G (see EgoLocation); the head frame H turns about the neck pivot (at `pivot` in G)
/// by yaw β about z, then pitch α about the new y: G_R_H = Rz(β) Ry(α), so α > 0 looks down and
/// β > 0 looks left; H has x forward (the optical axis), y left, z up. The optical centre sits at
/// `camera_in_head` in H. Pixels: OpenCV's camera frame (z along the optical axis, x right, y
/// down) with intrinsics fx, fy (px) and principal point (cx, cy) (px), image `size`.
struct NeckCamera {
  double fx = 288.6, fy = 288.6;   ///< px: 58° horizontal field of view at 320 px (Nao's camera)
  double cx = 159.5, cy = 119.5;   ///< px
  cv::Size size{320, 240};
  Eigen::Vector3d pivot{0.0, 0.0, 0.42};          ///< neck pivot in G, m (each coordinate within ±1000)
  Eigen::Vector3d camera_in_head{0.05, 0.0, 0.06};  ///< optical centre in H, m (each coordinate within ±1000)

  /// \throws InvalidArgument on non-positive focal lengths or size, a non-finite field, or a
  /// pivot or camera_in_head coordinate beyond ±1000 m.
  void validate() const {
    constexpr const char* fn = "NeckCamera::validate";
    check::positive(fx, fn, "fx");
    check::positive(fy, fn, "fy");
    check::finite(cx, fn, "cx");
    check::finite(cy, fn, "cy");
    if (size.width <= 0 || size.height <= 0 || size.width > 16384 || size.height > 16384) {
      check::fail(fn, "size", "must be positive and at most 16384x16384", check::to_text(size));
    }
    check::finite(pivot, fn, "pivot");
    check::finite(camera_in_head, fn, "camera_in_head");
    // A neck: offsets beyond a kilometre lose the ray's direction to rounding (a pivot at
    // 1e30 m puts the ego-cylinder point off the pixel's ray).
    if (!(pivot.cwiseAbs().maxCoeff() <= kMaxOffset)) {
      check::fail(fn, "pivot", "must lie within 1000 m of G's origin in every coordinate", check::to_text(pivot.cwiseAbs().maxCoeff()));
    }
    if (!(camera_in_head.cwiseAbs().maxCoeff() <= kMaxOffset)) {
      check::fail(fn, "camera_in_head", "must lie within 1000 m of the pivot in every coordinate",
                  check::to_text(camera_in_head.cwiseAbs().maxCoeff()));
    }
  }

  /// Largest |coordinate| of pivot and camera_in_head, m.
  static constexpr double kMaxOffset = 1000.0;

  /// G_R_H for neck = (α, β), rad.
  [[nodiscard]] Eigen::Matrix3d G_R_head(const Eigen::Vector2d& neck) const {
    return (Eigen::AngleAxisd(neck[1], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(neck[0], Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
  }
  /// The optical centre in G, m.
  [[nodiscard]] Eigen::Vector3d centre(const Eigen::Vector2d& neck) const { return pivot + G_R_head(neck) * camera_in_head; }

  /// The unit ray through pixel px in G.
  [[nodiscard]] Eigen::Vector3d ray(const cv::Point2d& px, const Eigen::Vector2d& neck) const {
    const Eigen::Vector3d d_head(1.0, -(px.x - cx) / fx, -(px.y - cy) / fy);
    return (G_R_head(neck) * d_head).normalized();
  }

  /// The pixel of p (in G); empty at or behind the camera plane.
  [[nodiscard]] std::optional<cv::Point2d> project(const Eigen::Vector3d& p, const Eigen::Vector2d& neck) const {
    const Eigen::Vector3d h = G_R_head(neck).transpose() * (p - centre(neck));
    if (!(h.x() > 1e-9)) return std::nullopt;
    return cv::Point2d(cx - fx * h.y() / h.x(), cy - fy * h.z() / h.x());
  }
};

/// F1' of 002 Table 2 (Fig. 4): where the ray through pixel px meets the ego-cylinder of radius
/// ρ (the last observed distance), as (ρ, θ, ι). Empty when the ray does not reach the cylinder
/// in front of the camera (vertical rays, or the camera outside it).
/// \throws InvalidArgument on a non-finite pixel or neck, a pixel whose ray is not finite
/// (|px − c| / f beyond double), or ρ outside [1e-12, 1e6] m (a larger ρ overflows ρ²; both
/// found by fuzz_approach_control).
inline std::optional<Eigen::Vector3d> ego_cylinder_point(const NeckCamera& camera, const cv::Point2d& px,
                                                         const Eigen::Vector2d& neck, double rho) {
  constexpr const char* fn = "ego_cylinder_point";
  check::finite(px.x, fn, "px");
  check::finite(px.y, fn, "px");
  check::finite(neck, fn, "neck");
  check::in_range(rho, 1e-12, 1e6, fn, "rho");
  const Eigen::Vector3d c = camera.centre(neck), d = camera.ray(px, neck);
  if (!d.allFinite()) {  // (px − c) / f beyond double (a pixel near 1e308 or f near 1e-300)
    check::fail(fn, "px", "must give a finite ray through the camera (|px - c| / f within double's range)",
                "(" + check::to_text(px.x) + ", " + check::to_text(px.y) + ")");
  }
  const double A = d.head<2>().squaredNorm(), B = c.head<2>().dot(d.head<2>()), C = c.head<2>().squaredNorm() - rho * rho;
  if (!(A > 1e-12) || !(C < 0.0)) return std::nullopt;
  const double t = (-B + std::sqrt(B * B - A * C)) / A;  // C < 0: one root ahead of the camera
  const Eigen::Vector3d p = c + t * d;
  return Eigen::Vector3d(rho, std::atan2(p.y(), p.x()), p.z());
}

}  // namespace sensorimotor
