// BackgroundModel: mean and covariance against a naive per-pixel computation, the floor,
// diagonal mode, the disparity mean, eq. (12)–(13) evaluated directly, exact save/load, corrupt
// files and bad input.
#include "scene_support.hpp"

#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/smoothing.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace sm = sensorimotor;
using sm::BackgroundModel;

namespace {

std::vector<cv::Mat> random_frames(cv::Size size, int n, std::uint64_t seed) {
  std::vector<cv::Mat> frames;
  cv::Mat base(size, CV_8UC3);
  cv::RNG(seed).fill(base, cv::RNG::UNIFORM, 20, 230);
  for (int k = 0; k < n; ++k) {
    cv::Mat noise(size, CV_16SC3), f;
    cv::RNG(seed * 31 + k).fill(noise, cv::RNG::NORMAL, 0, 4 + k % 3);
    base.convertTo(f, CV_16SC3);
    f += noise;
    f.convertTo(f, CV_8UC3);
    frames.push_back(f);
  }
  return frames;
}

// The naive model: per-pixel sample mean and ML covariance of the given colour images
// (CV_32FC3), eigenvalues raised to the floor with cv::eigen.
void naive(const std::vector<cv::Mat>& colours, double floor, bool diagonal, cv::Mat& mean, cv::Mat& cov) {
  const cv::Size size = colours[0].size();
  mean.create(size, CV_64FC3);
  cov.create(size, CV_64FC(6));
  const double n = static_cast<double>(colours.size());
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      double m[3] = {0, 0, 0};
      for (const cv::Mat& c : colours) {
        for (int i = 0; i < 3; ++i) m[i] += c.at<cv::Vec3f>(y, x)[i];
      }
      for (double& v : m) v /= n;
      cv::Matx33d S = cv::Matx33d::zeros();
      for (const cv::Mat& c : colours) {
        const cv::Vec3f v = c.at<cv::Vec3f>(y, x);
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) S(i, j) += (v[i] - m[i]) * (v[j] - m[j]) / n;
        }
      }
      if (diagonal) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) S(i, j) = i == j ? std::max(S(i, i), floor) : 0.0;
        }
      } else {
        cv::Mat values, vectors;
        cv::eigen(cv::Mat(S), values, vectors);  // rows of `vectors` are eigenvectors
        cv::Matx33d F = cv::Matx33d::zeros();
        for (int k = 0; k < 3; ++k) {
          const double l = std::max(values.at<double>(k), floor);
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) F(i, j) += l * vectors.at<double>(k, i) * vectors.at<double>(k, j);
          }
        }
        S = F;
      }
      mean.at<cv::Vec3d>(y, x) = cv::Vec3d(m[0], m[1], m[2]);
      cov.at<cv::Vec<double, 6>>(y, x) = cv::Vec<double, 6>(S(0, 0), S(0, 1), S(0, 2), S(1, 1), S(1, 2), S(2, 2));
    }
  }
}

void expect_model_equals(const BackgroundModel& model, const cv::Mat& mean, const cv::Mat& cov) {
  cv::Mat m64, c64;
  model.mean().convertTo(m64, CV_64FC3);
  model.covariance().convertTo(c64, CV_64FC(6));
  EXPECT_LT(cv::norm(m64, mean, cv::NORM_INF), 1e-3);
  // Covariances to float precision of their scale.
  EXPECT_LT(cv::norm(c64, cov, cv::NORM_INF), 1e-4 * (1.0 + cv::norm(cov, cv::NORM_INF)));
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "sm_bg_" + name; }

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

// Writes `text` to a file and expects load() to reject it naming `needle`.
void expect_rejected(const std::string& name, const std::string& text, const char* needle) {
  sm::test::expect_load_rejected(temp_path(name), text, [](const std::string& path) { return BackgroundModel::load(path); }, "BackgroundModel::load", needle);
}

}  // namespace

TEST(BackgroundModel, MeanAndCovarianceEqualANaivePerPixelComputation) {
  const std::vector<cv::Mat> frames = random_frames({23, 17}, 6, 7);
  for (const double sigma : {0.0, 1.5}) {
    for (const bool diagonal : {false, true}) {
      BackgroundModel::Params p;
      p.smoothing_sigma = sigma;
      p.variance_floor = 9.0;
      p.covariance = diagonal ? sm::CovarianceMode::diagonal : sm::CovarianceMode::full;
      BackgroundModel model(p);
      std::vector<cv::Mat> colours;
      for (const cv::Mat& f : frames) {
        model.add(f);
        cv::Mat c;
        if (sigma == 0.0) {
          f.convertTo(c, CV_32FC3);
        } else {
          sm::smooth_bgr(f, sigma, c);  // checked against cv::sepFilter2D in smoothing_test
        }
        colours.push_back(c);
      }
      model.freeze();
      cv::Mat mean, cov;
      naive(colours, 9.0, diagonal, mean, cov);
      SCOPED_TRACE(testing::Message() << "sigma " << sigma << " diagonal " << diagonal);
      expect_model_equals(model, mean, cov);
      EXPECT_EQ(model.frames(), 6U);
      EXPECT_TRUE(model.frozen());
    }
  }
}

TEST(BackgroundModel, TheFloorIsTheSmallestEigenvalue) {
  // Constant frames: zero sample covariance, floored to floor · I.
  BackgroundModel::Params p;
  p.smoothing_sigma = 0.0;
  p.variance_floor = 2.5;
  BackgroundModel model(p);
  const cv::Mat flat(5, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  model.add(flat);
  model.add(flat);
  model.freeze();
  const cv::Vec<float, 6> c = model.covariance().at<cv::Vec<float, 6>>(2, 3);
  EXPECT_FLOAT_EQ(c[0], 2.5f);
  EXPECT_FLOAT_EQ(c[3], 2.5f);
  EXPECT_FLOAT_EQ(c[5], 2.5f);
  EXPECT_NEAR(c[1], 0.0f, 1e-6);
  EXPECT_NEAR(c[2], 0.0f, 1e-6);
  EXPECT_NEAR(c[4], 0.0f, 1e-6);
  EXPECT_EQ(model.mean().at<cv::Vec3f>(2, 3), cv::Vec3f(10, 20, 30));
}

TEST(BackgroundModel, DisparityMeanOverValidSamples) {
  const cv::Size size(4, 3);
  BackgroundModel::Params p;
  p.min_disparity_fraction = 0.5;
  BackgroundModel model(p);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  // Pixel (0,0): 10, 20, 30, 40 → 25. (1,0): 10, NaN, −3, 0 → one valid of 4 < 50 %: none.
  // (2,0): 8, Inf, 12, NaN → 10 (2 of 4). Others: 50 always.
  const float a[4][3] = {{10, 10, 8}, {20, nan, inf}, {30, -3, 12}, {40, 0, nan}};
  for (int k = 0; k < 4; ++k) {
    cv::Mat d(size, CV_32F, cv::Scalar(50));
    d.at<float>(0, 0) = a[k][0];
    d.at<float>(0, 1) = a[k][1];
    d.at<float>(0, 2) = a[k][2];
    model.add(cv::Mat(size, CV_8UC3, cv::Scalar::all(100 + k)), d);
  }
  model.freeze();
  ASSERT_TRUE(model.has_disparity());
  EXPECT_FLOAT_EQ(model.disparity_mean().at<float>(0, 0), 25.0f);
  EXPECT_TRUE(std::isnan(model.disparity_mean().at<float>(0, 1)));
  EXPECT_FLOAT_EQ(model.disparity_mean().at<float>(0, 2), 10.0f);
  EXPECT_FLOAT_EQ(model.disparity_mean().at<float>(2, 3), 50.0f);
}

TEST(BackgroundModel, LogLikelihoodIsEquations12And13) {
  sm::test::SyntheticScene scene({20, 16}, 5);
  BackgroundModel::Params p;
  p.disparity_sigma = 0.7;
  const cv::Mat disparity(scene.size, CV_32F, cv::Scalar(30));
  const BackgroundModel model = sm::test::learn(scene, 8, p, disparity);
  for (const cv::Point at : {cv::Point(0, 0), cv::Point(7, 9), cv::Point(19, 15)}) {
    const cv::Vec3f m = model.mean().at<cv::Vec3f>(at);
    const cv::Vec<float, 6> c = model.covariance().at<cv::Vec<float, 6>>(at);
    cv::Matx33d S(c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5]);
    const cv::Vec3d I(m[0] + 3.0, m[1] - 2.0, m[2] + 1.0);
    const cv::Vec3d d = I - cv::Vec3d(m[0], m[1], m[2]);
    const double colour = -1.5 * std::log(2 * CV_PI) - 0.5 * std::log(cv::determinant(S)) - 0.5 * (d.t() * S.inv() * d)(0);
    const double disp = -0.5 * std::log(2 * CV_PI * 0.49) - (32.0 - 30.0) * (32.0 - 30.0) / (2 * 0.49);
    EXPECT_NEAR(model.log_likelihood(at.x, at.y, I), colour, 1e-9);
    EXPECT_NEAR(model.log_likelihood(at.x, at.y, I, 32.0), colour + disp, 1e-9);
    EXPECT_NEAR(model.log_likelihood(at.x, at.y, I, std::nan("")), colour, 1e-9);  // no disparity at the pixel
    EXPECT_NEAR(model.log_likelihood(at.x, at.y, I, -1.0), colour, 1e-9);
  }
}

TEST(BackgroundModel, SaveLoadRoundTripIsExact) {
  sm::test::SyntheticScene scene({33, 21}, 11);
  cv::Mat disparity(scene.size, CV_32F);
  cv::RNG(4).fill(disparity, cv::RNG::UNIFORM, 1.0, 60.0);
  disparity(cv::Rect(0, 0, 5, 5)).setTo(std::numeric_limits<float>::quiet_NaN());  // no model there
  BackgroundModel::Params p;
  p.smoothing_sigma = 1.3;
  p.variance_floor = 3.0;
  p.covariance = sm::CovarianceMode::diagonal;
  p.disparity_sigma = 0.4;
  const BackgroundModel model = sm::test::learn(scene, 5, p, disparity);
  for (const char* ext : {".yml", ".json", ".xml", ".yml.gz"}) {
    const std::string path = temp_path(std::string("round") + ext);
    model.save(path);
    const BackgroundModel back = BackgroundModel::load(path);
    SCOPED_TRACE(ext);
    EXPECT_TRUE(back.frozen());
    EXPECT_EQ(back.size(), model.size());
    EXPECT_EQ(back.frames(), model.frames());
    EXPECT_TRUE(back.has_disparity());
    EXPECT_TRUE(same_bits(back.mean(), model.mean()));
    EXPECT_TRUE(same_bits(back.covariance(), model.covariance()));
    EXPECT_TRUE(same_bits(back.disparity_mean(), model.disparity_mean()));
    EXPECT_EQ(back.params().smoothing_sigma, p.smoothing_sigma);
    EXPECT_EQ(back.params().covariance, p.covariance);
    EXPECT_EQ(back.params().disparity_sigma, p.disparity_sigma);
    // The loaded model segments bit for bit as the saved one.
    sm::SnapshotSegmenter a(model, sm::test::skin_model()), b(back, sm::test::skin_model());
    const cv::Mat frame = scene.noisy(scene.background, 2.0, 77);
    (void)a.segment(frame, disparity);
    (void)b.segment(frame, disparity);
    EXPECT_TRUE(same_bits(a.background_ratio(), b.background_ratio()));
    EXPECT_TRUE(same_bits(a.result().probability, b.result().probability));
    std::remove(path.c_str());
  }
}

TEST(BackgroundModel, CorruptFilesAreRejected) {
  sm::test::SyntheticScene scene({6, 4}, 2);
  const BackgroundModel model = sm::test::learn(scene, 3);
  const std::string good = temp_path("good.yml");
  model.save(good);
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
  SM_EXPECT_INVALID((void)BackgroundModel::load(temp_path("missing.yml")), "BackgroundModel::load", "path");
  expect_rejected("garbage.yml", "\x01\x02 not yaml {{{ [", "path");
  expect_rejected("empty.yml", "", "path");
  expect_rejected("format.yml", replaced("sensorimotor.BackgroundModel", "sensorimotor.Other"), "format");
  expect_rejected("version.yml", replaced("version: 1", "version: 2"), "version");
  expect_rejected("width.yml", replaced("width: 6", "width: 7"), "mean");
  expect_rejected("huge.yml", replaced("width: 6", "width: 100000000"), "width * height");
  expect_rejected("negative.yml", replaced("height: 4", "height: -4"), "height");
  expect_rejected("frames.yml", replaced("frames: 3", "frames: 1"), "frames");
  expect_rejected("dt.yml", replaced("dt: \"3f\"", "dt: \"3d\""), "mean");
  expect_rejected("mode.yml", replaced("covariance_mode: full", "covariance_mode: spherical"), "covariance_mode");
  expect_rejected("sigma.yml", replaced("smoothing_sigma: 1.", "smoothing_sigma: 100."), "params");
  expect_rejected("flag.yml", replaced("has_disparity: 0", "has_disparity: 3"), "has_disparity");
  expect_rejected("nodisp.yml", replaced("has_disparity: 0", "has_disparity: 1"), "disparity_mean");
  // A covariance that is not positive definite, a non-finite mean, a short data sequence.
  {
    std::string t = text;
    const std::size_t cov = t.find("covariance: !!opencv-matrix");
    const std::size_t data = t.find("data: [", cov);
    ASSERT_NE(data, std::string::npos);
    t.replace(data, 7, "data: [ -5., ");
    const std::size_t end = t.find(']', data);
    const std::size_t last = t.rfind(',', end);
    t.erase(last, end - last);  // keeps the element count
    expect_rejected("cov.yml", t, "covariance");
  }
  {
    std::string t = text;
    const std::size_t mean = t.find("mean: !!opencv-matrix");
    const std::size_t data = t.find("data: [", mean);
    t.replace(data, 7, "data: [ .Nan, ");
    const std::size_t end = t.find(']', data);
    const std::size_t last = t.rfind(',', end);
    t.erase(last, end - last);
    expect_rejected("nan.yml", t, "mean");
  }
  {
    std::string t = text;
    const std::size_t mean = t.find("mean: !!opencv-matrix");
    const std::size_t data = t.find("data: [", mean);
    t.replace(data, 7, "data: [ 1., 2., ");
    expect_rejected("count.yml", t, "mean.data");
  }
  expect_rejected("truncated.yml", text.substr(0, text.size() / 2), "");
  std::remove(good.c_str());
}

TEST(BackgroundModel, BadInput) {
  using P = BackgroundModel::Params;
  const auto bad = [](auto edit) {
    P p;
    edit(p);
    return p;
  };
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.smoothing_sigma = -1; })), "BackgroundModel::Params::validate", "smoothing_sigma");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.smoothing_sigma = 9; })), "BackgroundModel::Params::validate", "smoothing_sigma");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.variance_floor = 0; })), "BackgroundModel::Params::validate", "variance_floor");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.disparity_sigma = std::nan(""); })), "BackgroundModel::Params::validate",
                    "disparity_sigma");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.disparity_range = 0; })), "BackgroundModel::Params::validate", "disparity_range");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.min_disparity_fraction = 0; })), "BackgroundModel::Params::validate",
                    "min_disparity_fraction");
  SM_EXPECT_INVALID(BackgroundModel(bad([](P& p) { p.covariance = static_cast<sm::CovarianceMode>(7); })),
                    "BackgroundModel::Params::validate", "covariance");

  BackgroundModel model;
  const cv::Mat frame(8, 6, CV_8UC3, cv::Scalar::all(50));
  SM_EXPECT_INVALID(model.add(cv::Mat()), "BackgroundModel::add", "frame");
  SM_EXPECT_INVALID(model.add(cv::Mat(8, 6, CV_8UC1)), "BackgroundModel::add", "frame", "CV_8UC3");
  SM_EXPECT_INVALID(model.add(frame, cv::Mat(8, 6, CV_64F)), "BackgroundModel::add", "disparity", "CV_32FC1");
  SM_EXPECT_INVALID(model.add(frame, cv::Mat(7, 6, CV_32F)), "BackgroundModel::add", "disparity", "6x8", "got 6x7");
  SM_EXPECT_INVALID(model.add(cv::Mat(1, 1 << 23, CV_8UC3)), "BackgroundModel::add", "frame", "pixels");
  SM_EXPECT_INVALID(model.freeze(), "BackgroundModel::freeze", "frames", "got 0");
  model.add(frame);
  SM_EXPECT_INVALID(model.freeze(), "BackgroundModel::freeze", "frames", "got 1");
  SM_EXPECT_INVALID(model.add(cv::Mat(8, 7, CV_8UC3)), "BackgroundModel::add", "frame", "6x8");
  SM_EXPECT_INVALID(model.add(frame, cv::Mat(8, 6, CV_32F, cv::Scalar(1))), "BackgroundModel::add", "disparity", "must be empty");
  SM_EXPECT_INVALID(model.save(temp_path("unfrozen.yml")), "BackgroundModel::save", "model", "unfrozen");
  SM_EXPECT_INVALID((void)model.log_likelihood(0, 0, cv::Vec3d(1, 2, 3)), "BackgroundModel::log_likelihood", "model");
  model.add(frame);
  model.freeze();
  SM_EXPECT_INVALID(model.add(frame), "BackgroundModel::add", "model", "frozen");
  SM_EXPECT_INVALID(model.freeze(), "BackgroundModel::freeze", "model");
  SM_EXPECT_INVALID((void)model.log_likelihood(6, 0, cv::Vec3d(1, 2, 3)), "BackgroundModel::log_likelihood", "(x, y)");
  SM_EXPECT_INVALID((void)model.log_likelihood(0, 0, cv::Vec3d(1, std::nan(""), 3)), "BackgroundModel::log_likelihood", "bgr");
  SM_EXPECT_INVALID(model.save("/nonexistent-dir/x.yml"), "BackgroundModel::save", "path");
  model.reset();
  EXPECT_FALSE(model.frozen());
  EXPECT_EQ(model.frames(), 0U);
  model.add(cv::Mat(3, 3, CV_8UC3), cv::Mat(3, 3, CV_32F, cv::Scalar(2)));  // a new size, with disparity
  EXPECT_TRUE(model.has_disparity());
}

TEST(BackgroundModel, CopiesAreDeep) {
  const std::vector<cv::Mat> frames = random_frames({10, 8}, 4, 3);
  BackgroundModel a;
  a.add(frames[0]);
  a.add(frames[1]);
  BackgroundModel b = a;  // mid-learning copy
  b.add(frames[2]);
  b.add(frames[3]);
  a.freeze();
  b.freeze();
  EXPECT_EQ(a.frames(), 2U);
  EXPECT_EQ(b.frames(), 4U);
  EXPECT_GT(cv::norm(a.mean(), b.mean(), cv::NORM_INF), 0.0);
  BackgroundModel c = a;
  EXPECT_NE(c.mean().data, a.mean().data);
  EXPECT_TRUE(same_bits(c.mean(), a.mean()));
}
