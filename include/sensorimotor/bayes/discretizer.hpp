#pragma once
/// \file
/// Nearest-prototype discretisation of continuous features into observation levels (002 §5).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor {

/// Maps each feature F_i to an observation level O_i ∈ {0, …, K_i − 1} by its nearest prototype
/// (002 §5: "the Nearest Neighbour Method … to classify the observation O_i ∈ {0, 1, 2}, with 0
/// the lowest and 2 the highest intensity").
///
/// Feature i has K_i prototypes p_i0 <= p_i1 <= … (ascending, so level 0 is the lowest
/// intensity); O_i = argmin_k |F_i − p_ik|, equal distances going to the lower level. learn()
/// finds the prototypes from recorded features (the paper's "data partitions … obtained from the
/// statistical analysis of the information flow"): per feature, one-dimensional K-means (Lloyd)
/// started at the quantiles (k + ½)/K of the samples, until no sample changes level. Copies are
/// plain values.
class Discretizer {
 public:
  static constexpr std::size_t max_features = 64;
  static constexpr int max_levels = 16;
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;

  /// Parameters of learn().
  struct Params {
    int levels = 3;             ///< K for every feature (002: 3), in [2, max_levels]
    int max_iterations = 100;   ///< Lloyd iterations per feature, in [1, 1e6]
    void validate() const {
      constexpr const char* fn = "Discretizer::Params::validate";
      if (levels < 2 || levels > max_levels) {
        check::fail(fn, "levels", "must be in [2, " + std::to_string(max_levels) + "]", std::to_string(levels));
      }
      if (max_iterations < 1 || max_iterations > 1000000) {
        check::fail(fn, "max_iterations", "must be in [1, 1000000]", std::to_string(max_iterations));
      }
    }
  };

  /// A discretiser from prototypes: prototypes[i] holds feature i's K_i values.
  /// \throws InvalidArgument when there are no or more than max_features features, a feature has
  /// fewer than 2 or more than max_levels prototypes, a prototype is not finite, or a feature's
  /// prototypes are not ascending.
  explicit Discretizer(std::vector<std::vector<double>> prototypes) : prototypes_(std::move(prototypes)) {
    check_prototypes(prototypes_, "Discretizer");
  }

  /// Prototypes learned from `samples` (N × F: row n is one observation of the F features).
  /// Deterministic; allocates O(N F).
  /// \throws InvalidArgument when samples has no row, no or more than max_features columns, a
  /// non-finite entry, or params are invalid.
  [[nodiscard]] static Discretizer learn(const Eigen::Ref<const Eigen::MatrixXd>& samples) { return learn(samples, Params()); }
  [[nodiscard]] static Discretizer learn(const Eigen::Ref<const Eigen::MatrixXd>& samples, const Params& params) {
    constexpr const char* fn = "Discretizer::learn";
    params.validate();
    if (samples.rows() < 1) check::fail(fn, "samples", "must have at least one row", "0 rows");
    check_feature_count(static_cast<std::size_t>(samples.cols()), fn, "samples.cols()");
    for (Eigen::Index c = 0; c < samples.cols(); ++c) {
      for (Eigen::Index r = 0; r < samples.rows(); ++r) {
        if (!std::isfinite(samples(r, c))) {
          check::fail(fn, "samples", "must be finite",
                      check::to_text(samples(r, c)) + " at (" + std::to_string(r) + ", " + std::to_string(c) + ")");
        }
      }
    }
    std::vector<std::vector<double>> prototypes(static_cast<std::size_t>(samples.cols()));
    std::vector<double> sorted(static_cast<std::size_t>(samples.rows()));
    for (Eigen::Index c = 0; c < samples.cols(); ++c) {
      for (Eigen::Index r = 0; r < samples.rows(); ++r) sorted[static_cast<std::size_t>(r)] = samples(r, c);
      std::sort(sorted.begin(), sorted.end());
      prototypes[static_cast<std::size_t>(c)] = lloyd(sorted, params.levels, params.max_iterations);
    }
    return Discretizer(std::move(prototypes));
  }

  [[nodiscard]] std::size_t features() const { return prototypes_.size(); }
  /// K_i. \throws InvalidArgument when i >= features().
  [[nodiscard]] int levels(std::size_t i) const { return static_cast<int>(prototypes(i).size()); }
  /// Feature i's prototypes, ascending. \throws InvalidArgument when i >= features().
  [[nodiscard]] const std::vector<double>& prototypes(std::size_t i) const {
    if (i >= prototypes_.size()) {
      check::fail("Discretizer::prototypes", "i", "must be < features() = " + std::to_string(prototypes_.size()), std::to_string(i));
    }
    return prototypes_[i];
  }
  /// Every feature's K_i, in order.
  [[nodiscard]] std::vector<int> level_counts() const {
    std::vector<int> k;
    for (const auto& p : prototypes_) k.push_back(static_cast<int>(p.size()));
    return k;
  }

  /// O_i for value v of feature i.
  /// \throws InvalidArgument when i >= features() or v is not finite.
  [[nodiscard]] int level(std::size_t i, double v) const {
    constexpr const char* fn = "Discretizer::level";
    if (i >= prototypes_.size()) {
      check::fail(fn, "i", "must be < features() = " + std::to_string(prototypes_.size()), std::to_string(i));
    }
    check::finite(v, fn, "v");
    return level_unchecked(i, v);
  }

  /// O = (O_1 … O_F) for the feature vector f, written into `levels` (size F). No allocation.
  /// \throws InvalidArgument when a size differs from features() or f is not finite.
  void discretize(const Eigen::Ref<const Eigen::VectorXd>& f, Eigen::Ref<Eigen::VectorXi> levels) const {
    constexpr const char* fn = "Discretizer::discretize";
    check::vector_size(f, static_cast<Eigen::Index>(prototypes_.size()), fn, "f");
    check::vector_size(levels, static_cast<Eigen::Index>(prototypes_.size()), fn, "levels");
    check::finite(f, fn, "f");
    for (std::size_t i = 0; i < prototypes_.size(); ++i) levels[static_cast<Eigen::Index>(i)] = level_unchecked(i, f[static_cast<Eigen::Index>(i)]);
  }

  /// The same in a new vector.
  [[nodiscard]] Eigen::VectorXi discretize(const Eigen::Ref<const Eigen::VectorXd>& f) const {
    Eigen::VectorXi out(static_cast<Eigen::Index>(prototypes_.size()));
    discretize(f, out);
    return out;
  }

  /// Writes the prototypes through cv::FileStorage (YAML, JSON or XML by the extension, optional
  /// .gz) with `format: sensorimotor.Discretizer` and `version: 1`; doubles round-trip exactly.
  /// \throws InvalidArgument when the file cannot be written.
  void save(const std::string& path) const;

  /// Reads a file written by save().
  /// \throws InvalidArgument when the file cannot be read, is of another format or version, or
  /// holds prototypes the constructor rejects.
  [[nodiscard]] static Discretizer load(const std::string& path);

  /// The checks of the constructor, for a loader or a caller (function names the caller).
  static void check_prototypes(const std::vector<std::vector<double>>& prototypes, const char* function) {
    check_feature_count(prototypes.size(), function, "prototypes.size()");
    for (std::size_t i = 0; i < prototypes.size(); ++i) {
      const std::vector<double>& p = prototypes[i];
      const std::string name = "prototypes[" + std::to_string(i) + "]";
      if (p.size() < 2 || p.size() > static_cast<std::size_t>(max_levels)) {
        check::fail(function, name, "must have 2 to " + std::to_string(max_levels) + " prototypes", std::to_string(p.size()));
      }
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (!std::isfinite(p[k])) check::fail(function, name, "must be finite", check::to_text(p[k]) + " at " + std::to_string(k));
        if (k > 0 && !(p[k] >= p[k - 1])) {
          check::fail(function, name, "must be ascending",
                      check::to_text(p[k - 1]) + " then " + check::to_text(p[k]) + " at " + std::to_string(k));
        }
      }
    }
  }

 private:
  static void check_feature_count(std::size_t n, const char* function, const char* argument) {
    if (n < 1 || n > max_features) {
      check::fail(function, argument, "must be in [1, " + std::to_string(max_features) + "]", std::to_string(n));
    }
  }

  // argmin_k |v − p_k|, the first (lowest) of equals.
  [[nodiscard]] int level_unchecked(std::size_t i, double v) const {
    const std::vector<double>& p = prototypes_[i];
    int best = 0;
    double best_d = std::abs(v - p[0]);
    for (std::size_t k = 1; k < p.size(); ++k) {
      const double d = std::abs(v - p[k]);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
    return best;
  }

  // One-dimensional K-means over sorted values: prototypes start at the quantiles (k + ½)/K,
  // each iteration assigns every value to its nearest prototype (ties to the lower) and moves
  // each prototype to the mean of its values (an empty level keeps its prototype).
  static std::vector<double> lloyd(const std::vector<double>& sorted, int levels, int max_iterations) {
    const std::size_t n = sorted.size(), K = static_cast<std::size_t>(levels);
    std::vector<double> p(K);
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t at = std::min(n - 1, static_cast<std::size_t>((static_cast<double>(k) + 0.5) * static_cast<double>(n) / static_cast<double>(K)));
      p[k] = sorted[at];
    }
    std::vector<std::size_t> begin(K + 1), previous;
    for (int it = 0; it < max_iterations; ++it) {
      // Sorted values and ascending prototypes: level k holds a contiguous range [begin_k, begin_{k+1}).
      begin[0] = 0;
      for (std::size_t k = 1; k < K; ++k) {
        const double cut = p[k - 1] / 2.0 + p[k] / 2.0;
        begin[k] = static_cast<std::size_t>(std::upper_bound(sorted.begin() + static_cast<std::ptrdiff_t>(begin[k - 1]), sorted.end(), cut) - sorted.begin());
      }
      begin[K] = n;
      if (begin == previous) break;
      previous = begin;
      for (std::size_t k = 0; k < K; ++k) {
        if (begin[k + 1] == begin[k]) continue;
        // Running mean by halves: stays within the range's values, never overflows.
        double mean = 0.0;
        for (std::size_t j = begin[k]; j < begin[k + 1]; ++j) {
          mean += (sorted[j] / 2.0 - mean / 2.0) * (2.0 / static_cast<double>(j - begin[k] + 1));
        }
        p[k] = std::clamp(mean, sorted[begin[k]], sorted[begin[k + 1] - 1]);
      }
      for (std::size_t k = 1; k < K; ++k) p[k] = std::max(p[k], p[k - 1]);  // rounding must not reorder them
    }
    return p;
  }

  std::vector<std::vector<double>> prototypes_;
};

}  // namespace sensorimotor
