#pragma once
/// \file
/// The naive-Bayes network Object → B_i → O_i of 002 §4 (Fig. 5, eq. 6–7).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sensorimotor {

/// The most likely blob of a saliency set (002 eq. 7) and how sure the network is.
struct Selection {
  std::size_t index = 0;  ///< row of the chosen candidate
  double p_o = 0.0;       ///< P(Object = 1 | O) of the chosen candidate
  double p_d = 0.0;       ///< p_o minus the second best posterior (p_o itself when no other candidate has one)
};

/// One training example: the observation levels, whether the blob was the object, and
/// optionally the B_i (empty: each B_i is taken equal to the Object label).
struct LabelledObservation {
  Eigen::VectorXi levels;  ///< O_1 … O_F, O_i in [0, K_i)
  int object = 0;          ///< 1 when the blob is the object, else 0
  Eigen::VectorXi b;       ///< B_1 … B_F in {0, 1}, or empty
};

/// A naive-Bayes tree of height 2 (002 Fig. 5): a binary root Object, one binary B_i per
/// feature, one multinomial leaf O_i ∈ {0, …, K_i − 1} under each B_i.
///
/// Joint (eq. 6): P(Object, B, O) = P(Object) Π_i P(B_i | Object) P(O_i | B_i). The posterior
/// sums each B_i out:
///   P(Object = o | O) ∝ P(Object = o) Π_i L_i(o, O_i),   L_i(o, k) = Σ_b P(B_i = b | o) P(O_i = k | B_i = b),
/// evaluated in log space: log L_i(o, k) is tabulated whenever a CPT changes, so a posterior is
/// F table lookups per class and one logistic, exact up to rounding (the tests compare it with a
/// brute-force enumeration of the joint over every B to 1e-12). select() is eq. (7): the
/// candidate of highest posterior, with p_o and the margin p_d to the second best. No
/// allocation in posterior() or select().
///
/// CPT layout: b_given_object(i) is 2 × 2 with row o = P(B_i = · | Object = o); o_given_b(i) is
/// 2 × K_i with row b = P(O_i = · | B_i = b). Every row holds probabilities in [0, 1] summing to
/// 1 (within 1e-9). The tree grows by adding features (add_feature()). Copies are plain values.
class NaiveBayesNet {
 public:
  static constexpr std::size_t max_features = 64;
  static constexpr int max_levels = 16;
  /// |Σ row − 1| allowed in a CPT row.
  static constexpr double row_tolerance = 1e-9;
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;

  /// Laplace-smoothed learning (learn()): which CPTs to replace and the pseudo-count α.
  struct LearnParams {
    double laplace = 1.0;         ///< α, in (0, 1e6]
    bool prior = true;            ///< learn P(Object)
    bool b_given_object = true;   ///< learn P(B_i | Object)
    bool o_given_b = true;        ///< learn P(O_i | B_i)
    void validate() const { check::in_range(laplace, 1e-300, 1e6, "NaiveBayesNet::LearnParams::validate", "laplace"); }
  };

  /// A net with features of K_i = levels[i] states, every CPT uninformative: P(Object) = ½,
  /// P(B_i | Object) = ½, P(O_i | B_i) = 1/K_i (every posterior is ½ until CPTs are set).
  /// \throws InvalidArgument when levels is empty or longer than max_features, or a K_i is not in
  /// [2, max_levels].
  explicit NaiveBayesNet(const std::vector<int>& levels) {
    check_feature_count(levels.size(), "NaiveBayesNet", "levels.size()");
    for (std::size_t i = 0; i < levels.size(); ++i) check_levels(levels[i], "NaiveBayesNet", i);
    for (const int k : levels) push_feature(k);
    set_prior(0.5);
  }

  [[nodiscard]] std::size_t features() const { return b_given_object_.size(); }
  /// K_i. \throws InvalidArgument when i >= features().
  [[nodiscard]] int levels(std::size_t i) const { return static_cast<int>(o_given_b(i).cols()); }
  [[nodiscard]] std::vector<int> level_counts() const {
    std::vector<int> k;
    for (const auto& m : o_given_b_) k.push_back(static_cast<int>(m.cols()));
    return k;
  }

  /// Adds a feature of `levels` states with uninformative CPTs (the tree's horizontal growth).
  /// \throws InvalidArgument when the net already has max_features or levels is not in [2, max_levels].
  void add_feature(int levels) {
    if (features() >= max_features) {
      check::fail("NaiveBayesNet::add_feature", "features()", "must be < " + std::to_string(max_features) + " to add one",
                  std::to_string(features()));
    }
    check_levels(levels, "NaiveBayesNet::add_feature", features());
    push_feature(levels);
  }

  /// P(Object = 1). \throws InvalidArgument when p is not in [0, 1].
  void set_prior(double p) {
    check::in_range(p, 0.0, 1.0, "NaiveBayesNet::set_prior", "p");
    prior_ = p;
    log_prior_[0] = std::log(1.0 - p);
    log_prior_[1] = std::log(p);
  }
  [[nodiscard]] double prior() const { return prior_; }

  /// P(B_i | Object), row o = P(B_i = · | Object = o).
  /// \throws InvalidArgument when i >= features() or a row is not a distribution.
  void set_b_given_object(std::size_t i, const Eigen::Matrix2d& cpt) {
    constexpr const char* fn = "NaiveBayesNet::set_b_given_object";
    check_index(i, fn);
    check_cpt(cpt, 2, fn, "cpt");
    b_given_object_[i] = cpt;
    tabulate(i);
  }
  [[nodiscard]] const Eigen::Matrix2d& b_given_object(std::size_t i) const {
    check_index(i, "NaiveBayesNet::b_given_object");
    return b_given_object_[i];
  }

  /// P(O_i | B_i), 2 × K_i, row b = P(O_i = · | B_i = b).
  /// \throws InvalidArgument when i >= features(), the shape is not 2 × K_i or a row is not a
  /// distribution.
  void set_o_given_b(std::size_t i, const Eigen::MatrixXd& cpt) {
    constexpr const char* fn = "NaiveBayesNet::set_o_given_b";
    check_index(i, fn);
    check::matrix_size(cpt, 2, o_given_b_[i].cols(), fn, "cpt");
    check_cpt(cpt, o_given_b_[i].cols(), fn, "cpt");
    o_given_b_[i] = cpt;
    tabulate(i);
  }
  [[nodiscard]] const Eigen::MatrixXd& o_given_b(std::size_t i) const {
    check_index(i, "NaiveBayesNet::o_given_b");
    return o_given_b_[i];
  }

  /// log L_i(o, k) = log Σ_b P(B_i = b | Object = o) P(O_i = k | B_i = b) (−inf when 0), row o.
  [[nodiscard]] const Eigen::MatrixXd& log_likelihood(std::size_t i) const {
    check_index(i, "NaiveBayesNet::log_likelihood");
    return log_likelihood_[i];
  }

  /// P(Object = 1 | O) for the observation O = (O_1 … O_F); empty when O has probability 0
  /// under both classes (a CPT rules it out), so that no answer is ever NaN.
  /// \throws InvalidArgument when O has not features() entries or an O_i is outside [0, K_i).
  [[nodiscard]] std::optional<double> posterior(const Eigen::Ref<const Eigen::VectorXi>& observation) const {
    constexpr const char* fn = "NaiveBayesNet::posterior";
    check::vector_size(observation, static_cast<Eigen::Index>(features()), fn, "observation");
    for (std::size_t i = 0; i < features(); ++i) check_level(observation[static_cast<Eigen::Index>(i)], i, fn, "observation");
    return logistic(log_odds([&](std::size_t i) { return observation[static_cast<Eigen::Index>(i)]; }));
  }

  /// Eq. (7) over the candidates, one per row of `candidates` (n × features()): the index of the
  /// highest posterior (the first of equals), its p_o and p_d. Candidates whose observation has
  /// probability 0 are skipped; empty when there is none left (or no row).
  /// \throws InvalidArgument when candidates has not features() columns or holds a level outside
  /// [0, K_i).
  [[nodiscard]] std::optional<Selection> select(const Eigen::Ref<const Eigen::MatrixXi>& candidates) const {
    return select_impl(candidates, nullptr);
  }

  /// The same, writing each candidate's posterior into `posteriors` (size n; −1 for a skipped one).
  /// \throws InvalidArgument also when posteriors has not n entries.
  std::optional<Selection> select(const Eigen::Ref<const Eigen::MatrixXi>& candidates,
                                  Eigen::Ref<Eigen::VectorXd> posteriors) const {
    check::vector_size(posteriors, candidates.rows(), "NaiveBayesNet::select", "posteriors");
    return select_impl(candidates, &posteriors);
  }

  /// Replaces the CPTs chosen in `params` by Laplace-smoothed counts over `data`:
  ///   P(Object = 1)          = (n_1 + α) / (N + 2α)
  ///   P(B_i = b | Object = o) = (n_{o,b}^i + α) / (n_o + 2α)
  ///   P(O_i = k | B_i = b)    = (n_{b,k}^i + α) / (n_b^i + K_i α)
  /// where B_i of an example is its `b` entry, or its Object label when `b` is empty (the
  /// training scene of 002 §5 labels blobs, not the B_i). The others are kept (e.g. hand-set
  /// P(B_i | Object), the layer "included to simplify adjustments to the contribution of the
  /// features"). Nothing changes when it throws.
  /// \throws InvalidArgument when data is empty, an example has the wrong size, a level outside
  /// [0, K_i), an object or b outside {0, 1}, or params are invalid.
  void learn(const std::vector<LabelledObservation>& data) { learn(data, LearnParams()); }
  void learn(const std::vector<LabelledObservation>& data, const LearnParams& params) {
    constexpr const char* fn = "NaiveBayesNet::learn";
    params.validate();
    if (data.empty()) check::fail(fn, "data", "must hold at least one example", "none");
    const std::size_t F = features();
    for (std::size_t n = 0; n < data.size(); ++n) {
      const LabelledObservation& d = data[n];
      const std::string at = "data[" + std::to_string(n) + "]";
      if (d.levels.size() != static_cast<Eigen::Index>(F)) {
        check::fail(fn, at + ".levels", "must have " + std::to_string(F) + " elements", std::to_string(d.levels.size()) + " elements");
      }
      for (std::size_t i = 0; i < F; ++i) check_level(d.levels[static_cast<Eigen::Index>(i)], i, fn, at + ".levels");
      if (d.object != 0 && d.object != 1) check::fail(fn, at + ".object", "must be 0 or 1", std::to_string(d.object));
      if (d.b.size() != 0 && d.b.size() != static_cast<Eigen::Index>(F)) {
        check::fail(fn, at + ".b", "must be empty or have " + std::to_string(F) + " elements", std::to_string(d.b.size()) + " elements");
      }
      for (Eigen::Index i = 0; i < d.b.size(); ++i) {
        if (d.b[i] != 0 && d.b[i] != 1) check::fail(fn, at + ".b", "must hold 0 or 1", std::to_string(d.b[i]) + " at " + std::to_string(i));
      }
    }
    const double a = params.laplace;
    double n_object[2] = {0.0, 0.0};
    std::vector<Eigen::Matrix2d> n_b(F, Eigen::Matrix2d::Zero());
    std::vector<Eigen::MatrixXd> n_o(F);
    for (std::size_t i = 0; i < F; ++i) n_o[i] = Eigen::MatrixXd::Zero(2, o_given_b_[i].cols());
    for (const LabelledObservation& d : data) {
      n_object[d.object] += 1.0;
      for (std::size_t i = 0; i < F; ++i) {
        const int b = d.b.size() != 0 ? d.b[static_cast<Eigen::Index>(i)] : d.object;
        n_b[i](d.object, b) += 1.0;
        n_o[i](b, d.levels[static_cast<Eigen::Index>(i)]) += 1.0;
      }
    }
    if (params.prior) set_prior((n_object[1] + a) / (n_object[0] + n_object[1] + 2.0 * a));
    for (std::size_t i = 0; i < F; ++i) {
      if (params.b_given_object) {
        for (int o = 0; o < 2; ++o) {
          const double total = n_b[i].row(o).sum() + 2.0 * a;
          for (int b = 0; b < 2; ++b) b_given_object_[i](o, b) = (n_b[i](o, b) + a) / total;
        }
      }
      if (params.o_given_b) {
        const Eigen::Index K = n_o[i].cols();
        for (int b = 0; b < 2; ++b) {
          const double total = n_o[i].row(b).sum() + static_cast<double>(K) * a;
          for (Eigen::Index k = 0; k < K; ++k) o_given_b_[i](b, k) = (n_o[i](b, k) + a) / total;
        }
      }
      tabulate(i);
    }
  }

  /// Writes the levels and every CPT through cv::FileStorage (YAML, JSON or XML by the
  /// extension, optional .gz) with `format: sensorimotor.NaiveBayesNet` and `version: 1`;
  /// probabilities round-trip exactly.
  /// \throws InvalidArgument when the file cannot be written.
  void save(const std::string& path) const;

  /// Reads a file written by save().
  /// \throws InvalidArgument when the file cannot be read, is of another format or version, or
  /// holds a CPT the setters reject.
  [[nodiscard]] static NaiveBayesNet load(const std::string& path);

  /// The checks of a CPT: `cols` columns, every entry in [0, 1], every row summing to 1 within
  /// row_tolerance.
  static void check_cpt(const Eigen::Ref<const Eigen::MatrixXd>& cpt, Eigen::Index cols, const char* function,
                        const std::string& argument) {
    if (cpt.rows() != 2 || cpt.cols() != cols) {
      check::fail(function, argument, "must be 2x" + std::to_string(cols),
                  std::to_string(cpt.rows()) + "x" + std::to_string(cpt.cols()));
    }
    for (Eigen::Index r = 0; r < 2; ++r) {
      double sum = 0.0;
      for (Eigen::Index c = 0; c < cols; ++c) {
        const double p = cpt(r, c);
        if (!(p >= 0.0 && p <= 1.0)) {
          check::fail(function, argument, "must hold probabilities in [0, 1]",
                      check::to_text(p) + " at (" + std::to_string(r) + ", " + std::to_string(c) + ")");
        }
        sum += p;
      }
      if (!(std::abs(sum - 1.0) <= row_tolerance)) {
        check::fail(function, argument, "must have rows summing to 1", "row " + std::to_string(r) + " sums to " + check::to_text(sum));
      }
    }
  }

 private:
  static void check_feature_count(std::size_t n, const char* function, const char* argument) {
    if (n < 1 || n > max_features) {
      check::fail(function, argument, "must be in [1, " + std::to_string(max_features) + "]", std::to_string(n));
    }
  }
  static void check_levels(int k, const char* function, std::size_t i) {
    if (k < 2 || k > max_levels) {
      check::fail(function, "levels[" + std::to_string(i) + "]", "must be in [2, " + std::to_string(max_levels) + "]", std::to_string(k));
    }
  }
  void check_index(std::size_t i, const char* function) const {
    if (i >= features()) check::fail(function, "i", "must be < features() = " + std::to_string(features()), std::to_string(i));
  }
  void check_level(int k, std::size_t i, const char* function, const std::string& argument) const {
    if (k < 0 || k >= o_given_b_[i].cols()) {
      check::fail(function, argument, "must hold levels in [0, " + std::to_string(o_given_b_[i].cols()) + ")",
                  std::to_string(k) + " at " + std::to_string(i));
    }
  }

  void push_feature(int k) {
    b_given_object_.push_back(Eigen::Matrix2d::Constant(0.5));
    o_given_b_.push_back(Eigen::MatrixXd::Constant(2, k, 1.0 / k));
    log_likelihood_.emplace_back(2, k);
    offset_.push_back(table_.size());
    table_.resize(table_.size() + 2 * static_cast<std::size_t>(k));
    tabulate(features() - 1);
  }

  // log L_i(o, k) from the two CPTs of feature i.
  void tabulate(std::size_t i) {
    const Eigen::Matrix2d& pb = b_given_object_[i];
    const Eigen::MatrixXd& po = o_given_b_[i];
    for (int o = 0; o < 2; ++o) {
      for (Eigen::Index k = 0; k < po.cols(); ++k) {
        log_likelihood_[i](o, k) = std::log(pb(o, 0) * po(0, k) + pb(o, 1) * po(1, k));
        table_[offset_[i] + 2 * static_cast<std::size_t>(k) + static_cast<std::size_t>(o)] = log_likelihood_[i](o, k);
      }
    }
  }

  // The log-odds d = a_1 − a_0 with a_o = log P(o) + Σ_i log L_i(o, O_i); NaN when both a_o are
  // −inf (the observation is ruled out under both classes).
  template <typename Level>
  [[nodiscard]] double log_odds(Level&& level) const {
    double a0 = log_prior_[0], a1 = log_prior_[1];
    for (std::size_t i = 0; i < features(); ++i) {
      const double* l = table_.data() + offset_[i] + 2 * static_cast<std::size_t>(level(i));
      a0 += l[0];
      a1 += l[1];
    }
    constexpr double ninf = -std::numeric_limits<double>::infinity();
    if (a0 == ninf && a1 == ninf) return std::numeric_limits<double>::quiet_NaN();
    return a1 - a0;
  }

  // P(1 | O) = 1 / (1 + exp(−d)), written so that exp never overflows; empty for NaN.
  [[nodiscard]] static std::optional<double> logistic(double d) {
    if (std::isnan(d)) return std::nullopt;
    if (d >= 0.0) return 1.0 / (1.0 + std::exp(-d));
    const double r = std::exp(d);
    return r / (1.0 + r);
  }

  std::optional<Selection> select_impl(const Eigen::Ref<const Eigen::MatrixXi>& candidates, Eigen::Ref<Eigen::VectorXd>* out) const {
    constexpr const char* fn = "NaiveBayesNet::select";
    if (candidates.cols() != static_cast<Eigen::Index>(features())) {
      check::fail(fn, "candidates", "must have " + std::to_string(features()) + " columns", std::to_string(candidates.cols()) + " columns");
    }
    for (std::size_t i = 0; i < features(); ++i) {
      const auto k_max = static_cast<unsigned>(o_given_b_[i].cols());
      for (Eigen::Index r = 0; r < candidates.rows(); ++r) {
        const int k = candidates(r, static_cast<Eigen::Index>(i));
        if (static_cast<unsigned>(k) >= k_max) check_level(k, i, fn, "candidates");
      }
    }
    std::optional<Selection> best;
    double second = -1.0;
    for (Eigen::Index r = 0; r < candidates.rows(); ++r) {
      const std::optional<double> p = logistic(log_odds([&](std::size_t i) { return candidates(r, static_cast<Eigen::Index>(i)); }));
      if (out != nullptr) (*out)[r] = p ? *p : -1.0;
      if (!p) continue;
      if (!best || *p > best->p_o) {
        if (best) second = best->p_o;
        best = Selection{static_cast<std::size_t>(r), *p, 0.0};
      } else {
        second = std::max(second, *p);
      }
    }
    if (best) best->p_d = second < 0.0 ? best->p_o : best->p_o - second;
    return best;
  }

  double prior_ = 0.5;
  double log_prior_[2] = {0.0, 0.0};
  std::vector<Eigen::Matrix2d> b_given_object_;
  std::vector<Eigen::MatrixXd> o_given_b_;
  std::vector<Eigen::MatrixXd> log_likelihood_;  // row o, column k: log L_i(o, k)
  std::vector<double> table_;           // log L_i(o, k) at table_[offset_[i] + 2k + o], for posterior() and select()
  std::vector<std::size_t> offset_;     // feature i's first entry in table_
};

}  // namespace sensorimotor
