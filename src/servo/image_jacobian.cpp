#include "detail.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/image_jacobian.hpp>

#include <Eigen/Dense>

#include <cmath>

namespace sensorimotor::servo {
namespace detail {

double in_front_tolerance(const Calibration& A, const Eigen::Vector3d& p) {
  return 1e-12 * A.row(2).norm() * std::sqrt(1.0 + p.squaredNorm());
}

double check_calibration(const Calibration& A, const char* function, const char* argument) {
  check_finite_matrix(A, function, argument);
  const Eigen::Matrix3d M = A.leftCols<3>();
  const double det = M.determinant();
  const double scale = M.norm();
  if (!(std::abs(det) > 1e-12 * scale * scale * scale)) {
    check::fail(function, argument, "must have a non-singular left 3x3 block", "det = " + check::to_text(det));
  }
  return det;
}

ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p, const char* function,
                             const char* argument_p) {
  check::finite(p, function, argument_p);
  const Eigen::Vector3d h = A.leftCols<3>() * p + A.col(3);  // eq. (1): h = s [u v 1]ᵀ
  const double s = h.z();
  if (!(s > in_front_tolerance(A, p))) {
    check::fail(function, argument_p, "must lie in front of the camera (s > 0 in s[u v 1] = A[p; 1])",
                "s = " + check::to_text(s));
  }
  const double u = h.x() / s;
  const double v = h.y() / s;
  ImageJacobian J_im;  // eq. (2)
  J_im.row(0) = (A.row(0).head<3>() - u * A.row(2).head<3>()) / s;
  J_im.row(1) = (A.row(1).head<3>() - v * A.row(2).head<3>()) / s;
  return J_im;
}

}  // namespace detail

Eigen::Vector2d project(const Calibration& A, const Eigen::Vector3d& p) {
  detail::check_calibration(A, "project", "A");
  check::finite(p, "project", "p");
  const Eigen::Vector3d h = A.leftCols<3>() * p + A.col(3);  // eq. (1)
  if (!(h.z() > detail::in_front_tolerance(A, p))) {
    check::fail("project", "p", "must lie in front of the camera (s > 0 in s[u v 1] = A[p; 1])",
                "s = " + check::to_text(h.z()));
  }
  return h.head<2>() / h.z();
}

ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p) {
  detail::check_calibration(A, "image_jacobian", "A");
  return detail::image_jacobian(A, p, "image_jacobian", "p");
}

Eigen::Vector3d camera_ray_null(const ImageJacobian& J_im) {
  constexpr const char* fn = "camera_ray_null";
  detail::check_finite_matrix(J_im, fn, "J_im");
  const double nu = J_im.row(0).norm();
  const double nv = J_im.row(1).norm();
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

Eigen::Vector3d camera_centre(const Calibration& A) {
  detail::check_calibration(A, "camera_centre", "A");
  const Eigen::Matrix3d M = A.leftCols<3>();
  return -M.partialPivLu().solve(A.col(3));
}

}  // namespace sensorimotor::servo
