#pragma once
/// \file
/// Azimuth, elevation and rotation of a grasped object's orientation (001 §IV-A, Fig. 7).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace sensorimotor::servo {

/// Direction of view as azimuth and elevation, plus the rotation about the camera ray, rad.
///
/// R = rot(z, rotation) rot(y, azimuth) rot(x, elevation) (001 §IV-A), where R is the
/// object's rotation since the initial view expressed in camera axes (z along the camera
/// ray), e.g. R = cam_R_obj(t) cam_R_obj(0)ᵀ; all three angles are 0 initially. The
/// direction of view in the object's initial frame, Rᵀ e_z, depends on azimuth and
/// elevation only: the rotation about the ray does not change what the camera sees.
struct ViewAngles {
  double azimuth = 0.0;    ///< about y, in [−π/2, π/2]
  double elevation = 0.0;  ///< about x, in (−π, π]
  double rotation = 0.0;   ///< about z (the camera ray), in (−π, π]
};

/// The angles of R. At azimuth = ±π/2 (gimbal lock) only elevation ∓ rotation is defined;
/// rotation is then reported as 0.
/// \throws InvalidArgument when R is not finite or not a rotation (RᵀR = I and det R = 1,
///         each to 1e-6).
[[nodiscard]] inline ViewAngles view_angles(const Eigen::Matrix3d& R);

/// R = rot(z, rotation) rot(y, azimuth) rot(x, elevation): the inverse of view_angles().
/// \throws InvalidArgument when an angle is not finite.
[[nodiscard]] inline Eigen::Matrix3d view_rotation(const ViewAngles& angles);

/// The unit direction of view Rᵀ e_z = (−sin az, cos az sin el, cos az cos el) in the initial
/// camera axes (the point on the view sphere of Fig. 9 a).
/// \throws InvalidArgument when an angle is not finite.
[[nodiscard]] inline Eigen::Vector3d view_direction(const ViewAngles& angles);

// ---- implementation ----

namespace detail {

// Every angle is finite.

inline void check_angles(const ViewAngles& a, const char* fn) {
  check::finite(a.azimuth, fn, "angles.azimuth");
  check::finite(a.elevation, fn, "angles.elevation");
  check::finite(a.rotation, fn, "angles.rotation");
}

// atan2 into (−π, π]: it returns −π for y = −0 (or y < 0 too small to move off −π) and x < 0.
inline double half_open_atan2(double y, double x) {
  const double a = std::atan2(y, x);
  return a == -3.141592653589793 ? 3.141592653589793 : a;
}

}  // namespace detail

inline ViewAngles view_angles(const Eigen::Matrix3d& R) {
  constexpr const char* fn = "view_angles";
  detail::check_finite_matrix(R, fn, "R");
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orthogonality <= 1e-6)) check::fail(fn, "R", "must be orthonormal (|R^T R - I| <= 1e-6)", check::to_text(orthogonality));
  const double det = R.determinant();
  if (!(std::abs(det - 1.0) <= 1e-6)) check::fail(fn, "R", "must have det 1", "det = " + check::to_text(det));

  // R = Rz(c) Ry(b) Rx(a): R20 = −sin b, (R21, R22) = cos b (sin a, cos a), (R10, R00) = cos b (sin c, cos c).
  ViewAngles out;
  const double cos_b = std::hypot(R(0, 0), R(1, 0));
  out.azimuth = std::atan2(-R(2, 0), cos_b);
  // b = ±π/2 (gimbal lock): only a ∓ c is defined; report c = 0.
  out.rotation = cos_b > 1e-10 ? detail::half_open_atan2(R(1, 0), R(0, 0)) : 0.0;
  // a from row 1 of Rz(c)ᵀ R = Ry(b) Rx(a), which is (0, cos a, −sin a) whatever b: unlike
  // (R21, R22) = cos b (sin a, cos a) it stays well conditioned near the gimbal lock, so a
  // matrix that is a rotation only to 1e-6 still gives angles that recompose it.
  const double cc = std::cos(out.rotation), sc = std::sin(out.rotation);
  out.elevation = detail::half_open_atan2(sc * R(0, 2) - cc * R(1, 2), cc * R(1, 1) - sc * R(0, 1));
  return out;
}

inline Eigen::Matrix3d view_rotation(const ViewAngles& angles) {
  detail::check_angles(angles, "view_rotation");
  return (Eigen::AngleAxisd(angles.rotation, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.azimuth, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.elevation, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Eigen::Vector3d view_direction(const ViewAngles& angles) {
  detail::check_angles(angles, "view_direction");
  const double ca = std::cos(angles.azimuth);
  return {-std::sin(angles.azimuth), ca * std::sin(angles.elevation), ca * std::cos(angles.elevation)};
}

}  // namespace sensorimotor::servo
