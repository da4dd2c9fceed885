#pragma once
// The unchecked O(n) split used by two_level_split() and by LogPolarSegmenter.

#include <sensorimotor/logpolar/two_level_split.hpp>

namespace sensorimotor::detail {

// 000 eq. (6)–(7). Centring the row on its mean m makes both part means explicit: with
// P_k = Σ_{i≤k} (v_i − m), the inner mean is m + P_k/(k+1), the outer m − P_k/(n−1−k), and
// E(ξ_k) = Σ (v_i − m)² − P_k² w_k with w_k = n / ((k + 1)(n − 1 − k)). n ≥ 2; `weights`
// holds w_0 … w_{n−2} for this n, or is null to compute them.
template <typename T>
TwoLevelSplit split_row(const T* v, int n, const double* weights = nullptr) {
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
