#pragma once
/// \file
/// Azimuth, elevation and rotation of a grasped object's orientation (001 §IV-A, Fig. 7).

#include <Eigen/Core>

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
[[nodiscard]] ViewAngles view_angles(const Eigen::Matrix3d& R);

/// R = rot(z, rotation) rot(y, azimuth) rot(x, elevation): the inverse of view_angles().
/// \throws InvalidArgument when an angle is not finite.
[[nodiscard]] Eigen::Matrix3d view_rotation(const ViewAngles& angles);

/// The unit direction of view Rᵀ e_z = (−sin az, cos az sin el, cos az cos el) in the initial
/// camera axes (the point on the view sphere of Fig. 9 a).
/// \throws InvalidArgument when an angle is not finite.
[[nodiscard]] Eigen::Vector3d view_direction(const ViewAngles& angles);

}  // namespace sensorimotor::servo
