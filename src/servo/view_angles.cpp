#include "detail.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/view_angles.hpp>

#include <Eigen/Geometry>

#include <cmath>

namespace sensorimotor::servo {
namespace {

void check_angles(const ViewAngles& a, const char* fn) {
  check::finite(a.azimuth, fn, "angles.azimuth");
  check::finite(a.elevation, fn, "angles.elevation");
  check::finite(a.rotation, fn, "angles.rotation");
}

}  // namespace

ViewAngles view_angles(const Eigen::Matrix3d& R) {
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
  if (cos_b > 1e-10) {
    out.elevation = std::atan2(R(2, 1), R(2, 2));
    out.rotation = std::atan2(R(1, 0), R(0, 0));
  } else {  // b = ±π/2: R01 = ±sin(a ∓ c), R11 = cos(a ∓ c); report c = 0
    const double sin_b = -R(2, 0) > 0.0 ? 1.0 : -1.0;
    out.elevation = std::atan2(sin_b * R(0, 1), R(1, 1));
    out.rotation = 0.0;
  }
  return out;
}

Eigen::Matrix3d view_rotation(const ViewAngles& angles) {
  check_angles(angles, "view_rotation");
  return (Eigen::AngleAxisd(angles.rotation, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.azimuth, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.elevation, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d view_direction(const ViewAngles& angles) {
  check_angles(angles, "view_direction");
  const double ca = std::cos(angles.azimuth);
  return {-std::sin(angles.azimuth), ca * std::sin(angles.elevation), ca * std::cos(angles.elevation)};
}

}  // namespace sensorimotor::servo
