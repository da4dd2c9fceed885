// ColorGmm: log-likelihood against a direct evaluation of eq. (14), the seeded EM fit against
// a known mixture, exact save/load, corrupt files and bad input.
#include "scene_support.hpp"

#include <sensorimotor/segmentation/color_gmm.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace sm = sensorimotor;
using sm::ColorGmm;

namespace {

ColorGmm three_components() {
  ColorGmm::Component a, b, c;
  a.weight = 0.5;
  a.mean = Eigen::Vector3d(120, 150, 210);
  a.covariance << 30, 8, -4, 8, 40, 6, -4, 6, 25;
  b.weight = 0.3;
  b.mean = Eigen::Vector3d(60, 90, 140);
  b.covariance << 12, 0, 0, 0, 15, 2, 0, 2, 18;
  c.weight = 0.2;
  c.mean = Eigen::Vector3d(200, 190, 230);
  c.covariance << 80, -10, 5, -10, 60, 0, 5, 0, 70;
  return ColorGmm({a, b, c});
}

// eq. (14) as printed but with the 3-D normaliser: Σ ω_k (2π)^{−3/2} det^{−1/2} exp(−½ dᵀ Σ⁻¹ d).
double direct(const ColorGmm& g, const Eigen::Vector3d& I) {
  double p = 0.0;
  for (const ColorGmm::Component& c : g.components()) {
    const Eigen::Vector3d d = I - c.mean;
    p += c.weight / (std::pow(2 * M_PI, 1.5) * std::sqrt(c.covariance.determinant())) *
         std::exp(-0.5 * d.dot(c.covariance.inverse() * d));
  }
  return p;
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "sm_gmm_" + name; }

// N samples of a known two-component mixture as an N × 1 CV_32FC3 image.
cv::Mat samples(int n, std::uint64_t seed, std::vector<int>* labels = nullptr) {
  sm::test::Normal normal(seed);
  const Eigen::Vector3d m0(100, 140, 200), m1(40, 180, 60);
  Eigen::Matrix3d L0, L1;  // Cholesky factors of the covariances
  L0 << 5, 0, 0, 2, 6, 0, 1, -1, 4;
  L1 << 3, 0, 0, 0, 4, 0, 0, 1, 7;
  cv::Mat out(n, 1, CV_32FC3);
  for (int i = 0; i < n; ++i) {
    const bool second = static_cast<double>(normal.engine()() >> 11) * (1.0 / 9007199254740992.0) < 0.3;
    const Eigen::Vector3d z(normal(), normal(), normal());
    const Eigen::Vector3d x = second ? Eigen::Vector3d(m1 + L1 * z) : Eigen::Vector3d(m0 + L0 * z);
    out.at<cv::Vec3f>(i) = cv::Vec3f(static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]));
    if (labels != nullptr) labels->push_back(second ? 1 : 0);
  }
  return out;
}

void expect_rejected(const std::string& name, const std::string& text, const char* needle) {
  sm::test::expect_load_rejected(temp_path(name), text, [](const std::string& path) { return ColorGmm::load(path); }, "ColorGmm::load", needle);
}

}  // namespace

TEST(ColorGmm, LogLikelihoodIsEquation14) {
  const ColorGmm g = three_components();
  sm::test::Normal normal(9);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d I(128 + 40 * normal(), 150 + 40 * normal(), 180 + 40 * normal());
    const double p = direct(g, I);
    if (p < 1e-300) continue;
    EXPECT_NEAR(g.log_likelihood(I), std::log(p), 1e-9 * (1 + std::abs(std::log(p))));
  }
  // Far colours: log-sum-exp keeps a finite answer where the direct sum underflows.
  const double far = g.log_likelihood(Eigen::Vector3d(-2000, 5000, 0));
  EXPECT_TRUE(std::isfinite(far));
  EXPECT_LT(far, -700.0);
}

TEST(ColorGmm, ImageLogLikelihoodIsPerPixel) {
  const ColorGmm g = three_components();
  cv::Mat image(7, 9, CV_8UC3), f;
  cv::RNG(3).fill(image, cv::RNG::UNIFORM, 40, 240);
  cv::Mat out;
  g.log_likelihood(image, out);
  ASSERT_EQ(out.type(), CV_32FC1);
  image.convertTo(f, CV_32FC3);
  cv::Mat out_f;
  g.log_likelihood(f, out_f);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b c = image.at<cv::Vec3b>(y, x);
      const double want = std::log(direct(g, Eigen::Vector3d(c[0], c[1], c[2])));
      EXPECT_NEAR(out.at<float>(y, x), want, 1e-4 * (1 + std::abs(want)));
      EXPECT_EQ(out.at<float>(y, x), out_f.at<float>(y, x));
    }
  }
}

TEST(ColorGmm, FitRecoversAKnownMixture) {
  const cv::Mat data = samples(20000, 5);
  ColorGmm::Params p;
  p.components = 2;
  p.variance_floor = 1.0;
  const ColorGmm g = ColorGmm::fit(data, cv::Mat(), p);
  ASSERT_EQ(g.size(), 2);
  EXPECT_TRUE(g.fit_report().converged);
  EXPECT_EQ(g.fit_report().samples, 20000U);
  const int first = g.components()[0].mean[1] < 160 ? 0 : 1;  // the one near (100, 140, 200)
  const ColorGmm::Component& c0 = g.components()[static_cast<std::size_t>(first)];
  const ColorGmm::Component& c1 = g.components()[static_cast<std::size_t>(1 - first)];
  EXPECT_NEAR(c0.weight, 0.7, 0.02);
  EXPECT_LT((c0.mean - Eigen::Vector3d(100, 140, 200)).norm(), 0.5);
  EXPECT_LT((c1.mean - Eigen::Vector3d(40, 180, 60)).norm(), 0.5);
  Eigen::Matrix3d L0, L1;
  L0 << 5, 0, 0, 2, 6, 0, 1, -1, 4;
  L1 << 3, 0, 0, 0, 4, 0, 0, 1, 7;
  EXPECT_LT((c0.covariance - L0 * L0.transpose()).norm(), 0.08 * (L0 * L0.transpose()).norm());
  EXPECT_LT((c1.covariance - L1 * L1.transpose()).norm(), 0.08 * (L1 * L1.transpose()).norm());
  // The reported mean log-likelihood is that of the returned model on the samples.
  double total = 0.0;
  for (int i = 0; i < data.rows; ++i) {
    const cv::Vec3f v = data.at<cv::Vec3f>(i);
    total += std::log(direct(g, Eigen::Vector3d(v[0], v[1], v[2])));
  }
  EXPECT_NEAR(g.fit_report().mean_log_likelihood, total / data.rows, 1e-3);
}

TEST(ColorGmm, SameSeedSameModelAndTheMaskSelects) {
  const cv::Mat data = samples(3000, 8);
  ColorGmm::Params p;
  p.max_samples = 1000;  // a seeded subset
  const ColorGmm a = ColorGmm::fit(data, cv::Mat(), p), b = ColorGmm::fit(data, cv::Mat(), p);
  ASSERT_EQ(a.size(), b.size());
  for (int k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a.components()[static_cast<std::size_t>(k)].mean, b.components()[static_cast<std::size_t>(k)].mean);
    EXPECT_EQ(a.components()[static_cast<std::size_t>(k)].covariance, b.components()[static_cast<std::size_t>(k)].covariance);
  }
  EXPECT_EQ(a.fit_report().samples, 1000U);
  // A mask selecting only the second cluster's samples gives a model centred on it.
  std::vector<int> labels;
  const cv::Mat data2 = samples(2000, 8, &labels);
  cv::Mat mask(data2.size(), CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < data2.rows; ++i) mask.at<std::uint8_t>(i) = labels[static_cast<std::size_t>(i)] == 1 ? 255 : 0;
  p.components = 1;
  const ColorGmm only = ColorGmm::fit(data2, mask, p);
  EXPECT_LT((only.components()[0].mean - Eigen::Vector3d(40, 180, 60)).norm(), 1.0);
}

TEST(ColorGmm, SaveLoadRoundTripIsExact) {
  const ColorGmm g = ColorGmm::fit(samples(2000, 2));
  for (const char* ext : {".yml", ".json", ".xml"}) {
    const std::string path = temp_path(std::string("round") + ext);
    g.save(path);
    const ColorGmm back = ColorGmm::load(path);
    ASSERT_EQ(back.size(), g.size()) << ext;
    for (int k = 0; k < g.size(); ++k) {
      const auto& x = g.components()[static_cast<std::size_t>(k)];
      const auto& y = back.components()[static_cast<std::size_t>(k)];
      EXPECT_EQ(x.weight, y.weight) << ext;
      EXPECT_EQ(x.mean, y.mean) << ext;
      EXPECT_EQ(x.covariance, y.covariance) << ext;
    }
    EXPECT_EQ(back.log_likelihood(Eigen::Vector3d(90, 150, 120)), g.log_likelihood(Eigen::Vector3d(90, 150, 120)));
    std::remove(path.c_str());
  }
}

TEST(ColorGmm, CorruptFilesAndComponentsAreRejected) {
  const std::string good = temp_path("good.yml");
  three_components().save(good);
  std::string text;
  {
    std::ifstream in(good);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  SM_EXPECT_INVALID((void)ColorGmm::load(temp_path("missing.yml")), "ColorGmm::load", "path");
  expect_rejected("garbage.yml", "%YAML:1.0\n---\n[[[[", "path");
  expect_rejected("format.yml", replaced("sensorimotor.ColorGmm", "sensorimotor.BackgroundModel"), "format");
  expect_rejected("version.yml", replaced("version: 1", "version: 0"), "version");
  expect_rejected("weight.yml", replaced("weight: 5.", "weight: -5."), "components");
  expect_rejected("weightstr.yml", replaced("weight: 5.", "weight: abc"), "weight");
  expect_rejected("mean.yml", replaced("mean:\n", "mean:\n         - 1.\n"), "mean");  // four numbers
  expect_rejected("nocomp.yml", replaced("components:", "others:"), "components");

  ColorGmm::Component c;
  c.weight = 1.0;
  c.mean = Eigen::Vector3d(1, 2, 3);
  c.covariance = Eigen::Matrix3d::Identity();
  SM_EXPECT_INVALID(ColorGmm(std::vector<ColorGmm::Component>{}), "ColorGmm", "components", "got 0");
  SM_EXPECT_INVALID(ColorGmm(std::vector<ColorGmm::Component>(17, c)), "ColorGmm", "components", "got 17");
  ColorGmm::Component bad = c;
  bad.covariance(0, 0) = -1;
  SM_EXPECT_INVALID(ColorGmm({bad}), "ColorGmm", "components[0].covariance");
  bad = c;
  bad.covariance(0, 1) = 0.5;  // asymmetric
  SM_EXPECT_INVALID(ColorGmm({bad}), "ColorGmm", "components[0].covariance", "symmetric");
  bad = c;
  bad.mean[2] = std::nan("");
  SM_EXPECT_INVALID(ColorGmm({bad}), "ColorGmm", "components[0].mean");
  bad = c;
  bad.weight = 0.5;
  SM_EXPECT_INVALID(ColorGmm({bad}), "ColorGmm", "components", "summing to 1");
  std::remove(good.c_str());
}

TEST(ColorGmm, BadInput) {
  const ColorGmm empty;
  EXPECT_TRUE(empty.empty());
  SM_EXPECT_INVALID((void)empty.log_likelihood(Eigen::Vector3d(1, 2, 3)), "ColorGmm::log_likelihood", "model", "empty");
  cv::Mat out;
  SM_EXPECT_INVALID(empty.log_likelihood(cv::Mat(2, 2, CV_8UC3), out), "ColorGmm::log_likelihood", "model");
  SM_EXPECT_INVALID(empty.save(temp_path("empty.yml")), "ColorGmm::save", "model");
  const ColorGmm g = three_components();
  SM_EXPECT_INVALID((void)g.log_likelihood(Eigen::Vector3d(1, std::nan(""), 3)), "ColorGmm::log_likelihood", "bgr");
  SM_EXPECT_INVALID(g.log_likelihood(cv::Mat(2, 2, CV_8UC1), out), "ColorGmm::log_likelihood", "image");
  cv::Mat img(2, 2, CV_8UC3);
  SM_EXPECT_INVALID(g.log_likelihood(img, img), "ColorGmm::log_likelihood", "out");

  using P = ColorGmm::Params;
  const auto with = [](auto edit) {
    P p;
    edit(p);
    return p;
  };
  const cv::Mat data = samples(100, 1);
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.components = 0; })), "ColorGmm::Params::validate", "components");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.components = 17; })), "ColorGmm::Params::validate", "components");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.max_iterations = 0; })), "ColorGmm::Params::validate",
                    "max_iterations");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.tolerance = -1; })), "ColorGmm::Params::validate", "tolerance");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.variance_floor = 0; })), "ColorGmm::Params::validate",
                    "variance_floor");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(), with([](P& p) { p.max_samples = 0; })), "ColorGmm::Params::validate", "max_samples");
  SM_EXPECT_INVALID((void)ColorGmm::fit(cv::Mat(), cv::Mat()), "ColorGmm::fit", "image");
  SM_EXPECT_INVALID((void)ColorGmm::fit(cv::Mat(3, 3, CV_16UC3), cv::Mat()), "ColorGmm::fit", "image", "CV_8UC3");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(3, 1, CV_8UC1)), "ColorGmm::fit", "mask");
  SM_EXPECT_INVALID((void)ColorGmm::fit(data, cv::Mat(100, 1, CV_8UC1, cv::Scalar(0))), "ColorGmm::fit", "mask", "got 0");
  cv::Mat nan_data = data.clone();
  nan_data.at<cv::Vec3f>(4)[1] = std::nanf("");
  SM_EXPECT_INVALID((void)ColorGmm::fit(nan_data, cv::Mat()), "ColorGmm::fit", "image", "finite");
}
