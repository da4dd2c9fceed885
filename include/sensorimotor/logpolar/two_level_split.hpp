#pragma once
/// \file
/// The two-level segmentation of one log-polar row (000 eq. 6–7).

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
/// \param values n finite numbers. \throws InvalidArgument when n < 2 or values is null.
[[nodiscard]] TwoLevelSplit two_level_split(const double* values, int n);

}  // namespace sensorimotor
