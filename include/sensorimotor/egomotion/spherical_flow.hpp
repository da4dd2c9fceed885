#pragma once
/// \file
/// Image flow remapped to the unit sphere (003 eq. 3) and the spherical motion field (eq. 4).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/egomotion/unified_camera.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace sensorimotor::egomotion {

/// Sparse image flow between two frames: `points` in the first frame (px), `flows` the
/// displacement to the second (px per frame, or px/s when divided by the frame interval).
struct ImageFlow {
  std::vector<cv::Point2f> points;
  std::vector<cv::Point2f> flows;
  [[nodiscard]] std::size_t size() const { return points.size(); }
  void clear() {
    points.clear();
    flows.clear();
  }
};

/// A hemispherical motion field: unit rays P̂ᵢ and their velocities Uᵢ ⊥ P̂ᵢ, camera frame
/// (UnifiedCamera's), U in rad per the flow's time unit.
struct SphereFlow {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> velocities;
  [[nodiscard]] std::size_t size() const { return points.size(); }
  void clear() {
    points.clear();
    velocities.clear();
  }
};

/// Where the Jacobian of a flow vector is taken.
enum class FlowAnchor {
  /// At x + f/2: J (x + f/2) f equals the sphere chord P̂(x + f) − P̂(x) to second order, and
  /// the motion it describes is that of the frame half-way between the two (for a robot
  /// moving at constant (T, Ω), exactly its velocity there). The default.
  midpoint,
  /// At x, as eq. (3) reads for an instantaneous image velocity.
  start,
};

/// Remaps image flow to the sphere: P̂ᵢ = back_project(aᵢ), Uᵢ = J_sphere_image(aᵢ) fᵢ / dt
/// (eq. 3) with aᵢ the anchor (FlowAnchor). Writes into `out` (its capacity is reused, so a
/// steady stream of flows allocates nothing once warm).
/// \throws InvalidArgument when points and flows differ in length, a value is not finite, or
///         dt ≤ 0.
inline void to_sphere(const UnifiedCamera& camera, const std::vector<cv::Point2f>& points,
                      const std::vector<cv::Point2f>& flows, SphereFlow& out, double dt = 1.0,
                      FlowAnchor anchor = FlowAnchor::midpoint) {
  constexpr const char* fn = "to_sphere";
  if (points.size() != flows.size()) {
    check::fail(fn, "flows", "must have as many elements as points (" + std::to_string(points.size()) + ")",
                std::to_string(flows.size()));
  }
  check::positive(dt, fn, "dt");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!std::isfinite(points[i].x) || !std::isfinite(points[i].y)) {
      check::fail(fn, "points", "must be finite", "a non-finite point at index " + std::to_string(i));
    }
    if (!std::isfinite(flows[i].x) || !std::isfinite(flows[i].y)) {
      check::fail(fn, "flows", "must be finite", "a non-finite flow at index " + std::to_string(i));
    }
  }
  out.points.resize(points.size());
  out.velocities.resize(points.size());
  const double half = anchor == FlowAnchor::midpoint ? 0.5 : 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d f(flows[i].x, flows[i].y);
    const Eigen::Vector2d a = Eigen::Vector2d(points[i].x, points[i].y) + half * f;
    out.points[i] = camera.back_project(a);
    out.velocities[i] = camera.flow_jacobian(a) * f / dt;  // eq. (3)
  }
}

/// Convenience: the same as a new SphereFlow.
[[nodiscard]] inline SphereFlow to_sphere(const UnifiedCamera& camera, const ImageFlow& flow, double dt = 1.0,
                                          FlowAnchor anchor = FlowAnchor::midpoint) {
  SphereFlow out;
  to_sphere(camera, flow.points, flow.flows, out, dt, anchor);
  return out;
}

/// The spherical motion field of a static point (003 eq. 4):
/// U(P̂) = ((T·P̂) P̂ − T)/R − Ω × P̂,
/// for a camera translating at T and rotating at Ω (camera frame, per unit time), P̂ the unit
/// ray and R > 0 the point's distance (T's length unit).
/// \throws InvalidArgument when a value is not finite, |P̂| differs from 1 by more than 1e-9,
///         or R ≤ 0.
[[nodiscard]] inline Eigen::Vector3d motion_field(const Eigen::Vector3d& P_hat, const Eigen::Vector3d& T,
                                                  const Eigen::Vector3d& Omega, double R) {
  constexpr const char* fn = "motion_field";
  check::finite(P_hat, fn, "P_hat");
  check::finite(T, fn, "T");
  check::finite(Omega, fn, "Omega");
  check::positive(R, fn, "R");
  if (!(std::abs(P_hat.norm() - 1.0) <= 1e-9)) {
    check::fail(fn, "P_hat", "must be a unit vector (to 1e-9)", "|P_hat| = " + check::to_text(P_hat.norm()));
  }
  return (T.dot(P_hat) * P_hat - T) / R - Omega.cross(P_hat);  // eq. (4)
}

}  // namespace sensorimotor::egomotion
