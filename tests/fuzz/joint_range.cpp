// Fuzz target: sensorimotor::normalize / denormalize (motor/joint_range.hpp).
//
// Positions and limits of any sizes and values (NaN, ±Inf, the extremes of double, limits
// equal or crossed, ranges that overflow). Contract: InvalidArgument exactly when the sizes
// differ, a value is not finite, q_min >= q_max somewhere or a result exceeds double's range
// (computed in long double); otherwise a finite vector of
// the input's size equal to the affine map of 000 §IV-A, and denormalize(normalize(q)) = q
// (to rounding) where the numbers are moderate.

#include "fuzz_support.hpp"

#include <sensorimotor/motor/joint_range.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const Eigen::Index n = in.integer(0, 8);
  const double scale = in.pick<double>({1.0, 3.14159, 1e-6, 1e6, 1e300});
  const Eigen::VectorXd q = scale * in.vector(in.size_like(n), -2.0, 2.0);
  Eigen::VectorXd q_min = scale * in.vector(in.size_like(n), -2.0, 0.0);
  Eigen::VectorXd q_max = scale * in.vector(in.size_like(n), 0.0, 2.0);
  if (in.chance(24) && q_min.size() == q_max.size()) std::swap(q_min, q_max);
  bool valid = q.size() == q_min.size() && q.size() == q_max.size() && fz::all_finite(q) && fz::all_finite(q_min) &&
               fz::all_finite(q_max);
  for (Eigen::Index i = 0; valid && i < q.size(); ++i) valid = q_min[i] < q_max[i];
  const bool inverse = in.boolean();

  // The map in long double; a valid call fails only when a result exceeds double's range.
  bool representable = true;
  for (Eigen::Index i = 0; valid && i < q.size(); ++i) {
    const long double lo = q_min[i], hi = q_max[i], x = q[i];
    const long double v = inverse ? lo + 0.5L * (x + 1.0L) * (hi - lo) : 2.0L * (x - lo) / (hi - lo) - 1.0L;
    representable = representable && std::abs(v) <= static_cast<long double>(std::numeric_limits<double>::max());
  }
  Eigen::VectorXd out;
  std::string message;
  const bool ok = inverse ? fz::attempt([&] { out = sm::denormalize(q, q_min, q_max); }, {"denormalize"}, &message)
                          : fz::attempt([&] { out = sm::normalize(q, q_min, q_max); }, {"normalize"}, &message);
  fz::require(ok == (valid && representable),
              "normalize/denormalize throw exactly on sizes that differ, non-finite values, q_min >= q_max or a result "
              "beyond double's range");
  if (!ok) {
    if (valid) fz::require(message.find("must map to a finite") != std::string::npos, "an overflow says so", message);
    return 0;
  }
  fz::require(out.size() == q.size(), "the result has the input's size");
  fz::require(fz::all_finite(out), "the result is finite");
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const long double lo = q_min[i], hi = q_max[i], x = q[i];
    const long double expected = inverse ? lo + (x + 1.0L) * (hi - lo) / 2.0L : 2.0L * (x - lo) / (hi - lo) - 1.0L;
    const long double magnitude = inverse ? std::abs(lo) + (std::abs(x) + 1.0L) * (hi - lo) : 1.0L + 2.0L * std::abs(x - lo) / (hi - lo);
    fz::require(std::abs(static_cast<long double>(out[i]) - expected) <= 1e-12L * (1.0L + magnitude),
                inverse ? "q = q_min + (n + 1)(q_max - q_min)/2" : "n = 2 (q - q_min)/(q_max - q_min) - 1 (000 §IV-A)");
  }
  // The round trip, where nothing overflows or cancels catastrophically.
  if (!inverse && fz::max_abs(q) <= 1e6 && fz::max_abs(q_min) <= 1e6 && fz::max_abs(q_max) <= 1e6 &&
      ((q_max - q_min).array() >= 1e-6).all()) {
    const Eigen::VectorXd back = sm::denormalize(out, q_min, q_max);
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      fz::require(std::abs(back[i] - q[i]) <= 1e-9 * (1.0 + std::abs(q[i]) + (q_max[i] - q_min[i])),
                  "denormalize(normalize(q)) = q");
    }
  }
  return 0;
}
