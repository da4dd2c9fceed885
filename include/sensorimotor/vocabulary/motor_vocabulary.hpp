#pragma once
/// \file
/// The purposive motor vocabulary learned by imitation (003 §3, Fig. 11, Table 2): K-means
/// clusters of (T_y, ω_z) egomotion samples, named motor words, classification and dual words.

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/vocabulary/kmeans.hpp>
#include <sensorimotor/vocabulary/storage.hpp>

#include <Eigen/Core>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor::vocabulary {

/// One motor word: a centroid in the motor space (T_y, ω_z) of the samples (the caller's units,
/// e.g. |T| = 1 and deg/s as in Table 2), its name, and how many training samples it took in.
struct MotorWord {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< (T_y, ω_z), sample units
  std::string label;                                   ///< "front", "left turn", … (renamable)
  std::size_t support = 0;                             ///< training samples classified to it
};

/// Parameters of learn() and learn_auto().
struct MotorVocabularyParams {
  int max_iterations = 100;  ///< Lloyd iterations per attempt, in [1, 1e6]
  /// The outlier threshold, normalised units: outlier_sigmas × the RMS distance of the training
  /// samples to their centroids. In (0, 1e6].
  double outlier_sigmas = 3.0;
  /// A centroid coordinate counts as 0 when labelling if |c| < zero_fraction × the largest |c|
  /// of that axis over the words (Table 2: T_y ≈ ±1 or 0, front's ω_z = 0.05 vs 4.5). In [0, 1).
  double zero_fraction = 0.25;
  int auto_k_min = 2;                      ///< learn_auto(): smallest k tried, >= 2
  int auto_k_max = 12;                     ///< learn_auto(): largest k tried, <= KMeansLimits::max_k
  std::size_t silhouette_samples = 2000;   ///< learn_auto(): samples the silhouette is computed on
  void validate() const {
    constexpr const char* fn = "MotorVocabulary::Params::validate";
    if (max_iterations < 1 || max_iterations > KMeansLimits::max_iterations) {
      check::fail(fn, "max_iterations", "must be in [1, 1000000]", std::to_string(max_iterations));
    }
    if (!(outlier_sigmas > 0.0 && outlier_sigmas <= 1e6)) check::fail(fn, "outlier_sigmas", "must be in (0, 1e6]", check::to_text(outlier_sigmas));
    if (!(zero_fraction >= 0.0 && zero_fraction < 1.0)) check::fail(fn, "zero_fraction", "must be in [0, 1)", check::to_text(zero_fraction));
    if (auto_k_min < 2 || auto_k_min > KMeansLimits::max_k) check::fail(fn, "auto_k_min", "must be in [2, 64]", std::to_string(auto_k_min));
    if (auto_k_max < auto_k_min || auto_k_max > KMeansLimits::max_k) {
      check::fail(fn, "auto_k_max", "must be in [auto_k_min, 64]", std::to_string(auto_k_max));
    }
    if (silhouette_samples < 2 || silhouette_samples > 20000) {
      check::fail(fn, "silhouette_samples", "must be in [2, 20000]", std::to_string(silhouette_samples));
    }
  }
};

/// A motor vocabulary: k motor words over the (T_y, ω_z) plane of a differential robot (003 §3;
/// T_x, the small sideways slip, is left out as the paper does).
///
/// Samples are normalised per axis, z = (s − μ) / σ with μ, σ the training mean and standard
/// deviation of each axis (σ = 1 for a constant axis), so that T_y (unit norm) and ω_z (deg/s)
/// weigh alike. learn() runs kmeans2() in that space (k-means++, Lloyd, best of `attempts` by
/// compactness). A sample is classified to the word whose normalised centroid is nearest in
/// Euclidean distance (the paper's discriminant), and is an outlier (Fig. 11, grey points) when
/// that distance exceeds outlier_distance(). Labels come from the centroid's signs as in Table 2
/// (front / back from T_y, left / right turn from ω_z > 0 / < 0, counter-clockwise positive,
/// stopped for both ≈ 0; a coordinate is ≈ 0 within zero_band()); the user may rename them.
/// dual(w), used to run a link backwards, is the word of the opposite sign class (front ↔ back,
/// left turn ↔ right turn, front left ↔ back right, …, stopped ↔ stopped) nearest the opposite
/// motion −c_w, if the vocabulary has one. Copies are plain values.
class MotorVocabulary {
 public:
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;
  static constexpr int max_words = KMeansLimits::max_k;
  static constexpr std::size_t max_label_length = 64;

  using Params = MotorVocabularyParams;

  /// The nearest word of a sample and its distance in the normalised space.
  struct Nearest {
    int word = 0;
    double distance = 0.0;
  };

  /// A vocabulary from its parts (as load() reads them). `mean`, `scale` are the per-axis
  /// normalisation (scale > 0), `zero_band` the per-axis |value| below which a coordinate's sign
  /// is 0 (sample units, >= 0); labels must be unique, 1 to 64 characters of [A-Za-z0-9 _.()-]
  /// with at least one letter and no space at either end.
  /// \throws InvalidArgument when words is empty or holds more than max_words, a number is not
  ///         finite, a scale is not > 0, zero_band or outlier_distance is negative, or a label is
  ///         invalid.
  MotorVocabulary(std::vector<MotorWord> words, const Eigen::Vector2d& mean, const Eigen::Vector2d& scale,
                  const Eigen::Vector2d& zero_band, double outlier_distance, double compactness = 0.0,
                  std::size_t training_outliers = 0)
      : words_(std::move(words)),
        mean_(mean),
        scale_(scale),
        zero_band_(zero_band),
        outlier_distance_(outlier_distance),
        compactness_(compactness),
        training_outliers_(training_outliers) {
    constexpr const char* fn = "MotorVocabulary";
    if (words_.empty() || words_.size() > static_cast<std::size_t>(max_words)) {
      check::fail(fn, "words", "must hold 1 to 64 words", std::to_string(words_.size()));
    }
    check::finite(mean_, fn, "mean");
    if (!(scale_.x() > 0.0 && scale_.y() > 0.0) || !std::isfinite(scale_.x()) || !std::isfinite(scale_.y())) {
      check::fail(fn, "scale", "must be > 0 and finite", check::to_text(scale_.x()) + ", " + check::to_text(scale_.y()));
    }
    check::non_negative(zero_band_.x(), fn, "zero_band");
    check::non_negative(zero_band_.y(), fn, "zero_band");
    check::non_negative(outlier_distance_, fn, "outlier_distance");
    check::non_negative(compactness_, fn, "compactness");
    for (std::size_t w = 0; w < words_.size(); ++w) {
      check::finite(words_[w].centroid, fn, "words[" + std::to_string(w) + "].centroid");
      // The normalised centroid must be finite too (a huge centroid over a tiny scale is not).
      check::finite(normalise(words_[w].centroid), fn, "words[" + std::to_string(w) + "].centroid / scale");
      check_label(words_[w].label, static_cast<int>(w), fn);
    }
  }

  /// Learns k words from `samples` (N × 2, columns T_y and ω_z) with seed `seed` and `attempts`
  /// k-means++ restarts; the one of least compactness is kept. Deterministic in the seed.
  /// \throws InvalidArgument when samples is not N × 2 with N >= 1, holds a non-finite value,
  ///         k is not in [1, min(N, 64)], attempts is not in [1, 1000], or params are invalid.
  [[nodiscard]] static MotorVocabulary learn(const Eigen::Ref<const Eigen::MatrixXd>& samples, int k, std::uint64_t seed,
                                             int attempts = 5, const Params& params = Params()) {
    constexpr const char* fn = "MotorVocabulary::learn";
    params.validate();
    Points2 z;
    Eigen::Vector2d mean, scale;
    normalise_training(samples, fn, z, mean, scale);
    if (k < 1 || k > max_words || static_cast<Eigen::Index>(k) > z.rows()) {
      check::fail(fn, "k", "must be in [1, 64] and at most the number of samples (" + std::to_string(z.rows()) + ")",
                  std::to_string(k));
    }
    if (attempts < 1 || attempts > KMeansLimits::max_attempts) {
      check::fail(fn, "attempts", "must be in [1, 1000]", std::to_string(attempts));
    }
    return from_clusters(kmeans2(z, k, seed, attempts, params.max_iterations), z, mean, scale, params);
  }

  /// Learns the vocabulary with k chosen automatically: every k in [auto_k_min, auto_k_max]
  /// (capped at N − 1) is clustered as learn() does, and the k of highest mean silhouette
  /// (mean_silhouette(), computed on at most silhouette_samples samples drawn with the seed)
  /// is kept; ties go to the smaller k. The silhouette of the kept k is in `silhouette`.
  /// \throws InvalidArgument as learn(), and when N <= auto_k_min.
  [[nodiscard]] static MotorVocabulary learn_auto(const Eigen::Ref<const Eigen::MatrixXd>& samples, std::uint64_t seed,
                                                  int attempts = 5, const Params& params = Params(),
                                                  double* silhouette = nullptr) {
    constexpr const char* fn = "MotorVocabulary::learn_auto";
    params.validate();
    Points2 z;
    Eigen::Vector2d mean, scale;
    normalise_training(samples, fn, z, mean, scale);
    if (z.rows() <= params.auto_k_min) {
      check::fail(fn, "samples", "must hold more rows than auto_k_min (" + std::to_string(params.auto_k_min) + ")",
                  std::to_string(z.rows()) + " rows");
    }
    if (attempts < 1 || attempts > KMeansLimits::max_attempts) {
      check::fail(fn, "attempts", "must be in [1, 1000]", std::to_string(attempts));
    }
    // The silhouette subsample: a seeded partial Fisher–Yates shuffle of the row indices.
    const auto n = static_cast<std::size_t>(z.rows());
    const std::size_t m = std::min(n, params.silhouette_samples);
    std::vector<std::size_t> rows(n);
    for (std::size_t i = 0; i < n; ++i) rows[i] = i;
    std::mt19937_64 rng(seed ^ 0x5851f42d4c957f2dULL);
    for (std::size_t i = 0; i < m; ++i) std::swap(rows[i], rows[i + static_cast<std::size_t>(detail::unit(rng) * static_cast<double>(n - i))]);
    Points2 sub(static_cast<Eigen::Index>(m), 2);
    for (std::size_t i = 0; i < m; ++i) sub.row(static_cast<Eigen::Index>(i)) = z.row(static_cast<Eigen::Index>(rows[i]));
    std::vector<int> sub_labels(m);

    const int k_max = static_cast<int>(std::min<Eigen::Index>(params.auto_k_max, z.rows() - 1));
    KMeansResult best;
    double best_s = -std::numeric_limits<double>::infinity();
    for (int k = params.auto_k_min; k <= k_max; ++k) {
      KMeansResult r = kmeans2(z, k, seed, attempts, params.max_iterations);
      for (std::size_t i = 0; i < m; ++i) sub_labels[i] = r.labels[rows[i]];
      const double s = mean_silhouette(sub, sub_labels);
      if (s > best_s || k == params.auto_k_min) {
        best_s = s;
        best = std::move(r);
      }
    }
    if (silhouette != nullptr) *silhouette = best_s;
    return from_clusters(best, z, mean, scale, params);
  }

  [[nodiscard]] int size() const { return static_cast<int>(words_.size()); }
  [[nodiscard]] const std::vector<MotorWord>& words() const { return words_; }
  /// \throws InvalidArgument when id is not a word id.
  [[nodiscard]] const MotorWord& word(int id) const {
    check_id(id, "MotorVocabulary::word", "id");
    return words_[static_cast<std::size_t>(id)];
  }
  [[nodiscard]] const Eigen::Vector2d& mean() const { return mean_; }
  [[nodiscard]] const Eigen::Vector2d& scale() const { return scale_; }
  /// Per axis, the |value| within which a coordinate's sign counts as 0 (sample units).
  [[nodiscard]] const Eigen::Vector2d& zero_band() const { return zero_band_; }
  /// The signs (−1, 0, +1) of (T_y, ω_z) with zero_band().
  [[nodiscard]] Eigen::Vector2i sign_class(const Eigen::Vector2d& sample) const {
    const auto sign = [](double v, double band) { return std::abs(v) <= band ? 0 : (v > 0 ? 1 : -1); };
    return {sign(sample.x(), zero_band_.x()), sign(sample.y(), zero_band_.y())};
  }
  /// The outlier threshold, normalised units.
  [[nodiscard]] double outlier_distance() const { return outlier_distance_; }
  /// Σ ||z_i − c_label(i)||² of the training samples, normalised units.
  [[nodiscard]] double compactness() const { return compactness_; }
  /// Training samples farther than outlier_distance() from every centroid.
  [[nodiscard]] std::size_t training_outliers() const { return training_outliers_; }

  /// Renames word `id`.
  /// \throws InvalidArgument on an unknown id, an invalid label or one another word holds.
  void rename(int id, const std::string& label) {
    constexpr const char* fn = "MotorVocabulary::rename";
    check_id(id, fn, "id");
    const std::string old = std::move(words_[static_cast<std::size_t>(id)].label);
    words_[static_cast<std::size_t>(id)].label = label;
    try {
      check_label(label, id, fn);
    } catch (...) {
      words_[static_cast<std::size_t>(id)].label = old;
      throw;
    }
  }

  /// The id of the word labelled `label`, if any.
  [[nodiscard]] std::optional<int> find(const std::string& label) const {
    for (std::size_t w = 0; w < words_.size(); ++w) {
      if (words_[w].label == label) return static_cast<int>(w);
    }
    return std::nullopt;
  }

  /// (s − μ) / σ per axis.
  [[nodiscard]] Eigen::Vector2d normalise(const Eigen::Vector2d& sample) const {
    return (sample - mean_).cwiseQuotient(scale_);
  }

  /// The word nearest `sample` (T_y, ω_z) and its normalised distance; ties to the lower id.
  /// \throws InvalidArgument when sample is not finite.
  [[nodiscard]] Nearest nearest(const Eigen::Vector2d& sample) const {
    check::finite(sample, "MotorVocabulary::nearest", "sample");
    return nearest_normalised(normalise(sample));
  }

  /// The word of `sample`, or nothing for an outlier (nearest distance > outlier_distance()).
  /// \throws InvalidArgument when sample is not finite.
  [[nodiscard]] std::optional<int> classify(const Eigen::Vector2d& sample) const {
    check::finite(sample, "MotorVocabulary::classify", "sample");
    const Nearest n = nearest_normalised(normalise(sample));
    if (!(n.distance <= outlier_distance_)) return std::nullopt;
    return n.word;
  }

  /// The dual of word `id`: among the words whose sign class is the opposite of its own, the one
  /// nearest the opposite motion −c (normalised distance, ties to the lower id); nothing when the
  /// vocabulary has no such word (the demonstrator never made that motion). stopped is its own
  /// dual.
  /// \throws InvalidArgument on an unknown id.
  [[nodiscard]] std::optional<int> dual(int id) const {
    check_id(id, "MotorVocabulary::dual", "id");
    const Eigen::Vector2d opposite = -words_[static_cast<std::size_t>(id)].centroid;
    const Eigen::Vector2i target = sign_class(opposite);
    const Eigen::Vector2d z = normalise(opposite);
    std::optional<int> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t w = 0; w < words_.size(); ++w) {
      if (sign_class(words_[w].centroid) != target) continue;
      const double d = (normalise(words_[w].centroid) - z).squaredNorm();
      if (!best || d < best_d) {
        best = static_cast<int>(w);
        best_d = d;
      }
    }
    return best;
  }

  /// Writes the vocabulary (format "sensorimotor.MotorVocabulary", format_version) to a
  /// cv::FileStorage file; the extension picks YAML, JSON or XML.
  /// \throws InvalidArgument when the file cannot be written.
  void save(const std::string& path) const {
    cv::FileStorage fs;
    sensorimotor::detail::storage::open_for_writing(fs, path, "MotorVocabulary::save");
    fs << "format" << kFormat << "version" << format_version;
    fs << "mean" << "[" << mean_.x() << mean_.y() << "]";
    fs << "scale" << "[" << scale_.x() << scale_.y() << "]";
    fs << "zero_band" << "[" << zero_band_.x() << zero_band_.y() << "]";
    fs << "outlier_distance" << outlier_distance_ << "compactness" << compactness_;
    fs << "training_outliers" << static_cast<double>(training_outliers_);
    fs << "words" << "[";
    for (const MotorWord& w : words_) {
      fs << "{" << "label" << w.label << "t_y" << w.centroid.x() << "omega_z" << w.centroid.y();
      fs << "support" << static_cast<double>(w.support) << "}";
    }
    fs << "]";
    fs.release();
  }

  /// Reads a file written by save().
  /// \throws InvalidArgument when the file is missing, not text, malformed, of another format or
  ///         version, or describes an invalid vocabulary (see the constructor).
  [[nodiscard]] static MotorVocabulary load(const std::string& path) {
    constexpr const char* fn = "MotorVocabulary::load";
    cv::FileStorage fs;
    sensorimotor::detail::storage::open_for_reading(fs, path, fn);
    try {
      sensorimotor::detail::storage::check_header(fs, kFormat, format_version, fn);
      const Eigen::Vector2d mean = read_pair(fs["mean"], "mean", fn);
      const Eigen::Vector2d scale = read_pair(fs["scale"], "scale", fn);
      const Eigen::Vector2d zero_band = read_pair(fs["zero_band"], "zero_band", fn);
      const double outlier = detail::read_number(fs["outlier_distance"], "outlier_distance", fn);
      const double compactness = detail::read_number(fs["compactness"], "compactness", fn);
      const std::size_t outliers = read_count(fs["training_outliers"], "training_outliers", fn);
      const cv::FileNode node = fs["words"];
      const std::size_t n = detail::read_sequence(node, "words", static_cast<std::size_t>(max_words), fn);
      std::vector<MotorWord> words(n);
      for (std::size_t w = 0; w < n; ++w) {
        const cv::FileNode item = node[static_cast<int>(w)];
        const std::string name = "words[" + std::to_string(w) + "]";
        if (!item.isMap()) check::fail(fn, name, "must be a map", "another node");
        words[w].label = detail::read_text(item["label"], name + ".label", fn);
        words[w].centroid = {detail::read_number(item["t_y"], name + ".t_y", fn),
                             detail::read_number(item["omega_z"], name + ".omega_z", fn)};
        words[w].support = read_count(item["support"], name + ".support", fn);
      }
      return MotorVocabulary(std::move(words), mean, scale, zero_band, outlier, compactness, outliers);
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      if (what.compare(0, std::strlen(fn), fn) == 0) throw;
      check::fail(fn, "path", "must describe a valid vocabulary", "'" + path + "' (" + what + ")");
    } catch (const cv::Exception& e) {
      check::fail(fn, "path", "must name a well-formed vocabulary file", "'" + path + "' (" + e.what() + ")");
    }
  }

 private:
  static constexpr const char* kFormat = "sensorimotor.MotorVocabulary";

  void check_id(int id, const char* fn, const char* argument) const {
    if (id < 0 || id >= size()) {
      check::fail(fn, argument, "must be a word id in [0, " + std::to_string(size()) + ")", std::to_string(id));
    }
  }

  void check_label(const std::string& label, int id, const char* fn) const {
    const std::string name = "words[" + std::to_string(id) + "].label";
    if (label.empty() || label.size() > max_label_length) {
      check::fail(fn, name, "must hold 1 to 64 characters", std::to_string(label.size()) + " characters");
    }
    for (const char c : label) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == ' ' ||
                      c == '_' || c == '.' || c == '(' || c == ')' || c == '-';
      if (!ok) check::fail(fn, name, "must use only [A-Za-z0-9 _.()-]", "character code " + std::to_string(static_cast<unsigned char>(c)));
    }
    if (label.front() == ' ' || label.back() == ' ') check::fail(fn, name, "must not start or end with a space", "'" + label + "'");
    // Without a letter, YAML would read the label back as a number.
    if (std::none_of(label.begin(), label.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); })) {
      check::fail(fn, name, "must hold a letter", "'" + label + "'");
    }
    for (std::size_t w = 0; w < words_.size(); ++w) {
      if (static_cast<int>(w) != id && words_[w].label == label) {
        check::fail(fn, name, "must differ from every other word's label", "'" + label + "' (word " + std::to_string(w) + ")");
      }
    }
  }

  [[nodiscard]] Nearest nearest_normalised(const Eigen::Vector2d& z) const {
    Nearest best{0, std::numeric_limits<double>::infinity()};
    for (std::size_t w = 0; w < words_.size(); ++w) {
      const double d = (normalise(words_[w].centroid) - z).squaredNorm();
      if (d < best.distance) best = {static_cast<int>(w), d};
    }
    best.distance = std::sqrt(best.distance);
    return best;
  }

  static Eigen::Vector2d read_pair(const cv::FileNode& node, const std::string& name, const char* fn) {
    if (detail::read_sequence(node, name, 2, fn) != 2) check::fail(fn, name, "must hold 2 numbers", std::to_string(node.size()));
    return {detail::read_number(node[0], name + "[0]", fn), detail::read_number(node[1], name + "[1]", fn)};
  }

  // Counts are written as reals (FileStorage has 32-bit integers only).
  static std::size_t read_count(const cv::FileNode& node, const std::string& name, const char* fn) {
    const double v = detail::read_number(node, name, fn);
    if (!(v >= 0.0 && v <= 1e15) || v != std::floor(v)) check::fail(fn, name, "must be a whole number in [0, 1e15]", check::to_text(v));
    return static_cast<std::size_t>(v);
  }

  static void normalise_training(const Eigen::Ref<const Eigen::MatrixXd>& samples, const char* fn, Points2& z,
                                 Eigen::Vector2d& mean, Eigen::Vector2d& scale) {
    if (samples.cols() != 2) {
      check::fail(fn, "samples", "must have 2 columns (T_y, omega_z)", std::to_string(samples.cols()) + " columns");
    }
    z = samples;
    detail::check_points(z, fn);
    const auto n = static_cast<double>(z.rows());
    for (Eigen::Index c = 0; c < 2; ++c) {
      // Two passes, with the values pre-scaled by their largest magnitude so that squares cannot
      // overflow.
      const double big = z.col(c).cwiseAbs().maxCoeff();
      const double unit = big > 0.0 ? big : 1.0;
      const double m = (z.col(c) / unit).sum() / n;
      const double var = ((z.col(c) / unit).array() - m).square().sum() / n;
      const double s = std::sqrt(var) * unit;
      mean[c] = m * unit;
      scale[c] = (s > 1e-12 * unit && std::isfinite(s)) ? s : 1.0;
      z.col(c) = (z.col(c).array() - mean[c]) / scale[c];
    }
  }

  static MotorVocabulary from_clusters(const KMeansResult& r, const Points2& z, const Eigen::Vector2d& mean,
                                       const Eigen::Vector2d& scale, const Params& params) {
    const auto k = static_cast<std::size_t>(r.centroids.rows());
    const double threshold = params.outlier_sigmas * std::sqrt(r.compactness / static_cast<double>(z.rows()));
    std::vector<MotorWord> words(k);
    for (std::size_t w = 0; w < k; ++w) {
      const Eigen::Vector2d c = r.centroids.row(static_cast<Eigen::Index>(w)).transpose();
      words[w].centroid = c.cwiseProduct(scale) + mean;
      words[w].label = "word " + std::to_string(w);  // named by name_words() below
    }
    std::size_t outliers = 0;
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      const auto w = static_cast<std::size_t>(r.labels[static_cast<std::size_t>(i)]);
      const double d = (z.row(i) - r.centroids.row(static_cast<Eigen::Index>(w))).norm();
      if (d <= threshold) {
        ++words[w].support;
      } else {
        ++outliers;
      }
    }
    Eigen::Vector2d band = Eigen::Vector2d::Zero();
    for (const MotorWord& w : words) band = band.cwiseMax(w.centroid.cwiseAbs());
    MotorVocabulary v(std::move(words), mean, scale, params.zero_fraction * band, threshold, r.compactness, outliers);
    v.name_words();
    return v;
  }

  // Table 2's names from the sign classes; a repeated name gets " 2", " 3", … in id order.
  void name_words() {
    static const char* const names[3][3] = {{"back right", "back", "back left"},
                                            {"right turn", "stopped", "left turn"},
                                            {"front right", "front", "front left"}};
    std::vector<const char*> base(words_.size());
    for (std::size_t i = 0; i < words_.size(); ++i) {
      const Eigen::Vector2i s = sign_class(words_[i].centroid);
      base[i] = names[s.x() + 1][s.y() + 1];
      const auto repeat = 1 + std::count(base.begin(), base.begin() + static_cast<std::ptrdiff_t>(i), base[i]);
      words_[i].label = repeat > 1 ? std::string(base[i]) + " " + std::to_string(repeat) : std::string(base[i]);
    }
  }

  std::vector<MotorWord> words_;
  Eigen::Vector2d mean_, scale_, zero_band_;
  double outlier_distance_ = 0.0;
  double compactness_ = 0.0;
  std::size_t training_outliers_ = 0;
};

}  // namespace sensorimotor::vocabulary
