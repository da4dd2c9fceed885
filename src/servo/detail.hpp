#pragma once
// Internals shared by the servo sources (not installed).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>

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

// A finite, with a non-singular left 3×3 block M; returns det(M). Messages name `function`
// and `argument`.
double check_calibration(const Calibration& A, const char* function, const char* argument);

// s = (A [p; 1])_3 must exceed this for p to count as in front of the camera: points within
// 1e-12 (relative) of the camera plane are on it.
double in_front_tolerance(const Calibration& A, const Eigen::Vector3d& p);

// image_jacobian() for a checked A; p must be finite and in front of the camera.
ImageJacobian image_jacobian(const Calibration& A, const Eigen::Vector3d& p, const char* function,
                             const char* argument_p);

// q_n = −K tan(clamp(3 (q − mid)/range, ±3/2)) for checked inputs (eq. 9).
void joint_limit_avoidance(const double* q, const double* q_min, const double* q_max, Eigen::Index n, double gain,
                           double* q_n);

}  // namespace sensorimotor::servo::detail
