// MotorVocabulary and kmeans2: compactness against cv::kmeans (k-means++, same attempts),
// labels and compactness against a brute-force recomputation, exact recovery of separated
// clusters with Table 2's names, dual words, outliers, automatic k by silhouette (and the
// silhouette against a hand computation), save/load round trips in every format, corrupt files,
// bad input.
#include <sensorimotor/vocabulary.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace sm = sensorimotor;
namespace voc = sensorimotor::vocabulary;
using voc::MotorVocabulary;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sm_vocabulary_" + std::to_string(getpid()) + "_" + name)).string();
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Table 2's centroids (T_y, ω_z in deg/s) and names.
struct Word {
  double t_y, omega_z;
  const char* name;
};
const std::vector<Word>& table2() {
  static const std::vector<Word> words{{0, 4.4722, "left turn"},   {0.9948, -2.4749, "front right"}, {-0.9927, 3.8223, "back left"},
                                       {-0.9927, -3.6440, "back right"}, {0, -4.3646, "right turn"},  {-0.9972, 0.0386, "back"},
                                       {0.9973, 2.1350, "front left"},  {0.9974, 0.0488, "front"},      {0, 0, "stopped"}};
  return words;
}

// n samples per Table 2 word with Gaussian noise (σ_t on T_y, σ_w on ω_z); truth[i] = word.
Eigen::MatrixXd table2_samples(int per_word, double sigma_t, double sigma_w, std::uint64_t seed, std::vector<int>& truth) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto& words = table2();
  Eigen::MatrixXd s(per_word * static_cast<int>(words.size()), 2);
  truth.clear();
  int r = 0;
  for (int i = 0; i < per_word; ++i) {
    for (int w = 0; w < static_cast<int>(words.size()); ++w, ++r) {
      s(r, 0) = words[static_cast<std::size_t>(w)].t_y + sigma_t * g(rng);
      s(r, 1) = words[static_cast<std::size_t>(w)].omega_z + sigma_w * g(rng);
      truth.push_back(w);
    }
  }
  return s;
}

// Per-axis z-score, computed independently of the library.
voc::Points2 zscore(const Eigen::MatrixXd& s) {
  voc::Points2 z(s.rows(), 2);
  for (int c = 0; c < 2; ++c) {
    const double m = s.col(c).mean();
    const double sd = std::sqrt((s.col(c).array() - m).square().mean());
    z.col(c) = (s.col(c).array() - m) / sd;
  }
  return z;
}

double brute_compactness(const voc::Points2& z, const voc::Points2& centres, const std::vector<int>& labels) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < z.rows(); ++i) total += (z.row(i) - centres.row(labels[static_cast<std::size_t>(i)])).squaredNorm();
  return total;
}

double cv_compactness(const voc::Points2& z, int k, int attempts, std::uint64_t seed) {
  cv::Mat data(static_cast<int>(z.rows()), 2, CV_32F);
  for (int i = 0; i < data.rows; ++i) {
    data.at<float>(i, 0) = static_cast<float>(z(i, 0));
    data.at<float>(i, 1) = static_cast<float>(z(i, 1));
  }
  cv::theRNG().state = seed;
  cv::Mat labels, centres;
  cv::kmeans(data, k, labels, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6), attempts,
             cv::KMEANS_PP_CENTERS, centres);
  // Recomputed in double from OpenCV's centres and labels, as ours is.
  voc::Points2 c(k, 2);
  for (int j = 0; j < k; ++j) c.row(j) << centres.at<float>(j, 0), centres.at<float>(j, 1);
  std::vector<int> l(static_cast<std::size_t>(data.rows));
  for (int i = 0; i < data.rows; ++i) l[static_cast<std::size_t>(i)] = labels.at<int>(i);
  return brute_compactness(z, c, l);
}

}  // namespace

TEST(KMeans2, LabelsAreNearestCentroidsAndCompactnessIsTheirSum) {
  std::vector<int> truth;
  const voc::Points2 z = zscore(table2_samples(200, 0.3, 1.5, 7, truth));
  const voc::KMeansResult r = voc::kmeans2(z, 9, 11, 3);
  ASSERT_EQ(r.centroids.rows(), 9);
  ASSERT_EQ(r.labels.size(), static_cast<std::size_t>(z.rows()));
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    int best = 0;
    for (int j = 1; j < 9; ++j) {
      if ((z.row(i) - r.centroids.row(j)).squaredNorm() < (z.row(i) - r.centroids.row(best)).squaredNorm()) best = j;
    }
    EXPECT_EQ(r.labels[static_cast<std::size_t>(i)], best) << i;
  }
  // Converged: each centroid is the mean of its points.
  for (int j = 0; j < 9; ++j) {
    Eigen::RowVector2d sum = Eigen::RowVector2d::Zero();
    int n = 0;
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      if (r.labels[static_cast<std::size_t>(i)] == j) {
        sum += z.row(i);
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    EXPECT_LT((sum / n - r.centroids.row(j)).norm(), 1e-12) << j;
  }
  EXPECT_NEAR(r.compactness, brute_compactness(z, r.centroids, r.labels), 1e-9 * r.compactness);
}

TEST(KMeans2, CompactnessWithinOnePercentOfOpenCvKmeansPlusPlus) {
  // Person-following-like noise (clusters touching) and heavy overlap, k at and off the true
  // number. Each attempt lands in a local minimum drawn from the seeding, and the two libraries
  // draw differently: runs are compared in their sum over 16 seeds, and one by one at the true k
  // with 10 attempts.
  for (const double spread : {0.25, 0.45}) {
    for (const int k : {5, 9, 12}) {
      for (const int attempts : {3, 5, 10}) {
        double ours_sum = 0.0, theirs_sum = 0.0;
        for (std::uint64_t seed = 1; seed <= 16; ++seed) {
          std::vector<int> truth;
          const voc::Points2 z = zscore(table2_samples(120, spread, 4.0 * spread, seed, truth));
          const double ours = voc::kmeans2(z, k, seed, attempts).compactness;
          const double theirs = cv_compactness(z, k, attempts, seed);
          ours_sum += ours;
          theirs_sum += theirs;
          if (k == 9 && attempts == 10) {
            EXPECT_LE(ours, 1.01 * theirs) << "spread " << spread << " seed " << seed;
          }
        }
        EXPECT_LE(ours_sum, 1.01 * theirs_sum) << "spread " << spread << " k " << k << " attempts " << attempts;
      }
    }
  }
}

TEST(KMeans2, MoreAttemptsNeverWorseAndDeterministic) {
  std::vector<int> truth;
  const voc::Points2 z = zscore(table2_samples(100, 0.5, 2.0, 9, truth));
  const voc::KMeansResult a = voc::kmeans2(z, 9, 5, 1);
  const voc::KMeansResult b = voc::kmeans2(z, 9, 5, 6);  // the same first attempt, five more
  EXPECT_LE(b.compactness, a.compactness);
  const voc::KMeansResult c = voc::kmeans2(z, 9, 5, 6);
  EXPECT_EQ(b.labels, c.labels);
  EXPECT_EQ(b.centroids, c.centroids);
}

TEST(KMeans2, FewerDistinctPointsThanK) {
  voc::Points2 z(6, 2);
  z << 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2;
  const voc::KMeansResult r = voc::kmeans2(z, 4, 3, 2);
  EXPECT_EQ(r.compactness, 0.0);
  for (Eigen::Index i = 0; i < z.rows(); ++i) EXPECT_EQ(z.row(i), r.centroids.row(r.labels[static_cast<std::size_t>(i)]));
  voc::Points2 one(1, 2);
  one << 3, 4;
  EXPECT_EQ(voc::kmeans2(one, 1, 0, 1).centroids, one);
}

TEST(MeanSilhouette, MatchesAHandComputation) {
  voc::Points2 z(4, 2);
  z << 0, 0, 1, 0, 10, 0, 11, 0;
  // Point 0: a = 1, b = (10 + 11) / 2; point 1: a = 1, b = (9 + 10) / 2; symmetric for 2, 3.
  const double expected = ((10.5 - 1) / 10.5 + (9.5 - 1) / 9.5) / 2.0;
  EXPECT_NEAR(voc::mean_silhouette(z, {0, 0, 1, 1}), expected, 1e-15);
  // A singleton scores 0: point 3 alone, cluster {0, 1, 2}.
  const double a0 = (1 + 10) / 2.0, a1 = (1 + 9) / 2.0, a2 = (10 + 9) / 2.0;
  const double s = (11 - a0) / 11 + (10 - a1) / 10 + (1 - a2) / a2;
  EXPECT_NEAR(voc::mean_silhouette(z, {0, 0, 0, 1}), s / 4.0, 1e-15);
  EXPECT_EQ(voc::mean_silhouette(z, {0, 0, 0, 0}), 0.0);
}

TEST(MotorVocabulary, RecoversSeparatedClustersExactlyWithTable2Names) {
  std::vector<int> truth;
  const Eigen::MatrixXd s = table2_samples(60, 0.02, 0.1, 21, truth);
  const MotorVocabulary v = MotorVocabulary::learn(s, 9, 4, 5);
  ASSERT_EQ(v.size(), 9);
  // One-to-one: every sample of true word t is classified to the same learned word.
  std::map<int, int> learned_of;
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    const std::optional<int> w = v.classify(s.row(i).transpose());
    ASSERT_TRUE(w.has_value()) << i;
    const int t = truth[static_cast<std::size_t>(i)];
    if (!learned_of.count(t)) learned_of[t] = *w;
    EXPECT_EQ(learned_of[t], *w) << i;
  }
  std::set<int> distinct;
  for (const auto& [t, w] : learned_of) distinct.insert(w);
  EXPECT_EQ(distinct.size(), 9u);
  for (const auto& [t, w] : learned_of) {
    const Word& true_word = table2()[static_cast<std::size_t>(t)];
    EXPECT_NEAR(v.word(w).centroid.x(), true_word.t_y, 0.01);
    EXPECT_NEAR(v.word(w).centroid.y(), true_word.omega_z, 0.05);
    EXPECT_EQ(v.word(w).label, true_word.name);
    EXPECT_EQ(v.word(w).support, 60u);
  }
  EXPECT_EQ(v.training_outliers(), 0u);
  EXPECT_EQ(v.find("front"), learned_of[7]);
}

TEST(MotorVocabulary, DualWords) {
  std::vector<int> truth;
  const MotorVocabulary v = MotorVocabulary::learn(table2_samples(60, 0.05, 0.2, 3, truth), 9, 8, 5);
  const auto id = [&](const char* name) {
    const std::optional<int> w = v.find(name);
    EXPECT_TRUE(w.has_value()) << name;
    return w.value_or(-1);
  };
  EXPECT_EQ(v.dual(id("front")), id("back"));
  EXPECT_EQ(v.dual(id("back")), id("front"));
  EXPECT_EQ(v.dual(id("left turn")), id("right turn"));
  EXPECT_EQ(v.dual(id("right turn")), id("left turn"));
  EXPECT_EQ(v.dual(id("front left")), id("back right"));
  EXPECT_EQ(v.dual(id("back left")), id("front right"));
  EXPECT_EQ(v.dual(id("stopped")), id("stopped"));

  // A demonstrator who never reverses: front has no dual.
  Eigen::MatrixXd forward(300, 2);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 0.05);
  for (int i = 0; i < 300; ++i) {
    const int w = i % 3;  // front, left turn, right turn
    forward(i, 0) = (w == 0 ? 1.0 : 0.0) + g(rng);
    forward(i, 1) = (w == 1 ? 4.0 : w == 2 ? -4.0 : 0.0) + g(rng);
  }
  const MotorVocabulary f = MotorVocabulary::learn(forward, 3, 1, 3);
  ASSERT_TRUE(f.find("front").has_value());
  EXPECT_FALSE(f.dual(*f.find("front")).has_value());
  EXPECT_EQ(f.dual(*f.find("left turn")), f.find("right turn"));
}

TEST(MotorVocabulary, ClassifyIsTheNearestNormalisedCentroidWithinTheOutlierDistance) {
  std::vector<int> truth;
  const MotorVocabulary v = MotorVocabulary::learn(table2_samples(80, 0.2, 0.8, 5, truth), 9, 2, 4);
  EXPECT_GT(v.outlier_distance(), 0.0);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> t(-2.0, 2.0), w(-10.0, 10.0);
  int outliers = 0;
  for (int n = 0; n < 4000; ++n) {
    const Eigen::Vector2d s(t(rng), w(rng));
    const Eigen::Vector2d z((s.x() - v.mean().x()) / v.scale().x(), (s.y() - v.mean().y()) / v.scale().y());
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < v.size(); ++k) {
      const Eigen::Vector2d c = v.word(k).centroid;
      const double d = std::hypot((c.x() - v.mean().x()) / v.scale().x() - z.x(), (c.y() - v.mean().y()) / v.scale().y() - z.y());
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    EXPECT_EQ(v.nearest(s).word, best);
    EXPECT_NEAR(v.nearest(s).distance, best_d, 1e-12);
    const std::optional<int> c = v.classify(s);
    if (best_d > v.outlier_distance()) {
      EXPECT_FALSE(c.has_value());
      ++outliers;
    } else {
      EXPECT_EQ(c, best);
    }
  }
  EXPECT_GT(outliers, 100);  // the far corners of the box
  EXPECT_FALSE(v.classify(Eigen::Vector2d(0.0, 100.0)).has_value());
}

TEST(MotorVocabulary, TrainingOutliersAreCountedApart) {
  std::vector<int> truth;
  Eigen::MatrixXd s = table2_samples(50, 0.03, 0.1, 12, truth);
  const Eigen::Index n = s.rows();
  s.conservativeResize(n + 5, 2);
  for (int i = 0; i < 5; ++i) s.row(n + i) << 0.5, 1.0 + 0.01 * i;  // between front, front left and stopped
  const MotorVocabulary v = MotorVocabulary::learn(s, 9, 3, 5, [] {
    MotorVocabulary::Params p;
    p.outlier_sigmas = 5.0;
    return p;
  }());
  EXPECT_EQ(v.training_outliers(), 5u);
  std::size_t support = 0;
  for (const voc::MotorWord& w : v.words()) support += w.support;
  EXPECT_EQ(support + 5u, static_cast<std::size_t>(s.rows()));
  EXPECT_FALSE(v.classify(Eigen::Vector2d(0.5, 1.0)).has_value());
}

TEST(MotorVocabulary, AutomaticKBySilhouette) {
  std::vector<int> truth;
  const Eigen::MatrixXd s = table2_samples(40, 0.03, 0.15, 8, truth);
  double silhouette = 0.0;
  const MotorVocabulary v = MotorVocabulary::learn_auto(s, 3, 3, MotorVocabulary::Params(), &silhouette);
  EXPECT_EQ(v.size(), 9);
  EXPECT_GT(silhouette, 0.8);
  // Four blobs: k = 4.
  Eigen::MatrixXd four(200, 2);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 0.05);
  for (int i = 0; i < 200; ++i) four.row(i) << (i % 2 ? 1.0 : -1.0) + g(rng), (i % 4 < 2 ? 3.0 : -3.0) + g(rng);
  EXPECT_EQ(MotorVocabulary::learn_auto(four, 2).size(), 4);
}

TEST(MotorVocabulary, RenameAndFind) {
  std::vector<int> truth;
  MotorVocabulary v = MotorVocabulary::learn(table2_samples(20, 0.02, 0.1, 1, truth), 9, 1, 3);
  const int front = v.find("front").value();
  v.rename(front, "W8 (ahead)");
  EXPECT_EQ(v.word(front).label, "W8 (ahead)");
  EXPECT_FALSE(v.find("front").has_value());
  sm::test::expect_invalid_argument([&] { v.rename(front, "back"); }, {"MotorVocabulary::rename", "label"}, "duplicate");
  EXPECT_EQ(v.word(front).label, "W8 (ahead)");
  sm::test::expect_invalid_argument([&] { v.rename(front, ""); }, {"MotorVocabulary::rename", "label"}, "empty");
  sm::test::expect_invalid_argument([&] { v.rename(front, "a:b"); }, {"MotorVocabulary::rename", "label"}, "colon");
  sm::test::expect_invalid_argument([&] { v.rename(front, "12"); }, {"MotorVocabulary::rename", "label"}, "no letter");
  sm::test::expect_invalid_argument([&] { v.rename(front, std::string(65, 'a')); }, {"MotorVocabulary::rename", "label"}, "long");
  sm::test::expect_invalid_argument([&] { v.rename(9, "x"); }, {"MotorVocabulary::rename", "id"}, "unknown id");
  v.rename(front, "front");
  EXPECT_EQ(v.find("front"), front);
}

TEST(MotorVocabulary, SaveLoadRoundTripInEveryFormat) {
  std::vector<int> truth;
  MotorVocabulary v = MotorVocabulary::learn(table2_samples(40, 0.2, 0.8, 4, truth), 9, 6, 3);
  v.rename(0, "W1 renamed");
  v.rename(1, "e5");
  v.rename(2, "-x.1");
  v.rename(3, "(null)");
  v.rename(4, "True");
  for (const char* ext : {".yml", ".json", ".xml"}) {
    const std::string path = temp_path(std::string("round") + ext);
    v.save(path);
    const MotorVocabulary w = MotorVocabulary::load(path);
    ASSERT_EQ(w.size(), v.size()) << ext;
    for (int k = 0; k < v.size(); ++k) {
      EXPECT_EQ(w.word(k).centroid, v.word(k).centroid) << ext;
      EXPECT_EQ(w.word(k).label, v.word(k).label) << ext;
      EXPECT_EQ(w.word(k).support, v.word(k).support) << ext;
      EXPECT_EQ(w.dual(k), v.dual(k)) << ext;
    }
    EXPECT_EQ(w.mean(), v.mean());
    EXPECT_EQ(w.scale(), v.scale());
    EXPECT_EQ(w.outlier_distance(), v.outlier_distance());
    EXPECT_EQ(w.compactness(), v.compactness());
    EXPECT_EQ(w.training_outliers(), v.training_outliers());
    std::remove(path.c_str());
  }
}

TEST(MotorVocabulary, CorruptFilesAreInvalidArguments) {
  std::vector<int> truth;
  const MotorVocabulary v = MotorVocabulary::learn(table2_samples(20, 0.2, 0.8, 4, truth), 9, 6, 3);
  const std::string good = temp_path("good.yml");
  v.save(good);
  std::string text;
  {
    std::ifstream in(good);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  const std::string bad = temp_path("bad.yml");
  const auto expect_bad = [&](const std::string& content, const char* what) {
    write_file(bad, content);
    sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::load(bad); }, {"MotorVocabulary::load"}, what);
  };
  expect_bad("", "empty file");
  expect_bad("%YAML:1.0\n---\nfoo: [1, 2\n", "unterminated");
  expect_bad(text.substr(0, text.size() / 2), "truncated");
  expect_bad(replaced("sensorimotor.MotorVocabulary", "sensorimotor.Other"), "another format");
  expect_bad(replaced("version: 1", "version: 2"), "another version");
  expect_bad(replaced("scale:\n", "scale:\n   - -1.\n"), "three scales");
  expect_bad(replaced("zero_band:\n   - ", "zero_band:\n   - -"), "negative zero band");
  expect_bad(replaced("outlier_distance: ", "outlier_distance: -"), "negative outlier distance");
  expect_bad(replaced("support: ", "support: -"), "negative support");
  expect_bad(replaced("t_y: ", "t_y: .nan #"), "NaN centroid");
  expect_bad(std::string("%YAML:1.0\n---\nformat: \"sensorimotor.MotorVocabulary\"\nversion: 1\n\0\n", 64), "NUL byte");
  expect_bad("%YAML:1.0\n---\nformat: \"sensorimotor.MotorVocabulary\"\nversion: 1\nmean: [0., 0.]\nscale: [1., 1.]\n"
             "zero_band: [0., 0.]\noutlier_distance: 1.\ncompactness: 0.\ntraining_outliers: 0.\nwords: []\n", "no words");
  expect_bad("%YAML:1.0\n---\nformat: \"sensorimotor.MotorVocabulary\"\nversion: 1\nmean: [0., 0.]\nscale: [1., 1.]\n"
             "zero_band: [0., 0.]\noutlier_distance: 1.\ncompactness: 0.\ntraining_outliers: 0.\nwords:\n"
             "  - { label: \"a\", t_y: 0., omega_z: 0., support: 1. }\n  - { label: \"a\", t_y: 1., omega_z: 0., support: 1. }\n",
             "duplicate labels");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::load(temp_path("missing.yml")); }, {"MotorVocabulary::load", "path"}, "missing");
  sm::test::expect_invalid_argument([&] { v.save("/nonexistent_dir/x.yml"); }, {"MotorVocabulary::save", "path"}, "unwritable");
  std::remove(good.c_str());
  std::remove(bad.c_str());
}

TEST(MotorVocabulary, BadInput) {
  std::vector<int> truth;
  const Eigen::MatrixXd s = table2_samples(2, 0.1, 0.1, 1, truth);  // 18 samples
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(s, 19, 1); }, {"MotorVocabulary::learn", "k"}, "k > samples");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(s, 0, 1); }, {"MotorVocabulary::learn", "k"}, "k = 0");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(s, 3, 1, 0); }, {"MotorVocabulary::learn", "attempts"}, "attempts");
  Eigen::MatrixXd nan = s;
  nan(4, 1) = std::numeric_limits<double>::quiet_NaN();
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(nan, 3, 1); }, {"MotorVocabulary::learn", "samples"}, "NaN");
  nan(4, 1) = std::numeric_limits<double>::infinity();
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn_auto(nan, 1); }, {"MotorVocabulary::learn_auto", "samples"}, "Inf");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(Eigen::MatrixXd(5, 3), 3, 1); }, {"MotorVocabulary::learn", "samples"}, "3 columns");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(Eigen::MatrixXd(0, 2), 1, 1); }, {"MotorVocabulary::learn", "samples"}, "empty");
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn_auto(s.topRows(2), 1); }, {"MotorVocabulary::learn_auto", "samples"}, "2 rows");
  MotorVocabulary::Params p;
  p.zero_fraction = 1.0;
  sm::test::expect_invalid_argument([&] { (void)MotorVocabulary::learn(s, 3, 1, 1, p); }, {"MotorVocabulary::Params::validate", "zero_fraction"}, "params");
  const MotorVocabulary v = MotorVocabulary::learn(s, 3, 1);
  sm::test::expect_invalid_argument([&] { (void)v.classify(Eigen::Vector2d(std::nan(""), 0)); }, {"MotorVocabulary::classify", "sample"}, "NaN sample");
  sm::test::expect_invalid_argument([&] { (void)v.dual(-1); }, {"MotorVocabulary::dual", "id"}, "dual id");
  sm::test::expect_invalid_argument([&] { (void)v.word(3); }, {"MotorVocabulary::word", "id"}, "word id");
  sm::test::expect_invalid_argument([&] { (void)voc::kmeans2(voc::Points2(4, 2).setZero(), 5, 1, 1); }, {"vocabulary::kmeans2", "k"}, "kmeans2 k");
  sm::test::expect_invalid_argument([&] { MotorVocabulary({}, {0, 0}, {1, 1}, {0, 0}, 1.0); }, {"MotorVocabulary", "words"}, "no words");
  sm::test::expect_invalid_argument([&] { MotorVocabulary({{{0, 0}, "a", 0}}, {0, 0}, {0, 1}, {0, 0}, 1.0); }, {"MotorVocabulary", "scale"}, "zero scale");
  // A constant axis normalises with σ = 1 and still clusters.
  Eigen::MatrixXd flat(10, 2);
  for (int i = 0; i < 10; ++i) flat.row(i) << 0.0, i < 5 ? -4.0 : 4.0;
  const MotorVocabulary f = MotorVocabulary::learn(flat, 2, 1);
  EXPECT_EQ(f.scale().x(), 1.0);
  EXPECT_TRUE(f.find("left turn").has_value());
  EXPECT_TRUE(f.find("right turn").has_value());
}
