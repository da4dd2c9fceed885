#include "detail.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/joint_limits.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor::servo {
namespace detail {

void joint_limit_avoidance(const double* q, const double* q_min, const double* q_max, Eigen::Index n, double gain,
                           double* q_n) {
  constexpr double kEdge = 1.5;  // 3 (q − mid)/range at q = q_min or q_max
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = 3.0 * (q[i] - 0.5 * (q_max[i] + q_min[i])) / (q_max[i] - q_min[i]);
    q_n[i] = -gain * std::tan(std::clamp(x, -kEdge, kEdge));  // eq. (9), K_ns = −gain
  }
}

}  // namespace detail

void joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& q_min,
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
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(q_min[i] < q_max[i])) {
      check::fail(fn, "q_min[" + std::to_string(i) + "]", "must be < q_max = " + check::to_text(q_max[i]),
                  check::to_text(q_min[i]));
    }
  }
  detail::joint_limit_avoidance(q.data(), q_min.data(), q_max.data(), n, gain, q_n.data());
}

Eigen::VectorXd joint_limit_avoidance(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& q_min,
                                      const Eigen::Ref<const Eigen::VectorXd>& q_max, double gain) {
  Eigen::VectorXd q_n(q.size());
  joint_limit_avoidance(q, q_min, q_max, gain, q_n);
  return q_n;
}

}  // namespace sensorimotor::servo
