#pragma once
/// \file
/// The two-level segmentation of one log-polar row (000 eq. 6–7).

#include <sensorimotor/core/validate.hpp>

#include <string>

namespace sensorimotor {

/// The best split of a row v_0 … v_{n−1} into an inner part 0…k and an outer part k+1…n−1.
struct TwoLevelSplit {
  int last_inner = 0;  ///< k, in [0, n − 2]
  double error = 0.0;  ///< E(ξ_k) = Σ (v_i − B_i)², B = the mean of each part (eq. 7)
  double total = 0.0;  ///< Σ (v_i − mean)², the one-level error (≥ error)
};

/// ξ_s = argmin_k E(ξ_k) of 000 eq. (6)–(7) in O(n) with prefix sums: with the row centred on
/// its mean and P_k = Σ_{i≤k} (v_i − mean), E(ξ_k) = total − P_k² n / ((k + 1)(n − 1 − k)).
/// Ties go to the smallest k.
/// \param values n finite numbers of magnitude <= 1e100.
/// \throws InvalidArgument when n < 2, values is null or a value is not finite or beyond ±1e100.
[[nodiscard]] inline TwoLevelSplit two_level_split(const double* values, int n);

}  // namespace sensorimotor

namespace sensorimotor::detail {

// The unchecked split of two_level_split() and LogPolarSegmenter, 000 eq. (6)–(7). Centring the row on its mean m makes both part means explicit: with
// P_k = Σ_{i≤k} (v_i − m), the inner mean is m + P_k/(k+1), the outer m − P_k/(n−1−k), and
// E(ξ_k) = Σ (v_i − m)² − P_k² w_k with w_k = n / ((k + 1)(n − 1 − k)). n ≥ 2; `weights`
// holds w_0 … w_{n−2} for this n, or is null to compute them.
template <typename T>
inline TwoLevelSplit split_row(const T* v, int n, const double* weights = nullptr) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += v[i];
  const double mean = sum / n;
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += (v[i] - mean) * (v[i] - mean);
  double prefix = 0.0;
  double best = -1.0;
  int best_k = 0;
  for (int k = 0; k < n - 1; ++k) {
    prefix += v[k] - mean;
    const double w = weights != nullptr ? weights[k] : n / (static_cast<double>(k + 1) * static_cast<double>(n - 1 - k));
    const double gain = prefix * prefix * w;
    if (gain > best) {
      best = gain;
      best_k = k;
    }
  }
  TwoLevelSplit s;
  s.last_inner = best_k;
  s.total = total;
  s.error = total - best > 0.0 ? total - best : 0.0;
  return s;
}

}  // namespace sensorimotor::detail

namespace sensorimotor {

inline TwoLevelSplit two_level_split(const double* values, int n) {
  if (values == nullptr) check::fail("two_level_split", "values", "must not be null", "nullptr");
  if (n < 2) check::fail("two_level_split", "n", "must be >= 2", std::to_string(n));
  for (int i = 0; i < n; ++i) {
    check::finite(values[i], "two_level_split", "values[" + std::to_string(i) + "]");
    // Bounded too: squared deviations of larger values overflow the sums (Inf, NaN).
    check::in_range(values[i], -1e100, 1e100, "two_level_split", "values[" + std::to_string(i) + "]");
  }
  return detail::split_row(values, n);
}

}  // namespace sensorimotor
