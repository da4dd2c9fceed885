#pragma once
/// \file
/// Joint positions normalised to [−1, 1] over the joint limits (000 §IV-A).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <string>

namespace sensorimotor {
namespace detail {

inline void check_limits(const Eigen::VectorXd& q, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                         const char* function, const char* value_name) {
  check::vector_size(q_min, q.size(), function, "q_min");
  check::vector_size(q_max, q.size(), function, "q_max");
  check::finite(q, function, value_name);
  check::finite(q_min, function, "q_min");
  check::finite(q_max, function, "q_max");
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!(q_min[i] < q_max[i])) {
      check::fail(function, "q_min", "must be < q_max element-wise",
                  check::to_text(q_min[i]) + " >= " + check::to_text(q_max[i]) + " at index " + std::to_string(i));
    }
  }
}

}  // namespace detail

/// n = 2 (q − q_min) / (q_max − q_min) − 1: −1 at the lower limit, +1 at the upper (000 §IV-A).
/// Positions outside the limits map outside [−1, 1] (no clamping). q in rad (or m). Written
/// into `n` (resized to q's size; no allocation when it has it).
/// \throws InvalidArgument when the sizes differ, a value is not finite or q_min >= q_max somewhere.
inline void normalize(const Eigen::VectorXd& q, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                      Eigen::VectorXd& n) {
  detail::check_limits(q, q_min, q_max, "normalize", "q");
  n = (2.0 * (q - q_min).array() / (q_max - q_min).array() - 1.0).matrix();
}

/// The same, returning a new vector.
inline Eigen::VectorXd normalize(const Eigen::VectorXd& q, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max) {
  Eigen::VectorXd n;
  normalize(q, q_min, q_max, n);
  return n;
}

/// q = q_min + (n + 1)(q_max − q_min) / 2, the inverse of normalize(), written into `q`
/// (resized to n's size; no allocation when it has it).
/// \throws InvalidArgument as normalize().
inline void denormalize(const Eigen::VectorXd& n, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                        Eigen::VectorXd& q) {
  detail::check_limits(n, q_min, q_max, "denormalize", "n");
  q = (q_min.array() + 0.5 * (n.array() + 1.0) * (q_max - q_min).array()).matrix();
}

/// The same, returning a new vector.
inline Eigen::VectorXd denormalize(const Eigen::VectorXd& n, const Eigen::VectorXd& q_min,
                                   const Eigen::VectorXd& q_max) {
  Eigen::VectorXd q;
  denormalize(n, q_min, q_max, q);
  return q;
}

}  // namespace sensorimotor
