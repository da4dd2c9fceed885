#pragma once
/// \file
/// Joint-limit avoidance as a null-space velocity (001 eq. 9, Fig. 3).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor::servo {

/// Null-space joint velocity that drives every joint back toward the middle of its range:
///
///   q_n,i = −K tan(x_i),  x_i = clamp(3 (q_i − (q_max,i + q_min,i)/2) / (q_max,i − q_min,i), −3/2, 3/2)
///
/// 001 eq. (9) with K_ns = −K (K >= 0, rad/s). Reading of the sign: eq. (9) is the gradient
/// of the barrier H(q) = −Σ (q_max,i − q_min,i)/3 · ln cos x_i, which is 0 at mid-range and
/// grows toward the limits; q̇ = P q_n with the symmetric projector P gives
/// dH/dt = −K ∇Hᵀ P ∇H <= 0, so the joints move away from their limits. With K_ns > 0 the
/// printed formula would push every joint into its nearer limit, the opposite of what Fig. 3
/// and §II-B ask of it ("joint limits avoidance"), so the gain is negated: q_n points from
/// q toward mid-range, is 0 there and grows without sign change toward each limit.
/// The argument reaches ±3/2 at the limits and the pole ±π/2 only 4.7 % of the half range
/// beyond them; it is saturated at ±3/2, so outside the limits q_n keeps the value it has at
/// the limit (|q_n| = K tan(1.5) ≈ 14.1 K) and is never Inf. q outside [q_min, q_max] is thus
/// not an error here (encoders can read slightly past a limit).
///
/// \param q,q_min,q_max joint positions and limits, rad, one size n >= 1, q_min < q_max.
/// \param gain          K in [0, 1e300], rad/s.
/// \param q_n           output, size n (any contiguous vector; nothing is allocated).
/// \throws InvalidArgument on sizes that disagree, NaN/Inf, q_min >= q_max or gain outside [0, 1e300].
inline void joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& q_min,
                           const Eigen::Ref<const Eigen::VectorXd>& q_max, double gain, Eigen::Ref<Eigen::VectorXd> q_n);

/// As above, returning q_n.
[[nodiscard]] inline Eigen::VectorXd joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                    const Eigen::Ref<const Eigen::VectorXd>& q_min,
                                                    const Eigen::Ref<const Eigen::VectorXd>& q_max, double gain);

// ---- implementation ----

inline void joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& q_min,
                           const Eigen::Ref<const Eigen::VectorXd>& q_max, double gain, Eigen::Ref<Eigen::VectorXd> q_n) {
  constexpr const char* fn = "joint_limit_avoidance";
  const Eigen::Index n = q.size();
  check::at_least(n, 1, fn, "q.size()");
  check::vector_size(q_min, n, fn, "q_min");
  check::vector_size(q_max, n, fn, "q_max");
  check::vector_size(q_n, n, fn, "q_n");
  check::finite(q, fn, "q");
  check::finite(q_min, fn, "q_min");
  check::finite(q_max, fn, "q_max");
  check::non_negative(gain, fn, "gain");
  check::in_range(gain, 0.0, 1e300, fn, "gain");  // K tan(3/2) ≈ 14.1 K must stay finite
  detail::check_limit_order(q_min, q_max, fn);
  detail::joint_limit_avoidance(q.data(), q_min.data(), q_max.data(), n, gain, q_n.data());
}

inline Eigen::VectorXd joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& q_min,
                                      const Eigen::Ref<const Eigen::VectorXd>& q_max, double gain) {
  Eigen::VectorXd q_n(q.size());
  joint_limit_avoidance(q, q_min, q_max, gain, q_n);
  return q_n;
}

}  // namespace sensorimotor::servo
