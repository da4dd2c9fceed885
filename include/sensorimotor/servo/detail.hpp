#pragma once
/// \file
/// Internals of the servo module (input checks and the unchecked kernels its functions share).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor::servo::detail {

// Every coefficient of a (possibly strided) matrix is finite; the message gives (row, col).
template <typename Derived>
void check_finite_matrix(const Eigen::DenseBase<Derived>& M, const char* function, const char* argument) {
  for (Eigen::Index c = 0; c < M.cols(); ++c) {
    for (Eigen::Index r = 0; r < M.rows(); ++r) {
      const double x = M.derived().coeff(r, c);
      if (!std::isfinite(x)) {
        check::fail(function, argument, "must be finite",
                    check::to_text(x) + " at (" + std::to_string(r) + ", " + std::to_string(c) + ")");
      }
    }
  }
}

// q_min[i] < q_max[i] for every joint of two equally sized, finite limit vectors.
inline void check_limit_order(const Eigen::Ref<const Eigen::VectorXd>& q_min, const Eigen::Ref<const Eigen::VectorXd>& q_max,
                              const char* function) {
  for (Eigen::Index i = 0; i < q_min.size(); ++i) {
    if (!(q_min[i] < q_max[i])) {
      check::fail(function, "q_min[" + std::to_string(i) + "]", "must be < q_max = " + check::to_text(q_max[i]),
                  check::to_text(q_min[i]));
    }
  }
}

// s = (A [p; 1])_3 must exceed this for p to count as in front of the camera: points within
// 1e-12 (relative) of the camera plane are on it.
inline double in_front_tolerance(const Calibration& A, const Eigen::Vector3d& p) {
  return 1e-12 * A.row(2).norm() * std::sqrt(1.0 + p.squaredNorm());
}

// A finite, with a non-singular left 3×3 block M; returns det(M). Messages name `function`
// and `argument`.
inline double check_calibration(const Calibration& A, const char* function, const char* argument) {
  check_finite_matrix(A, function, argument);
  const Eigen::Matrix3d M = A.leftCols<3>();
  const double det = M.determinant();
  const double scale = M.norm();
  if (!(std::abs(det) > 1e-12 * scale * scale * scale)) {
    check::fail(function, argument, "must have a non-singular left 3x3 block", "det = " + check::to_text(det));
  }
  return det;
}

// image_jacobian() for a checked A; p must be finite and in front of the camera.
inline ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p, const char* function,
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
  if (!std::isfinite(u) || !std::isfinite(v)) {  // as project(): the pixel exceeds double's range
    check::fail(function, argument_p, "must project to a finite pixel", "s = " + check::to_text(s));
  }
  ImageJacobian J_im;  // eq. (2)
  J_im.row(0) = (A.row(0).head<3>() - u * A.row(2).head<3>()) / s;
  J_im.row(1) = (A.row(1).head<3>() - v * A.row(2).head<3>()) / s;
  if (!J_im.allFinite()) {  // finite A and p whose pixel or derivatives exceed double's range
    check::fail(function, argument_p, "must give a finite image Jacobian", "s = " + check::to_text(s));
  }
  return J_im;
}

// q_n = −K tan(clamp(3 (q − mid)/range, ±3/2)) for checked inputs (eq. 9).
inline void joint_limit_avoidance(const double* q, const double* q_min, const double* q_max, Eigen::Index n,
                                  double gain, double* q_n) {
  constexpr double kEdge = 1.5;  // 3 (q − mid)/range at q = q_min or q_max
  for (Eigen::Index i = 0; i < n; ++i) {
    const double range = q_max[i] - q_min[i];
    double x = 3.0 * (q[i] - 0.5 * (q_max[i] + q_min[i])) / range;
    // Limits near ±1e308 overflow the mid-range and range, and a range below 1e-290 makes the
    // halving of a subnormal mid-range (0.5 ulp = 2.5e-324) a visible part of it: again in
    // long double, whose exponent range holds both.
    if (!std::isfinite(x) || !std::isfinite(range) || range < 1e-290) {
      x = static_cast<double>(std::clamp<long double>(3.0L * (q[i] - 0.5L * (static_cast<long double>(q_max[i]) + q_min[i])) /
                                                          (static_cast<long double>(q_max[i]) - q_min[i]),
                                                      -kEdge, kEdge));
    }
    q_n[i] = -gain * std::tan(std::clamp(x, -kEdge, kEdge));  // eq. (9), K_ns = −gain
  }
}

// Thin U and V: all TaskSolver needs of the SVD.
inline constexpr unsigned kThinSvd = Eigen::ComputeThinU | Eigen::ComputeThinV;
}  // namespace sensorimotor::servo::detail
