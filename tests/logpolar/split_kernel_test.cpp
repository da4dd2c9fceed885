// The row-parallel split (every compiled SIMD path) against the double-precision split_row.
#include <sensorimotor/logpolar.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace sm = sensorimotor;
namespace detail = sensorimotor::detail;

TEST(RowSplit, EveryPathFindsTheSplitOfTheDoublePrecisionReference) {
  std::vector<detail::RowSplitPath> paths{detail::RowSplitPath::baseline};
  for (const auto p : {detail::RowSplitPath::avx2, detail::RowSplitPath::avx512}) {
    if (detail::row_split_available(p)) paths.push_back(p);
  }
  EXPECT_TRUE(detail::row_split_available(detail::fastest_row_split()));
  const int n = 64, rows = 96, stride = 96;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> noise(-20.0f, 20.0f);
  std::uniform_int_distribution<int> step(0, n - 2);
  // Each row: a step of random height at a random bin, plus noise (the segmentation case).
  std::vector<float> v(static_cast<std::size_t>(n * stride));
  for (int j = 0; j < rows; ++j) {
    const int at = step(rng);
    const float height = 200.0f * (j % 3) - 100.0f;
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i * stride + j)] = (i <= at ? height : 0.0f) + noise(rng) + 110.0f;
  }
  std::vector<float> weights(static_cast<std::size_t>(n));
  for (int k = 0; k + 1 < n; ++k) weights[static_cast<std::size_t>(k)] = static_cast<float>(n) / ((k + 1.0f) * (n - 1.0f - k));
  for (const auto path : paths) {
    std::vector<float> mean(stride), total(stride), gain(stride);
    std::vector<std::int32_t> best(stride);
    detail::row_moments(path, v.data(), n, stride, rows, mean.data(), total.data());
    detail::row_best_splits(path, v.data(), n, stride, rows, mean.data(), weights.data(), gain.data(), best.data());
    int same = 0;
    for (int j = 0; j < rows; ++j) {
      std::vector<double> row(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) row[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i * stride + j)];
      const sm::TwoLevelSplit ref = sm::two_level_split(row.data(), n);
      EXPECT_NEAR(total[static_cast<std::size_t>(j)], ref.total, 1e-4 * ref.total + 1.0) << j;
      EXPECT_NEAR(gain[static_cast<std::size_t>(j)], ref.total - ref.error, 1e-4 * ref.total + 1.0) << j;
      same += best[static_cast<std::size_t>(j)] == ref.last_inner;
    }
    // Float against double: a near-tie may go to a neighbour, but not often.
    EXPECT_GE(same, rows - 2) << static_cast<int>(path);
  }
}
