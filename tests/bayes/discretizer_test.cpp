// Discretizer: the nearest prototype against a brute-force scan, prototypes learned from three
// separated clusters against the cluster means, determinism, save/load round trips in every
// cv::FileStorage format, foreign and corrupt files, copies, bad input.
#include <sensorimotor/bayes/discretizer.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace sm = sensorimotor;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sm_bayes_" + std::to_string(getpid()) + "_" + name)).string();
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

int brute_level(const std::vector<double>& p, double v) {
  int best = 0;
  for (int k = 1; k < static_cast<int>(p.size()); ++k) {
    if (std::abs(v - p[static_cast<std::size_t>(k)]) < std::abs(v - p[static_cast<std::size_t>(best)])) best = k;
  }
  return best;
}

}  // namespace

TEST(Discretizer, NearestPrototypeMatchesABruteForceScan) {
  const sm::Discretizer d({{0.0, 1.0, 4.0}, {-3.0, -1.0}, {0.5, 0.5, 2.0, 10.0}});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-6.0, 12.0);
  for (int n = 0; n < 3000; ++n) {
    for (std::size_t i = 0; i < d.features(); ++i) {
      const double v = u(rng);
      EXPECT_EQ(d.level(i, v), brute_level(d.prototypes(i), v)) << i << " " << v;
    }
  }
  // Midpoints go to the lower level; equal prototypes to the first of them.
  EXPECT_EQ(d.level(0, 0.5), 0);
  EXPECT_EQ(d.level(0, 2.5), 1);
  EXPECT_EQ(d.level(0, 2.5000001), 2);
  EXPECT_EQ(d.level(2, 0.5), 0);
  EXPECT_EQ(d.level(2, -100.0), 0);
  EXPECT_EQ(d.level(2, 1e6), 3);
  EXPECT_EQ(d.level(2, 1e300), 0);  // every distance rounds to 1e300: equal, so the lowest level
  const Eigen::VectorXi o = d.discretize(Eigen::Vector3d(3.0, -1.9, 6.1));
  EXPECT_EQ(o, Eigen::Vector3i(2, 1, 3));
  EXPECT_EQ(d.level_counts(), (std::vector<int>{3, 2, 4}));
}

TEST(Discretizer, LearnsTheMeansOfSeparatedClusters) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  const double centres[2][3] = {{0.0, 1.0, 3.0}, {-10.0, 5.0, 40.0}};
  const int per = 300;
  Eigen::MatrixXd samples(3 * per, 2);
  double sums[2][3] = {};
  for (int k = 0; k < 3; ++k) {
    for (int n = 0; n < per; ++n) {
      for (int f = 0; f < 2; ++f) {
        const double v = centres[f][k] + noise(rng) * (f == 0 ? 1.0 : 10.0);
        samples(k * per + n, f) = v;
        sums[f][k] += v;
      }
    }
  }
  const sm::Discretizer d = sm::Discretizer::learn(samples);
  ASSERT_EQ(d.features(), 2u);
  for (int f = 0; f < 2; ++f) {
    ASSERT_EQ(d.levels(static_cast<std::size_t>(f)), 3);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.prototypes(static_cast<std::size_t>(f))[static_cast<std::size_t>(k)], sums[f][k] / per, 1e-9);
  }
  // Same data, same prototypes; row order does not matter.
  Eigen::MatrixXd reversed = samples.colwise().reverse();
  const sm::Discretizer again = sm::Discretizer::learn(reversed);
  for (std::size_t f = 0; f < 2; ++f) EXPECT_EQ(again.prototypes(f), d.prototypes(f));
  // K = 2 and K = 5 work too; with fewer distinct values than levels, prototypes repeat.
  sm::Discretizer::Params p;
  p.levels = 5;
  const sm::Discretizer five = sm::Discretizer::learn(samples, p);
  EXPECT_EQ(five.levels(0), 5);
  Eigen::MatrixXd constant = Eigen::MatrixXd::Constant(10, 1, 2.5);
  const sm::Discretizer flat = sm::Discretizer::learn(constant);
  EXPECT_EQ(flat.prototypes(0), (std::vector<double>{2.5, 2.5, 2.5}));
  EXPECT_EQ(flat.level(0, 7.0), 0);
  // Extreme but finite values do not overflow the means.
  Eigen::MatrixXd extreme(4, 1);
  extreme << -1.7e308, -1.6e308, 1.7e308, 1.75e308;
  const sm::Discretizer e = sm::Discretizer::learn(extreme);
  for (const double v : e.prototypes(0)) EXPECT_TRUE(std::isfinite(v));
}

TEST(Discretizer, SaveLoadRoundTripsInEveryFormat) {
  const sm::Discretizer d({{0.1, 1.0 / 3.0, 1e300}, {-5e-324, 0.0, 1e-300, 7.25}});
  for (const char* ext : {".yml", ".json", ".xml", ".yml.gz"}) {
    const std::string path = temp_path(std::string("disc") + ext);
    d.save(path);
    const sm::Discretizer back = sm::Discretizer::load(path);
    ASSERT_EQ(back.features(), d.features()) << ext;
    for (std::size_t i = 0; i < d.features(); ++i) EXPECT_EQ(back.prototypes(i), d.prototypes(i)) << ext;
    std::remove(path.c_str());
  }
}

TEST(Discretizer, ForeignAndCorruptFilesAreRejected) {
  const std::string path = temp_path("bad_disc.yml");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(temp_path("missing.yml")), "Discretizer::load", "path");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.NaiveBayesNet\"\nversion: 1\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "format");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 2\nprototypes: [[0, 1]]\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "version");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 1\nprototypes: [[1, 0]]\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "ascending");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 1\nprototypes: [[0, .nan]]\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "finite");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 1\nprototypes: [[0, \"a\"]]\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "number");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 1\nprototypes: []\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "prototypes");
  write_file(path, "%YAML:1.0\n---\nformat: \"sensorimotor.Discretizer\"\nversion: 1\nprototypes: [[0, 1], [2]]\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "prototypes[1]");
  write_file(path, "%YAML:1.0\n---\nformat: [\n");
  SM_EXPECT_INVALID((void)sm::Discretizer::load(path), "Discretizer::load", "path");
  std::remove(path.c_str());
  const sm::Discretizer d({{0.0, 1.0}});
  SM_EXPECT_INVALID(d.save("/nonexistent_dir_sm/x.yml"), "Discretizer::save", "path");
}

TEST(Discretizer, CopiesAreIndependentValues) {
  sm::Discretizer a({{0.0, 1.0, 2.0}});
  const sm::Discretizer kept = a;
  a = sm::Discretizer({{5.0, 6.0}});
  EXPECT_EQ(kept.prototypes(0), (std::vector<double>{0.0, 1.0, 2.0}));
  EXPECT_EQ(kept.level(0, 1.9), 2);
  EXPECT_EQ(a.level(0, 1.9), 0);
}

TEST(Discretizer, BadInputThrows) {
  SM_EXPECT_INVALID(sm::Discretizer(std::vector<std::vector<double>>{}), "Discretizer", "prototypes.size()");
  SM_EXPECT_INVALID(sm::Discretizer(std::vector<std::vector<double>>{{0.0}}), "Discretizer", "prototypes[0]", "2 to 16");
  SM_EXPECT_INVALID(sm::Discretizer({{0.0, 1.0}, {2.0, 1.0}}), "Discretizer", "prototypes[1]", "ascending");
  SM_EXPECT_INVALID(sm::Discretizer({{0.0, std::numeric_limits<double>::infinity()}}), "Discretizer", "finite");
  SM_EXPECT_INVALID(sm::Discretizer(std::vector<std::vector<double>>(65, {0.0, 1.0})), "Discretizer", "prototypes.size()");
  const sm::Discretizer d({{0.0, 1.0}, {0.0, 1.0}});
  SM_EXPECT_INVALID((void)d.level(2, 0.0), "Discretizer::level", "i");
  SM_EXPECT_INVALID((void)d.level(0, std::nan("")), "Discretizer::level", "v");
  Eigen::VectorXi out(2);
  SM_EXPECT_INVALID(d.discretize(Eigen::Vector3d(0, 0, 0), out), "Discretizer::discretize", "f");
  Eigen::VectorXi short_out(1);
  SM_EXPECT_INVALID(d.discretize(Eigen::Vector2d(0, 0), short_out), "Discretizer::discretize", "levels");
  SM_EXPECT_INVALID(d.discretize(Eigen::Vector2d(0, std::nan("")), out), "Discretizer::discretize", "f");
  SM_EXPECT_INVALID((void)sm::Discretizer::learn(Eigen::MatrixXd(0, 2)), "Discretizer::learn", "samples");
  Eigen::MatrixXd nan_samples = Eigen::MatrixXd::Zero(3, 2);
  nan_samples(1, 1) = std::nan("");
  SM_EXPECT_INVALID((void)sm::Discretizer::learn(nan_samples), "Discretizer::learn", "samples", "finite");
  sm::Discretizer::Params p;
  p.levels = 1;
  SM_EXPECT_INVALID((void)sm::Discretizer::learn(Eigen::MatrixXd::Zero(3, 2), p), "Discretizer::Params::validate", "levels");
}
