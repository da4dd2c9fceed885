#pragma once
/// \file
/// Pinhole projection, its image Jacobian and the camera-ray null vector (001 §II-A).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>
#include <Eigen/Dense>

#include <cmath>

namespace sensorimotor::servo {

/// Pixel of a point: s [u v 1]ᵀ = A [x y z 1]ᵀ (001 eq. 1).
///
/// A is the 3×4 calibration (intrinsics times extrinsics, e.g. K [cam_R_base | cam_t_base])
/// mapping a point p of the world/arm base frame (m) to pixels, scaled so that s > 0 in front
/// of the camera (true for K [R | t] with K(2,2) = 1).
/// \throws InvalidArgument when A or p is not finite, A's left 3×3 block is singular, or p
///         lies at or behind the camera plane (s <= 1e-12 ‖A_3‖ ‖[p; 1]‖, i.e. s <= 0 up to
///         rounding), or the pixel (or, for image_jacobian(), a derivative) exceeds double's range.
[[nodiscard]] inline Eigen::Vector2d project(const Calibration& A, const Eigen::Vector3d& p);

/// The analytic 2×3 image Jacobian J_im = ∂(u, v)/∂(x, y, z) at p (001 eq. 2), px/m.
///
/// With A = [M | a] and h = A [p; 1], s = h_3, (u, v) = (h_1, h_2)/s:
/// row 1 = (M_1 − u M_3)/s, row 2 = (M_2 − v M_3)/s, M_i the rows of M.
/// \throws InvalidArgument as project().
[[nodiscard]] inline ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p);

/// The unit camera-ray null vector N_im = (j_u × j_v)/‖j_u × j_v‖ of 001 eq. (3), with
/// j_u, j_v the normalised rows of J_im (the paper's denominator ‖j_u × j_u‖ is a typo).
///
/// J_im N_im = 0. N_im is a continuous function of J_im (no sign choice is made, so it never
/// flips along a path). For J_im = image_jacobian(A, p) it is parallel to p − C (C the
/// optical centre) with the sign of det(M): it points away from the camera for every A whose
/// left 3×3 block M has det(M) > 0, which holds for K [R | t] with f_x, f_y > 0 and a proper
/// rotation R. ViewController flips it when det(M) < 0, so its N_im always points away.
/// \throws InvalidArgument when J_im is not finite or its rows are zero or parallel.
[[nodiscard]] inline Eigen::Vector3d camera_ray_null(const ImageJacobian& J_im);

/// Optical centre C of a calibration: A [C; 1] = 0, i.e. C = −M⁻¹ a (base frame, m).
///
/// The distance control alternative of 001 §II-B uses ‖p − C‖ ("the distance can be
/// calculated using kinematics of the robot and extrinsic parameters of the camera, which
/// can be extracted from the calibration matrix").
/// \throws InvalidArgument when A is not finite, its left 3×3 block is singular or C exceeds
///         double's range.
[[nodiscard]] inline Eigen::Vector3d camera_centre(const Calibration& A);

// ---- implementation ----

inline Eigen::Vector2d project(const Calibration& A, const Eigen::Vector3d& p) {
  detail::check_calibration(A, "project", "A");
  check::finite(p, "project", "p");
  const Eigen::Vector3d h = A.leftCols<3>() * p + A.col(3);  // eq. (1)
  if (!(h.z() > detail::in_front_tolerance(A, p))) {
    check::fail("project", "p", "must lie in front of the camera (s > 0 in s[u v 1] = A[p; 1])",
                "s = " + check::to_text(h.z()));
  }
  const Eigen::Vector2d uv = h.head<2>() / h.z();
  if (!uv.allFinite()) {  // finite A and p whose pixel exceeds double's range
    check::fail("project", "p", "must project to a finite pixel", "s = " + check::to_text(h.z()));
  }
  return uv;
}

inline ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p) {
  detail::check_calibration(A, "image_jacobian", "A");
  return detail::image_jacobian(A, p, "image_jacobian", "p");
}

inline Eigen::Vector3d camera_ray_null(const ImageJacobian& J_im) {
  constexpr const char* fn = "camera_ray_null";
  detail::check_finite_matrix(J_im, fn, "J_im");
  const double nu = J_im.row(0).stableNorm();  // norm() overflows (or underflows) beyond 1e154 (1e-154)
  const double nv = J_im.row(1).stableNorm();
  if (!(nu > 0.0) || !(nv > 0.0)) check::fail(fn, "J_im", "must have non-zero rows", "a zero row");
  const Eigen::Vector3d j_u = J_im.row(0).transpose() / nu;
  const Eigen::Vector3d j_v = J_im.row(1).transpose() / nv;
  const Eigen::Vector3d c = j_u.cross(j_v);  // eq. (3)
  const double norm = c.norm();
  if (!(norm > 1e-12)) {
    check::fail(fn, "J_im", "must have linearly independent rows", "|j_u x j_v| = " + check::to_text(norm));
  }
  return c / norm;
}

inline Eigen::Vector3d camera_centre(const Calibration& A) {
  detail::check_calibration(A, "camera_centre", "A");
  const Eigen::Matrix3d M = A.leftCols<3>();
  const Eigen::Vector3d C = -M.partialPivLu().solve(A.col(3));
  if (!C.allFinite()) check::fail("camera_centre", "A", "must have a finite optical centre", "a non-finite -M^-1 a");
  return C;
}

}  // namespace sensorimotor::servo
