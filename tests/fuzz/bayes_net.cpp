// Fuzz target: sensorimotor::Discretizer (construction, learn, level, discretize) and
// sensorimotor::NaiveBayesNet (construction, CPT setters, posterior, select, learn) of
// bayes/discretizer.hpp and bayes/naive_bayes_net.hpp, from fuzzed prototypes, samples, CPTs,
// observations and labelled data.
//
// Contract: InvalidArgument from the functions called, or: a level is the nearest prototype's
// (ties to the lower), learned prototypes are finite and ascending; a posterior is in [0, 1]
// and equals a brute-force enumeration of the joint (eq. 6) over every B to 1e-9, or is empty
// exactly when both classes give the observation probability 0; select() returns the first
// highest posterior with p_d = p_o − the second best (p_o alone), every skipped row reported −1;
// learned CPTs are distributions equal to the Laplace-smoothed counts.

#include "fuzz_support.hpp"

#include <sensorimotor/bayes/discretizer.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

// A probability row: usually a normalised fuzzed row, sometimes raw numbers (a caller's bug).
Eigen::RowVectorXd row(fz::Input& in, Eigen::Index k) {
  Eigen::RowVectorXd r(k);
  if (in.chance(20)) {
    for (Eigen::Index j = 0; j < k; ++j) r[j] = in.number(-0.5, 1.5);
    return r;
  }
  for (Eigen::Index j = 0; j < k; ++j) r[j] = in.chance(24) ? 0.0 : in.uniform(0.0, 1.0);
  if (r.sum() <= 0.0) r[0] = 1.0;
  return r / r.sum();
}

// P(Object = 1 | O) by enumerating every B ∈ {0, 1}^F of the joint of eq. (6).
// Enumeration of eq. (6) over every B, each term a sum of logs (log 0 = −inf) and each class a
// log-sum-exp: products of denormal priors and CPT entries underflow in double (a prior of
// 1.3e-321 times 1e-3 is 0) although the observation is possible.
std::optional<double> brute_force(const sm::NaiveBayesNet& net, const Eigen::VectorXi& o) {
  const std::size_t F = net.features();
  constexpr double minus_inf = -std::numeric_limits<double>::infinity();
  std::vector<double> terms;
  double log_joint[2] = {minus_inf, minus_inf};
  for (int object = 0; object < 2; ++object) {
    terms.clear();
    for (std::uint32_t b = 0; b < (1u << F); ++b) {
      double l = std::log(object == 1 ? net.prior() : 1.0 - net.prior());
      for (std::size_t i = 0; i < F; ++i) {
        const int bi = static_cast<int>((b >> i) & 1u);
        l += std::log(net.b_given_object(i)(object, bi)) + std::log(net.o_given_b(i)(bi, o[static_cast<Eigen::Index>(i)]));
      }
      if (l > minus_inf) terms.push_back(l);
    }
    if (terms.empty()) continue;
    const double top = *std::max_element(terms.begin(), terms.end());
    double sum = 0.0;
    for (const double l : terms) sum += std::exp(l - top);
    log_joint[object] = top + std::log(sum);
  }
  if (log_joint[0] == minus_inf && log_joint[1] == minus_inf) return std::nullopt;
  if (log_joint[1] == minus_inf) return 0.0;
  if (log_joint[0] == minus_inf) return 1.0;
  return 1.0 / (1.0 + std::exp(log_joint[0] - log_joint[1]));
}

void check_distribution(const Eigen::MatrixXd& cpt, const char* what) {
  for (Eigen::Index r = 0; r < cpt.rows(); ++r) {
    fz::require(std::abs(cpt.row(r).sum() - 1.0) <= 1e-9, what, "a row does not sum to 1");
    for (Eigen::Index c = 0; c < cpt.cols(); ++c) fz::require(cpt(r, c) >= 0.0 && cpt(r, c) <= 1.0, what, "an entry outside [0, 1]");
  }
}

void fuzz_discretizer(fz::Input& in) {
  const int F = in.count_int(1, 6);
  if (F < 0 || F > 64) return;
  std::vector<std::vector<double>> prototypes(static_cast<std::size_t>(F));
  for (auto& p : prototypes) {
    const int K = in.count_int(2, 4);
    if (K < 0 || K > 64) return;
    double v = in.number(-10.0, 10.0);
    for (int k = 0; k < K; ++k) {
      p.push_back(v);
      v += in.chance(16) ? in.number(-1.0, 1.0) : in.uniform(0.0, 3.0);
    }
  }
  std::optional<sm::Discretizer> d;
  if (fz::attempt([&] { d.emplace(prototypes); }, {"Discretizer"})) {
    for (int t = 0; t < 4; ++t) {
      const std::size_t i = in.index(static_cast<std::size_t>(F) + 1);
      const double v = in.number(-20.0, 20.0);
      int level = -1;
      if (!fz::attempt([&] { level = d->level(i, v); }, {"Discretizer::level"})) continue;
      const std::vector<double>& p = prototypes[i];
      int best = 0;
      for (int k = 1; k < static_cast<int>(p.size()); ++k) {
        if (std::abs(v - p[static_cast<std::size_t>(k)]) < std::abs(v - p[static_cast<std::size_t>(best)])) best = k;
      }
      fz::require(level == best, "a level is the nearest prototype's, ties to the lower", std::to_string(level) + " vs " + std::to_string(best));
    }
    Eigen::VectorXd f = in.vector(in.size_like(F), -20.0, 20.0);
    Eigen::VectorXi levels(in.size_like(F));
    if (fz::attempt([&] { d->discretize(f, levels); }, {"Discretizer::discretize"})) {
      for (Eigen::Index i = 0; i < levels.size(); ++i) {
        fz::require(levels[i] == d->level(static_cast<std::size_t>(i), f[i]), "discretize() agrees with level()");
      }
    }
  }
  // learn() from fuzzed samples.
  const long long rows = in.count(1, 30);
  const Eigen::Index cols = in.size_like(F);
  if (rows < 0 || rows > 200) return;
  const Eigen::MatrixXd samples = in.matrix(rows, cols, -5.0, 5.0);
  sm::Discretizer::Params lp;
  lp.levels = in.count_int(2, 4);
  lp.max_iterations = in.count_int(1, 50);
  std::optional<sm::Discretizer> learned;
  if (!fz::attempt([&] { learned.emplace(sm::Discretizer::learn(samples, lp)); }, {"Discretizer::learn", "Discretizer::Params::validate", "Discretizer"})) return;
  fz::require(learned->features() == static_cast<std::size_t>(cols), "learn() gives one prototype list per column");
  for (std::size_t i = 0; i < learned->features(); ++i) {
    const std::vector<double>& p = learned->prototypes(i);
    fz::require(static_cast<int>(p.size()) == lp.levels, "learn() gives `levels` prototypes");
    for (std::size_t k = 0; k < p.size(); ++k) {
      fz::require(std::isfinite(p[k]), "learned prototypes are finite");
      if (k > 0) fz::require(p[k - 1] <= p[k], "learned prototypes ascend");
    }
  }
}

void fuzz_net(fz::Input& in) {
  const int F = in.count_int(1, 8);
  if (F < 0 || F > 64) return;
  std::vector<int> levels(static_cast<std::size_t>(F));
  for (int& k : levels) k = in.chance(8) ? in.count_int(2, 4) : in.integer(2, 4);
  std::optional<sm::NaiveBayesNet> net;
  if (!fz::attempt([&] { net.emplace(levels); }, {"NaiveBayesNet"})) return;
  if (F > 10) return;  // the brute force below is 2^F per class
  fz::attempt([&] { net->set_prior(in.number(0.0, 1.0)); }, {"NaiveBayesNet::set_prior"});
  for (std::size_t i = 0; i < static_cast<std::size_t>(F); ++i) {
    Eigen::Matrix2d b;
    b.row(0) = row(in, 2);
    b.row(1) = row(in, 2);
    fz::attempt([&] { net->set_b_given_object(i, b); }, {"NaiveBayesNet::set_b_given_object"});
    const Eigen::Index K = in.size_like(levels[i], 5);
    Eigen::MatrixXd o(2, K);
    if (K > 0) {
      o.row(0) = row(in, K);
      o.row(1) = row(in, K);
    }
    fz::attempt([&] { net->set_o_given_b(i, o); }, {"NaiveBayesNet::set_o_given_b"});
  }
  fz::require(net->prior() >= 0.0 && net->prior() <= 1.0, "the prior stays a probability");
  for (std::size_t i = 0; i < static_cast<std::size_t>(F); ++i) {
    check_distribution(net->b_given_object(i), "P(B_i | Object) after the setters");
    check_distribution(net->o_given_b(i), "P(O_i | B_i) after the setters");
  }
  // Candidates, some with out-of-range levels.
  const Eigen::Index n = in.integer(0, 6);
  Eigen::MatrixXi candidates(n, in.size_like(F));
  for (Eigen::Index r = 0; r < candidates.rows(); ++r) {
    for (Eigen::Index c = 0; c < candidates.cols(); ++c) {
      const int K = c < F ? levels[static_cast<std::size_t>(c)] : 3;
      candidates(r, c) = in.chance(6) ? in.count_int(0, K - 1) : in.integer(0, K - 1);
    }
  }
  for (Eigen::Index r = 0; r < candidates.rows(); ++r) {
    Eigen::VectorXi o(candidates.cols());  // element by element: row() of a matrix without columns is UB in Eigen
    for (Eigen::Index c = 0; c < candidates.cols(); ++c) o[c] = candidates(r, c);
    std::optional<double> p;
    if (!fz::attempt([&] { p = net->posterior(o); }, {"NaiveBayesNet::posterior"})) continue;
    const std::optional<double> expected = brute_force(*net, o);
    fz::require(p.has_value() == expected.has_value(), "posterior() is empty exactly when the observation is impossible");
    if (p) {
      fz::require(*p >= 0.0 && *p <= 1.0, "a posterior is in [0, 1]", fz::text(*p));
      fz::require(std::abs(*p - *expected) <= 1e-9, "posterior() equals the enumeration of eq. (6)", fz::text(*p) + " vs " + fz::text(*expected));
    }
  }
  Eigen::VectorXd posteriors(in.size_like(n));
  std::optional<sm::Selection> s;
  if (fz::attempt([&] { s = net->select(candidates, posteriors); }, {"NaiveBayesNet::select"})) {
    double best = -1.0, second = -1.0;
    Eigen::Index arg = -1;
    for (Eigen::Index r = 0; r < n; ++r) {
      const std::optional<double> p = net->posterior(candidates.row(r).transpose());
      fz::require(posteriors[r] == (p ? *p : -1.0), "select() reports each row's posterior, -1 when skipped");
      if (!p) continue;
      if (*p > best) {
        second = best;
        best = *p;
        arg = r;
      } else {
        second = std::max(second, *p);
      }
    }
    fz::require(s.has_value() == (arg >= 0), "select() is empty exactly when no candidate has a posterior");
    if (s) {
      fz::require(static_cast<Eigen::Index>(s->index) == arg && s->p_o == best, "select() picks the first highest posterior");
      const double p_d = second < 0.0 ? best : best - second;
      fz::require(s->p_d == p_d && s->p_d >= 0.0 && s->p_d <= s->p_o, "p_d is the margin to the second best");
    }
  }
  // learn() from fuzzed labelled data.
  const long long count = in.count(1, 12);
  if (count < 0 || count > 100) return;
  std::vector<sm::LabelledObservation> data(static_cast<std::size_t>(count));
  for (sm::LabelledObservation& d : data) {
    d.levels.resize(in.size_like(F));
    for (Eigen::Index i = 0; i < d.levels.size(); ++i) {
      const int K = i < F ? levels[static_cast<std::size_t>(i)] : 3;
      d.levels[i] = in.chance(4) ? in.count_int(0, K - 1) : in.integer(0, K - 1);
    }
    d.object = in.chance(4) ? in.count_int(0, 1) : in.integer(0, 1);
    if (in.boolean()) {
      d.b.resize(in.size_like(F));
      for (Eigen::Index i = 0; i < d.b.size(); ++i) d.b[i] = in.chance(4) ? in.count_int(0, 1) : in.integer(0, 1);
    }
  }
  sm::NaiveBayesNet::LearnParams lp;
  lp.laplace = in.chance(16) ? in.number(0.0, 3.0) : in.uniform(0.01, 3.0);
  lp.prior = in.boolean();
  lp.b_given_object = in.boolean();
  lp.o_given_b = in.boolean();
  const sm::NaiveBayesNet before = *net;
  if (!fz::attempt([&] { net->learn(data, lp); }, {"NaiveBayesNet::learn", "NaiveBayesNet::LearnParams::validate"})) {
    fz::require(net->prior() == before.prior(), "a learn() that throws changes nothing");
    for (std::size_t i = 0; i < static_cast<std::size_t>(F); ++i) {
      fz::require(net->b_given_object(i) == before.b_given_object(i) && net->o_given_b(i) == before.o_given_b(i),
                  "a learn() that throws changes nothing");
    }
    return;
  }
  // The smoothed counts, recounted here.
  const double a = lp.laplace;
  double n1 = 0.0;
  for (const sm::LabelledObservation& d : data) n1 += d.object;
  const double N = static_cast<double>(data.size());
  if (lp.prior) fz::require(fz::near(net->prior(), (n1 + a) / (N + 2 * a), 1e-12), "the learned prior is the smoothed count");
  for (std::size_t i = 0; i < static_cast<std::size_t>(F); ++i) {
    check_distribution(net->b_given_object(i), "learned P(B_i | Object)");
    check_distribution(net->o_given_b(i), "learned P(O_i | B_i)");
    if (!lp.o_given_b) continue;
    const int K = levels[i];
    for (int b = 0; b < 2; ++b) {
      double nb = 0.0;
      std::vector<double> nk(static_cast<std::size_t>(K), 0.0);
      for (const sm::LabelledObservation& d : data) {
        const int bi = d.b.size() != 0 ? d.b[static_cast<Eigen::Index>(i)] : d.object;
        if (bi != b) continue;
        nb += 1.0;
        nk[static_cast<std::size_t>(d.levels[static_cast<Eigen::Index>(i)])] += 1.0;
      }
      for (int k = 0; k < K; ++k) {
        fz::require(fz::near(net->o_given_b(i)(b, k), (nk[static_cast<std::size_t>(k)] + a) / (nb + K * a), 1e-12),
                    "learned P(O_i | B_i) is the smoothed count");
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  if (in.boolean()) {
    fuzz_discretizer(in);
  } else {
    fuzz_net(in);
  }
  return 0;
}
