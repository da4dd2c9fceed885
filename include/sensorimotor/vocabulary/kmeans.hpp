#pragma once
/// \file
/// Two-dimensional K-means (k-means++ seeding, Lloyd iterations, best of several attempts) and
/// the mean silhouette, the clustering behind the motor vocabulary (003 §3, Fig. 11).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace sensorimotor::vocabulary {

/// N × 2 points, one per row.
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2>;

/// The outcome of kmeans2(): k centroids (rows), each point's nearest centroid, and the
/// compactness Σ_i ||x_i − c_label(i)||² (cv::kmeans' return value).
struct KMeansResult {
  Points2 centroids;
  std::vector<int> labels;
  double compactness = 0.0;
  int iterations = 0;  ///< Lloyd iterations of the attempt kept
};

/// Limits shared by kmeans2() and the vocabulary.
struct KMeansLimits {
  static constexpr int max_k = 64;
  static constexpr int max_attempts = 1000;
  static constexpr int max_iterations = 1000000;
  static constexpr Eigen::Index max_points = 10000000;
  static constexpr double max_magnitude = 1e100;  ///< |coordinate| at most (squares cannot overflow)
};

namespace detail {

// Uniform in [0, 1) from 53 random bits (the same on every standard library).
inline double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Struct-of-arrays working state of one clustering: the loops over points vectorise.
class Lloyd2 {
 public:
  Lloyd2(const Points2& points, int k)
      : n_(static_cast<std::size_t>(points.rows())),
        k_(k),
        x_(points.col(0).data(), points.col(0).data() + n_),
        y_(points.col(1).data(), points.col(1).data() + n_),
        best_(n_),
        label_(n_),
        next_(n_),
        cx_(static_cast<std::size_t>(k)),
        cy_(static_cast<std::size_t>(k)),
        sx_(static_cast<std::size_t>(k)),
        sy_(static_cast<std::size_t>(k)),
        count_(static_cast<std::size_t>(k)) {}

  // Greedy k-means++ (Arthur & Vassilvitskii 2007): the first
  // centre uniform; for each next one, `trials` candidates drawn with probability ∝ D² (the
  // squared distance to the nearest centre so far), keeping the one of least total D².
  void seed(std::mt19937_64& rng, int trials = 3) {
    std::size_t first = static_cast<std::size_t>(unit(rng) * static_cast<double>(n_));
    first = std::min(first, n_ - 1);
    cx_[0] = x_[first];
    cy_[0] = y_[first];
    for (std::size_t i = 0; i < n_; ++i) best_[i] = sq(x_[i] - cx_[0], y_[i] - cy_[0]);
    double total = 0.0;
    for (std::size_t i = 0; i < n_; ++i) total += best_[i];
    trial_.resize(n_);
    chosen_.resize(n_);
    for (int c = 1; c < k_; ++c) {
      double chosen_total = std::numeric_limits<double>::infinity();
      std::size_t chosen_pick = 0;
      for (int t = 0; t < trials; ++t) {
        const std::size_t pick = draw(rng, total);
        const double px = x_[pick], py = y_[pick];
        double sum = 0.0;
        for (std::size_t i = 0; i < n_; ++i) {
          trial_[i] = std::min(best_[i], sq(x_[i] - px, y_[i] - py));
          sum += trial_[i];
        }
        if (sum < chosen_total) {
          chosen_total = sum;
          chosen_pick = pick;
          chosen_.swap(trial_);
        }
      }
      const auto cu = static_cast<std::size_t>(c);
      cx_[cu] = x_[chosen_pick];
      cy_[cu] = y_[chosen_pick];
      best_.swap(chosen_);
      total = chosen_total;
    }
  }

  // Lloyd: assign, re-centre, until no label changes or max_iterations. Returns the iterations.
  // Also stops when the compactness no longer decreases: in floating point, ties can otherwise
  // make Lloyd cycle between labellings of equal cost.
  int iterate(int max_iterations) {
    assign(label_);
    double previous = compactness();
    int it = 0;
    while (it < max_iterations) {
      ++it;
      recentre();
      assign(next_);
      if (next_ == label_) break;
      label_.swap(next_);
      const double now = compactness();
      if (!(now < previous)) break;
      previous = now;
    }
    return it;
  }

  [[nodiscard]] double compactness() const {
    double total = 0.0;
    for (std::size_t i = 0; i < n_; ++i) total += best_[i];
    return total;
  }

  void result(KMeansResult& out) const {
    out.centroids.resize(k_, 2);
    for (int c = 0; c < k_; ++c) {
      out.centroids(c, 0) = cx_[static_cast<std::size_t>(c)];
      out.centroids(c, 1) = cy_[static_cast<std::size_t>(c)];
    }
    out.labels = label_;
    out.compactness = compactness();
  }

 private:
  static double sq(double dx, double dy) { return dx * dx + dy * dy; }

  // A point index drawn with probability best_[i] / total (uniform when every D² is 0).
  std::size_t draw(std::mt19937_64& rng, double total) const {
    if (!(total > 0.0)) return std::min(static_cast<std::size_t>(unit(rng) * static_cast<double>(n_)), n_ - 1);
    double r = unit(rng) * total;
    for (std::size_t i = 0; i < n_; ++i) {
      r -= best_[i];
      if (r < 0.0) return i;
    }
    std::size_t last = n_ - 1;  // rounding left r >= 0: the last point of positive D²
    while (best_[last] == 0.0 && last > 0) --last;
    return last;
  }

  // Nearest centre of every point into `labels` (ties to the lower index), D² into best_.
  void assign(std::vector<int>& labels) {
    std::fill(best_.begin(), best_.end(), std::numeric_limits<double>::infinity());
    for (int c = 0; c < k_; ++c) {
      const double cx = cx_[static_cast<std::size_t>(c)], cy = cy_[static_cast<std::size_t>(c)];
      double* best = best_.data();
      int* label = labels.data();
      const double* x = x_.data();
      const double* y = y_.data();
      for (std::size_t i = 0; i < n_; ++i) {
        const double d = (x[i] - cx) * (x[i] - cx) + (y[i] - cy) * (y[i] - cy);
        const bool closer = d < best[i];
        best[i] = closer ? d : best[i];
        label[i] = closer ? c : label[i];
      }
    }
  }

  // Centroids = means of their points; an empty cluster takes the point farthest from its
  // centroid (which then leaves its old cluster's mean).
  void recentre() {
    std::fill(sx_.begin(), sx_.end(), 0.0);
    std::fill(sy_.begin(), sy_.end(), 0.0);
    std::fill(count_.begin(), count_.end(), std::size_t{0});
    for (std::size_t i = 0; i < n_; ++i) {
      const auto c = static_cast<std::size_t>(label_[i]);
      sx_[c] += x_[i];
      sy_[c] += y_[i];
      ++count_[c];
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(k_); ++c) {
      if (count_[c] > 0) continue;
      std::size_t far = 0;
      for (std::size_t i = 1; i < n_; ++i) {
        if (best_[i] > best_[far]) far = i;
      }
      const auto from = static_cast<std::size_t>(label_[far]);
      if (count_[from] > 1) {
        sx_[from] -= x_[far];
        sy_[from] -= y_[far];
        --count_[from];
        label_[far] = static_cast<int>(c);
        sx_[c] = x_[far];
        sy_[c] = y_[far];
        count_[c] = 1;
      }
      best_[far] = 0.0;
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(k_); ++c) {
      if (count_[c] == 0) continue;  // only when fewer distinct points than k: keep the centre
      const double inv = 1.0 / static_cast<double>(count_[c]);
      cx_[c] = sx_[c] * inv;
      cy_[c] = sy_[c] * inv;
    }
  }

  std::size_t n_;
  int k_;
  std::vector<double> x_, y_, best_, trial_, chosen_;
  std::vector<int> label_, next_;
  std::vector<double> cx_, cy_, sx_, sy_;
  std::vector<std::size_t> count_;
};

inline void check_points(const Points2& points, const char* fn) {
  if (points.rows() < 1) check::fail(fn, "samples", "must hold at least one row", "0 rows");
  if (points.rows() > KMeansLimits::max_points) {
    check::fail(fn, "samples", "must hold at most " + std::to_string(KMeansLimits::max_points) + " rows",
                std::to_string(points.rows()) + " rows");
  }
  for (Eigen::Index r = 0; r < points.rows(); ++r) {
    for (Eigen::Index c = 0; c < 2; ++c) {
      if (!(std::abs(points(r, c)) <= KMeansLimits::max_magnitude)) {
        check::fail(fn, "samples", "must be finite with magnitude <= 1e100",
                    check::to_text(points(r, c)) + " at (" + std::to_string(r) + ", " + std::to_string(c) + ")");
      }
    }
  }
}

}  // namespace detail

/// K-means of `points` into k clusters: per attempt, greedy k-means++ seeding (2 + ⌊ln k⌋
/// candidates per centre, Arthur & Vassilvitskii's choice; cv::kmeans' KMEANS_PP_CENTERS takes 3),
/// then Lloyd iterations until no label changes, the compactness stops decreasing, or
/// max_iterations; the attempt of least compactness is returned (ties: the first). Deterministic
/// in `seed` (one std::mt19937_64 drawn through all attempts). A cluster left empty takes the
/// point farthest from its centre. O(attempts · iterations · N k).
/// \throws InvalidArgument when points is empty or holds a value not finite or beyond 1e100, k is not in
///         [1, min(N, max_k)], attempts not in [1, max_attempts], max_iterations not in [1, 1e6].
[[nodiscard]] inline KMeansResult kmeans2(const Points2& points, int k, std::uint64_t seed, int attempts,
                                          int max_iterations = 100) {
  constexpr const char* fn = "vocabulary::kmeans2";
  detail::check_points(points, fn);
  if (k < 1 || k > KMeansLimits::max_k || static_cast<Eigen::Index>(k) > points.rows()) {
    check::fail(fn, "k",
                "must be in [1, " + std::to_string(KMeansLimits::max_k) + "] and at most the number of samples (" +
                    std::to_string(points.rows()) + ")",
                std::to_string(k));
  }
  if (attempts < 1 || attempts > KMeansLimits::max_attempts) {
    check::fail(fn, "attempts", "must be in [1, " + std::to_string(KMeansLimits::max_attempts) + "]",
                std::to_string(attempts));
  }
  if (max_iterations < 1 || max_iterations > KMeansLimits::max_iterations) {
    check::fail(fn, "max_iterations", "must be in [1, 1000000]", std::to_string(max_iterations));
  }
  std::mt19937_64 rng(seed);
  detail::Lloyd2 lloyd(points, k);
  KMeansResult best;
  best.compactness = std::numeric_limits<double>::infinity();
  for (int a = 0; a < attempts; ++a) {
    lloyd.seed(rng, 2 + static_cast<int>(std::log(static_cast<double>(k))));
    const int iterations = lloyd.iterate(max_iterations);
    if (lloyd.compactness() < best.compactness || a == 0) {
      lloyd.result(best);
      best.iterations = iterations;
    }
  }
  return best;
}

/// The mean silhouette (Rousseeuw 1987) of a labelling: s_i = (b_i − a_i) / max(a_i, b_i), a_i
/// the mean distance from x_i to the other points of its cluster, b_i the least mean distance to
/// another cluster's points; s_i = 0 for a point alone in its cluster. In [−1, 1]; 0 when every
/// point shares one cluster. O(N²).
/// \throws InvalidArgument when labels and points differ in length or a label is negative.
[[nodiscard]] inline double mean_silhouette(const Points2& points, const std::vector<int>& labels) {
  constexpr const char* fn = "vocabulary::mean_silhouette";
  const auto n = static_cast<std::size_t>(points.rows());
  if (labels.size() != n) {
    check::fail(fn, "labels", "must hold one label per point (" + std::to_string(n) + ")", std::to_string(labels.size()));
  }
  if (n == 0) return 0.0;
  int k = 0;
  for (const int l : labels) {
    if (l < 0 || l >= KMeansLimits::max_k) check::fail(fn, "labels", "must be in [0, 64)", std::to_string(l));
    k = std::max(k, l + 1);
  }
  std::vector<std::size_t> size(static_cast<std::size_t>(k), 0);
  for (const int l : labels) ++size[static_cast<std::size_t>(l)];
  std::vector<double> sum(static_cast<std::size_t>(k));
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    std::fill(sum.begin(), sum.end(), 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = points(static_cast<Eigen::Index>(i), 0) - points(static_cast<Eigen::Index>(j), 0);
      const double dy = points(static_cast<Eigen::Index>(i), 1) - points(static_cast<Eigen::Index>(j), 1);
      sum[static_cast<std::size_t>(labels[j])] += std::sqrt(dx * dx + dy * dy);
    }
    const auto own = static_cast<std::size_t>(labels[i]);
    if (size[own] < 2) continue;
    const double a = sum[own] / static_cast<double>(size[own] - 1);
    double b = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < static_cast<std::size_t>(k); ++c) {
      if (c != own && size[c] > 0) b = std::min(b, sum[c] / static_cast<double>(size[c]));
    }
    if (!std::isfinite(b)) continue;
    const double m = std::max(a, b);
    total += m > 0.0 ? (b - a) / m : 0.0;
  }
  return total / static_cast<double>(n);
}

}  // namespace sensorimotor::vocabulary
