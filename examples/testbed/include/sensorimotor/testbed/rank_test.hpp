#pragma once
/// \file
/// The one-sided Mann–Whitney U (Wilcoxon rank-sum) test the paper examples report.

#include <vector>

namespace sensorimotor::testbed {

/// One-sided Mann–Whitney U test, exact: the p-value of "x tends to be smaller than y".
///
/// Pool x (n values) and y (m values) and rank them 1..n+m, ties at their mid-rank. W is the
/// sum of x's ranks (U_x = W − n(n+1)/2). Under H0 every choice of n of the n+m pooled values
/// as "x" is equally likely, so p = #{n-subsets with rank sum ≤ W} / C(n+m, n), counted by a
/// dynamic programme over the pooled values on doubled ranks (whole numbers with mid-ranks).
/// Exact also with ties (conditional on the tie pattern), e.g. censored fill times that all
/// equal the trial's duration. Cost O((n+m) · n · (n+m)²): fine up to a few hundred values.
///
/// Throws std::invalid_argument for an empty sample, a NaN value or more than 500 values in
/// all (an example's helper, not a library entry point).
[[nodiscard]] double mann_whitney_less(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace sensorimotor::testbed
