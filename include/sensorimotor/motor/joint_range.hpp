#pragma once
/// \file
/// Joint positions normalised to [−1, 1] over the joint limits (000 §IV-A).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <cmath>
#include <limits>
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

// The affine map of normalize()/denormalize() element-wise: in double, and again in long
// double where the double range is not finite or the result is not below 1e300 (limits near
// ±1e308 make q_max − q_min Inf; near DBL_MAX the double result may round into range), since
// differences and products of finite doubles cannot overflow there; a result beyond double's
// range throws. `out` is written only when every element is finite.
template <typename Map>
void map_elements(const Eigen::VectorXd& x, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                  Eigen::VectorXd& out, const char* function, const char* value_name, const char* result_name, Map map) {
  const auto in_double = [&](Eigen::Index i, double& v) {
    v = map(x[i], q_min[i], q_max[i]);
    return std::isfinite(q_max[i] - q_min[i]) && std::abs(v) < 1e300;
  };
  const auto wide = [&](Eigen::Index i) {
    return map(static_cast<long double>(x[i]), static_cast<long double>(q_min[i]), static_cast<long double>(q_max[i]));
  };
  // Two passes: every element is checked before any is written, so a throw leaves `out` as it
  // was and `out` may be `x` itself (normalize(q, lo, hi, q)); the map is cheap to repeat.
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    double v = 0.0;
    if (in_double(i, v)) continue;
    if (!(std::abs(wide(i)) <= static_cast<long double>(std::numeric_limits<double>::max()))) {
      check::fail(function, value_name, std::string("must map to a finite ") + result_name,
                  check::to_text(x[i]) + " at index " + std::to_string(i));
    }
  }
  out.resize(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    double v = 0.0;
    out[i] = in_double(i, v) ? v : static_cast<double>(wide(i));
  }
}

}  // namespace detail

/// n = 2 (q − q_min) / (q_max − q_min) − 1: −1 at the lower limit, +1 at the upper (000 §IV-A).
/// Positions outside the limits map outside [−1, 1] (no clamping). q in rad (or m). Written
/// into `n` (resized to q's size; no allocation when it has it).
/// \throws InvalidArgument when the sizes differ, a value is not finite, q_min >= q_max somewhere
/// or a result exceeds double's range.
inline void normalize(const Eigen::VectorXd& q, const Eigen::VectorXd& q_min, const Eigen::VectorXd& q_max,
                      Eigen::VectorXd& n) {
  detail::check_limits(q, q_min, q_max, "normalize", "q");
  detail::map_elements(q, q_min, q_max, n, "normalize", "q", "normalised position", [](auto x, auto lo, auto hi) {
    return 2 * (x - lo) / (hi - lo) - 1;  // in x's type: double, or long double on overflow
  });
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
  detail::map_elements(n, q_min, q_max, q, "denormalize", "n", "position", [](auto x, auto lo, auto hi) {
    return lo + 0.5 * (x + 1) * (hi - lo);
  });
}

/// The same, returning a new vector.
inline Eigen::VectorXd denormalize(const Eigen::VectorXd& n, const Eigen::VectorXd& q_min,
                                   const Eigen::VectorXd& q_max) {
  Eigen::VectorXd q;
  denormalize(n, q_min, q_max, q);
  return q;
}

}  // namespace sensorimotor
