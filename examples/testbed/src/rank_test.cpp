#include <sensorimotor/testbed/rank_test.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace sensorimotor::testbed {

double mann_whitney_less(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size(), N = x.size() + y.size();
  if (x.empty() || y.empty()) throw std::invalid_argument("mann_whitney_less: x and y must not be empty");
  if (N > 500) throw std::invalid_argument("mann_whitney_less: at most 500 values in all");
  std::vector<double> pooled(x);
  pooled.insert(pooled.end(), y.begin(), y.end());
  if (std::any_of(pooled.begin(), pooled.end(), [](double v) { return std::isnan(v); })) {
    throw std::invalid_argument("mann_whitney_less: values must not be NaN");
  }
  // Doubled mid-ranks: a run of equal values at sorted positions i..j-1 (0-based) has rank
  // (i + 1 + j) / 2, doubled i + 1 + j.
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pooled[a] < pooled[b]; });
  std::vector<std::size_t> rank2(N);
  for (std::size_t i = 0; i < N;) {
    std::size_t j = i;
    while (j < N && pooled[order[j]] == pooled[order[i]]) ++j;
    for (std::size_t k = i; k < j; ++k) rank2[order[k]] = i + 1 + j;
    i = j;
  }
  std::size_t observed = 0;
  for (std::size_t i = 0; i < n; ++i) observed += rank2[i];
  // count[k][s]: subsets of k of the values seen so far with doubled rank sum s.
  const std::size_t max_sum = 2 * N * (N + 1) / 2 + 1;
  std::vector<std::vector<long double>> count(n + 1, std::vector<long double>(max_sum + 1, 0.0L));
  count[0][0] = 1.0L;
  for (std::size_t v = 0; v < N; ++v) {
    for (std::size_t k = std::min(n, v + 1); k >= 1; --k) {
      for (std::size_t s = max_sum; s >= rank2[v]; --s) count[k][s] += count[k - 1][s - rank2[v]];
    }
  }
  long double below = 0.0L, total = 0.0L;
  for (std::size_t s = 0; s <= max_sum; ++s) {
    total += count[n][s];
    if (s <= observed) below += count[n][s];
  }
  return static_cast<double>(below / total);
}

}  // namespace sensorimotor::testbed
