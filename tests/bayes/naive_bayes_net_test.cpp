// NaiveBayesNet (002 Fig. 5, eq. 6–7): the posterior against a brute-force enumeration of the
// joint over every B for random CPTs and up to 8 features, select() against the posteriors,
// learned CPTs against independently counted smoothed frequencies, zero-probability evidence,
// save/load round trips, foreign and corrupt files, copies, bad input.
#include <sensorimotor/bayes/naive_bayes_net.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace sm = sensorimotor;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sm_bayes_net_" + std::to_string(getpid()) + "_" + name)).string();
}

// A random distribution of n entries (some rows with an exact zero when `zeros`).
Eigen::RowVectorXd random_row(std::mt19937_64& rng, Eigen::Index n, bool zeros = false) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::RowVectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) r[i] = (zeros && u(rng) < 0.2) ? 0.0 : u(rng) + 1e-3;
  if (r.sum() == 0.0) r[0] = 1.0;
  return r / r.sum();
}

sm::NaiveBayesNet random_net(std::mt19937_64& rng, const std::vector<int>& levels, bool zeros = false) {
  sm::NaiveBayesNet net(levels);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  net.set_prior(u(rng));
  for (std::size_t i = 0; i < levels.size(); ++i) {
    Eigen::Matrix2d b;
    b.row(0) = random_row(rng, 2, zeros);
    b.row(1) = random_row(rng, 2, zeros);
    Eigen::MatrixXd o(2, levels[i]);
    o.row(0) = random_row(rng, levels[i], zeros);
    o.row(1) = random_row(rng, levels[i], zeros);
    net.set_b_given_object(i, b);
    net.set_o_given_b(i, o);
  }
  return net;
}

// P(Object = 1 | O) by summing the joint of eq. (6) over every (Object, B_1 … B_F), in linear space.
std::optional<double> brute_posterior(const sm::NaiveBayesNet& net, const Eigen::VectorXi& o) {
  const std::size_t F = net.features();
  double joint[2] = {0.0, 0.0};
  for (int object = 0; object < 2; ++object) {
    for (unsigned mask = 0; mask < (1u << F); ++mask) {
      double p = object == 1 ? net.prior() : 1.0 - net.prior();
      for (std::size_t i = 0; i < F; ++i) {
        const int b = (mask >> i) & 1u;
        p *= net.b_given_object(i)(object, b) * net.o_given_b(i)(b, o[static_cast<Eigen::Index>(i)]);
      }
      joint[object] += p;
    }
  }
  if (joint[0] + joint[1] == 0.0) return std::nullopt;
  return joint[1] / (joint[0] + joint[1]);
}

Eigen::VectorXi random_observation(std::mt19937_64& rng, const std::vector<int>& levels) {
  Eigen::VectorXi o(static_cast<Eigen::Index>(levels.size()));
  for (std::size_t i = 0; i < levels.size(); ++i) o[static_cast<Eigen::Index>(i)] = static_cast<int>(rng() % static_cast<unsigned>(levels[i]));
  return o;
}

}  // namespace

TEST(NaiveBayesNet, PosteriorMatchesBruteForceEnumeration) {
  std::mt19937_64 rng(1);
  for (std::size_t F = 1; F <= 8; ++F) {
    for (int trial = 0; trial < 25; ++trial) {
      std::vector<int> levels(F);
      for (int& k : levels) k = 2 + static_cast<int>(rng() % 4);
      const sm::NaiveBayesNet net = random_net(rng, levels);
      for (int n = 0; n < 20; ++n) {
        const Eigen::VectorXi o = random_observation(rng, levels);
        const std::optional<double> p = net.posterior(o);
        const std::optional<double> ref = brute_posterior(net, o);
        ASSERT_TRUE(p && ref);
        EXPECT_NEAR(*p, *ref, 1e-12) << "F=" << F;
      }
    }
  }
}

TEST(NaiveBayesNet, ZeroProbabilitiesStayExactAndImpossibleEvidenceHasNoAnswer) {
  std::mt19937_64 rng(2);
  int impossible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::vector<int> levels{3, 2, 4};
    const sm::NaiveBayesNet net = random_net(rng, levels, /*zeros=*/true);
    const Eigen::VectorXi o = random_observation(rng, levels);
    const std::optional<double> p = net.posterior(o), ref = brute_posterior(net, o);
    ASSERT_EQ(p.has_value(), ref.has_value());
    if (!p) {
      ++impossible;
      continue;
    }
    EXPECT_NEAR(*p, *ref, 1e-12);
    EXPECT_GE(*p, 0.0);
    EXPECT_LE(*p, 1.0);
  }
  EXPECT_GT(impossible, 0);  // the draw did exercise the no-answer case
  // A hand-set deterministic net: B_i = Object, O_i = B_i.
  sm::NaiveBayesNet det({2});
  det.set_b_given_object(0, Eigen::Matrix2d::Identity());
  Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(2, 2);
  det.set_o_given_b(0, eye);
  EXPECT_EQ(*det.posterior(Eigen::VectorXi::Constant(1, 1)), 1.0);
  EXPECT_EQ(*det.posterior(Eigen::VectorXi::Constant(1, 0)), 0.0);
  det.set_prior(0.0);
  EXPECT_FALSE(det.posterior(Eigen::VectorXi::Constant(1, 1)).has_value());
}

TEST(NaiveBayesNet, SelectReturnsTheBestCandidateAndTheMargin) {
  std::mt19937_64 rng(4);
  const std::vector<int> levels{3, 3, 3, 3, 5};
  for (int trial = 0; trial < 50; ++trial) {
    const sm::NaiveBayesNet net = random_net(rng, levels);
    const int n = 1 + static_cast<int>(rng() % 10);
    Eigen::MatrixXi candidates(n, 5);
    for (int r = 0; r < n; ++r) candidates.row(r) = random_observation(rng, levels).transpose();
    Eigen::VectorXd posteriors(n);
    const std::optional<sm::Selection> s = net.select(candidates, posteriors);
    ASSERT_TRUE(s);
    std::vector<double> ref;
    for (int r = 0; r < n; ++r) ref.push_back(*brute_posterior(net, candidates.row(r).transpose()));
    std::size_t best = 0;
    for (std::size_t r = 1; r < ref.size(); ++r) {
      if (ref[r] > ref[best] + 1e-12) best = r;
    }
    EXPECT_NEAR(s->p_o, ref[best], 1e-12);
    EXPECT_NEAR(ref[s->index], ref[best], 1e-12);
    std::vector<double> sorted = ref;
    std::sort(sorted.rbegin(), sorted.rend());
    EXPECT_NEAR(s->p_d, n == 1 ? sorted[0] : sorted[0] - sorted[1], 1e-12);
    for (int r = 0; r < n; ++r) EXPECT_NEAR(posteriors[r], ref[static_cast<std::size_t>(r)], 1e-12);
    // A block of a larger matrix (what a loop keeps preallocated) gives the same answer.
    Eigen::MatrixXi storage = Eigen::MatrixXi::Zero(16, 5);
    storage.topRows(n) = candidates;
    const std::optional<sm::Selection> again = net.select(storage.topRows(n));
    ASSERT_TRUE(again);
    EXPECT_EQ(again->index, s->index);
    EXPECT_EQ(again->p_d, s->p_d);
  }
  const sm::NaiveBayesNet net({2, 2});
  EXPECT_FALSE(net.select(Eigen::MatrixXi(0, 2)).has_value());
  // Equal posteriors: the first candidate, margin 0.
  const std::optional<sm::Selection> tie = net.select(Eigen::MatrixXi::Zero(3, 2));
  ASSERT_TRUE(tie);
  EXPECT_EQ(tie->index, 0u);
  EXPECT_EQ(tie->p_d, 0.0);
}

TEST(NaiveBayesNet, LearnedCptsAreTheSmoothedCounts) {
  std::mt19937_64 rng(9);
  const std::vector<int> levels{3, 2, 4};
  std::vector<sm::LabelledObservation> data;
  for (int n = 0; n < 200; ++n) {
    sm::LabelledObservation d;
    d.levels = random_observation(rng, levels);
    d.object = static_cast<int>(rng() % 3 == 0);
    if (n % 4 == 0) {  // some examples give their B_i
      d.b = Eigen::VectorXi(3);
      for (int i = 0; i < 3; ++i) d.b[i] = static_cast<int>(rng() % 2);
    }
    data.push_back(d);
  }
  sm::NaiveBayesNet net(levels);
  sm::NaiveBayesNet::LearnParams lp;
  lp.laplace = 0.7;
  net.learn(data, lp);
  // Counts made here, independently.
  double n1 = 0;
  for (const auto& d : data) n1 += d.object;
  EXPECT_NEAR(net.prior(), (n1 + 0.7) / (200 + 1.4), 1e-15);
  for (std::size_t i = 0; i < 3; ++i) {
    for (int o = 0; o < 2; ++o) {
      double n_o = 0, n_ob[2] = {0, 0};
      for (const auto& d : data) {
        if (d.object != o) continue;
        ++n_o;
        ++n_ob[d.b.size() ? d.b[static_cast<Eigen::Index>(i)] : d.object];
      }
      for (int b = 0; b < 2; ++b) EXPECT_NEAR(net.b_given_object(i)(o, b), (n_ob[b] + 0.7) / (n_o + 1.4), 1e-15);
    }
    for (int b = 0; b < 2; ++b) {
      std::vector<double> n_k(static_cast<std::size_t>(levels[i]), 0.0);
      double n_b = 0;
      for (const auto& d : data) {
        const int bi = d.b.size() ? d.b[static_cast<Eigen::Index>(i)] : d.object;
        if (bi != b) continue;
        ++n_b;
        ++n_k[static_cast<std::size_t>(d.levels[static_cast<Eigen::Index>(i)])];
      }
      double row = 0.0;
      for (int k = 0; k < levels[i]; ++k) {
        EXPECT_NEAR(net.o_given_b(i)(b, k), (n_k[static_cast<std::size_t>(k)] + 0.7) / (n_b + levels[i] * 0.7), 1e-15);
        row += net.o_given_b(i)(b, k);
      }
      EXPECT_NEAR(row, 1.0, 1e-12);
    }
    EXPECT_NEAR(net.b_given_object(i).row(0).sum(), 1.0, 1e-12);
  }
  // Learning only P(O | B) keeps a hand-set P(B | Object) and the prior.
  sm::NaiveBayesNet hand(levels);
  Eigen::Matrix2d reliable;
  reliable << 0.8, 0.2, 0.1, 0.9;
  for (std::size_t i = 0; i < 3; ++i) hand.set_b_given_object(i, reliable);
  hand.set_prior(0.3);
  sm::NaiveBayesNet::LearnParams only_o;
  only_o.laplace = 0.7;
  only_o.prior = false;
  only_o.b_given_object = false;
  hand.learn(data, only_o);
  EXPECT_EQ(hand.prior(), 0.3);
  EXPECT_EQ(hand.b_given_object(1), reliable);
  EXPECT_EQ(hand.o_given_b(2), net.o_given_b(2));
  // A bad example leaves the net unchanged.
  std::vector<sm::LabelledObservation> bad = data;
  bad[7].object = 2;
  const sm::NaiveBayesNet before = hand;
  SM_EXPECT_INVALID(hand.learn(bad), "NaiveBayesNet::learn", "data[7].object");
  EXPECT_EQ(hand.o_given_b(0), before.o_given_b(0));
}

TEST(NaiveBayesNet, SaveLoadRoundTripsInEveryFormat) {
  std::mt19937_64 rng(6);
  const sm::NaiveBayesNet net = random_net(rng, {3, 2, 5, 3});
  for (const char* ext : {".yml", ".json", ".xml", ".json.gz"}) {
    const std::string path = temp_path(std::string("net") + ext);
    net.save(path);
    const sm::NaiveBayesNet back = sm::NaiveBayesNet::load(path);
    ASSERT_EQ(back.level_counts(), net.level_counts()) << ext;
    EXPECT_EQ(back.prior(), net.prior());
    for (std::size_t i = 0; i < net.features(); ++i) {
      EXPECT_EQ(back.b_given_object(i), net.b_given_object(i)) << ext;
      EXPECT_EQ(back.o_given_b(i), net.o_given_b(i)) << ext;
    }
    const Eigen::Vector4i o(2, 1, 4, 0);
    EXPECT_EQ(*back.posterior(o), *net.posterior(o));
    std::remove(path.c_str());
  }
}

TEST(NaiveBayesNet, ForeignAndCorruptFilesAreRejected) {
  const std::string path = temp_path("bad.yml");
  const auto write = [&](const std::string& body) {
    std::ofstream(path) << "%YAML:1.0\n---\nformat: \"sensorimotor.NaiveBayesNet\"\n" << body;
  };
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(temp_path("missing.json")), "NaiveBayesNet::load", "path");
  write("version: 3\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "version");
  const std::string good_b = "b_given_object: [[[0.9, 0.1], [0.2, 0.8]]]\n";
  write("version: 1\nlevels: [2]\nprior: 0.5\n" + good_b + "o_given_b: [[[0.5, 0.6], [0.5, 0.5]]]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "o_given_b[0]", "summing to 1");
  write("version: 1\nlevels: [2]\nprior: 1.5\n" + good_b + "o_given_b: [[[0.5, 0.5], [0.5, 0.5]]]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "prior");
  write("version: 1\nlevels: [2]\nprior: 0.5\nb_given_object: [[[1.2, -0.2], [0.2, 0.8]]]\no_given_b: [[[0.5, 0.5], [0.5, 0.5]]]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "b_given_object[0]", "[0, 1]");
  write("version: 1\nlevels: [3]\nprior: 0.5\n" + good_b + "o_given_b: [[[0.5, 0.5], [0.5, 0.5]]]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "o_given_b[0][0]");
  write("version: 1\nlevels: [2, 2]\nprior: 0.5\n" + good_b + "o_given_b: [[[0.5, 0.5], [0.5, 0.5]]]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "b_given_object");
  write("version: 1\nlevels: [1]\n");
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "levels[0]");
  std::ofstream(path) << "{ not yaml";
  SM_EXPECT_INVALID((void)sm::NaiveBayesNet::load(path), "NaiveBayesNet::load", "path");
  std::remove(path.c_str());
}

TEST(NaiveBayesNet, CopiesAreIndependentAndTheTreeGrows) {
  sm::NaiveBayesNet a({3});
  Eigen::MatrixXd o(2, 3);
  o << 0.7, 0.2, 0.1, 0.1, 0.2, 0.7;
  a.set_o_given_b(0, o);
  a.set_b_given_object(0, Eigen::Matrix2d::Identity());
  const sm::NaiveBayesNet kept = a;
  const double before = *kept.posterior(Eigen::VectorXi::Constant(1, 2));
  a.set_prior(0.01);
  a.add_feature(4);
  EXPECT_EQ(a.features(), 2u);
  EXPECT_EQ(kept.features(), 1u);
  EXPECT_EQ(*kept.posterior(Eigen::VectorXi::Constant(1, 2)), before);
  EXPECT_NEAR(before, 0.7 / 0.8, 1e-15);
  // A new feature is uninformative: the posterior of the old evidence does not move.
  const double grown = *a.posterior(Eigen::Vector2i(2, 3));
  a.set_prior(0.5);
  EXPECT_NEAR(*a.posterior(Eigen::Vector2i(2, 0)), before, 1e-15);
  EXPECT_LT(grown, before);
}

TEST(NaiveBayesNet, BadInputThrows) {
  SM_EXPECT_INVALID(sm::NaiveBayesNet({}), "NaiveBayesNet", "levels.size()");
  SM_EXPECT_INVALID(sm::NaiveBayesNet({3, 1}), "NaiveBayesNet", "levels[1]");
  SM_EXPECT_INVALID(sm::NaiveBayesNet({17}), "NaiveBayesNet", "levels[0]");
  sm::NaiveBayesNet net({3, 2});
  SM_EXPECT_INVALID(net.set_prior(1.1), "NaiveBayesNet::set_prior", "p");
  SM_EXPECT_INVALID(net.set_prior(std::nan("")), "NaiveBayesNet::set_prior", "p");
  Eigen::Matrix2d unnormalised;
  unnormalised << 0.5, 0.4, 0.5, 0.5;
  SM_EXPECT_INVALID(net.set_b_given_object(0, unnormalised), "NaiveBayesNet::set_b_given_object", "cpt", "summing to 1");
  Eigen::Matrix2d negative;
  negative << 1.5, -0.5, 0.5, 0.5;
  SM_EXPECT_INVALID(net.set_b_given_object(1, negative), "NaiveBayesNet::set_b_given_object", "cpt", "[0, 1]");
  SM_EXPECT_INVALID(net.set_b_given_object(2, Eigen::Matrix2d::Identity()), "NaiveBayesNet::set_b_given_object", "i");
  SM_EXPECT_INVALID(net.set_o_given_b(1, Eigen::MatrixXd::Constant(2, 3, 1.0 / 3)), "NaiveBayesNet::set_o_given_b", "cpt", "2x2");
  SM_EXPECT_INVALID((void)net.posterior(Eigen::Vector3i(0, 0, 0)), "NaiveBayesNet::posterior", "observation");
  SM_EXPECT_INVALID((void)net.posterior(Eigen::Vector2i(3, 0)), "NaiveBayesNet::posterior", "observation", "[0, 3)");
  SM_EXPECT_INVALID((void)net.select(Eigen::MatrixXi::Zero(4, 3)), "NaiveBayesNet::select", "candidates", "2 columns");
  Eigen::MatrixXi c = Eigen::MatrixXi::Zero(4, 2);
  c(2, 1) = -1;
  SM_EXPECT_INVALID((void)net.select(c), "NaiveBayesNet::select", "candidates");
  Eigen::VectorXd short_out(3);
  SM_EXPECT_INVALID((void)net.select(Eigen::MatrixXi::Zero(4, 2), short_out), "NaiveBayesNet::select", "posteriors");
  SM_EXPECT_INVALID(net.learn({}), "NaiveBayesNet::learn", "data");
  sm::LabelledObservation wrong;
  wrong.levels = Eigen::Vector3i(0, 0, 0);
  SM_EXPECT_INVALID(net.learn({wrong}), "NaiveBayesNet::learn", "data[0].levels");
  sm::NaiveBayesNet::LearnParams lp;
  lp.laplace = 0.0;
  SM_EXPECT_INVALID(net.learn({wrong}, lp), "NaiveBayesNet::LearnParams::validate", "laplace");
  sm::NaiveBayesNet full(std::vector<int>(64, 2));
  SM_EXPECT_INVALID(full.add_feature(2), "NaiveBayesNet::add_feature", "features()");
}
