// Fuzz target: the loaders of the segmentation module on fuzzed YAML file bytes. Built twice:
// SENSORIMOTOR_FUZZ_LOADER=1 for BackgroundModel::load, 2 for ColorGmm::load, each with its
// own corpus of files written by save() (tests/fuzz/corpus/segmentation_load_<which>/).
//
// Contract: InvalidArgument naming the loader, or a model that satisfies what its class
// documents — a background model that is frozen, of at most max_pixels pixels, with finite
// means within ±1e4, symmetric positive definite covariances and disparity means NaN or in
// (0, 1e6]; a colour mixture of 1 to max_components components with weights summing to 1 —
// and that model saves and loads back bit for bit.

#include "fuzz_support.hpp"

#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include <unistd.h>

#ifndef SENSORIMOTOR_FUZZ_LOADER
#error "define SENSORIMOTOR_FUZZ_LOADER (1: BackgroundModel, 2: ColorGmm)"
#endif

namespace fz = sensorimotor::fuzz;
using sensorimotor::BackgroundModel;
using sensorimotor::ColorGmm;

namespace {

std::string scratch(const char* tag) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_" + std::to_string(getpid()) + "_" +
         tag + ".yml";
}

#if SENSORIMOTOR_FUZZ_LOADER == 1
bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
  }
  return true;
}

void check(const BackgroundModel& m) {
  fz::require(m.frozen() && m.frames() >= 2, "a loaded background model is frozen, from >= 2 frames");
  const cv::Size s = m.size();
  fz::require(s.width >= 1 && s.height >= 1 && static_cast<long long>(s.area()) <= BackgroundModel::max_pixels,
              "a loaded model has 1 to max_pixels pixels");
  fz::require(m.mean().type() == CV_32FC3 && m.mean().size() == s && m.covariance().type() == CV_32FC(6) &&
                  m.covariance().size() == s,
              "a loaded model's mean and covariance are of its size");
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const float* mu = m.mean().ptr<float>(y) + 3 * x;
      const float* c = m.covariance().ptr<float>(y) + 6 * x;
      for (int k = 0; k < 3; ++k) fz::require(std::isfinite(mu[k]) && std::abs(mu[k]) <= 1e4f, "a loaded mean is finite, within ±1e4");
      Eigen::Matrix3d S;
      S << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
      fz::require(fz::all_finite(S), "a loaded covariance is finite");
      const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues()[0];
      fz::require(lo > 0.0, "a loaded covariance is positive definite", fz::text(lo));
      // The model must also answer: a log-likelihood that is a number.
      const double ll = m.log_likelihood(x, y, cv::Vec3d(mu[0], mu[1], mu[2]));
      fz::require(std::isfinite(ll), "the log-likelihood at a loaded mean is finite");
    }
  }
  if (m.has_disparity()) {
    fz::require(m.disparity_mean().type() == CV_32FC1 && m.disparity_mean().size() == s, "a loaded D̄ is CV_32F of the size");
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const float d = m.disparity_mean().at<float>(y, x);
        fz::require(std::isnan(d) || (d > 0.0f && d <= 1e6f), "a loaded D̄_u is NaN or in (0, 1e6]");
      }
    }
  }
  const std::string path = scratch("background_round_trip");
  fz::require(fz::attempt([&] { m.save(path); }), "a loaded model can be saved");
  std::optional<BackgroundModel> again;
  fz::require(fz::attempt([&] { again.emplace(BackgroundModel::load(path)); }), "a saved model loads");
  std::remove(path.c_str());
  fz::require(again->size() == s && again->frames() == m.frames() && same_bits(again->mean(), m.mean()) &&
                  same_bits(again->covariance(), m.covariance()) && same_bits(again->disparity_mean(), m.disparity_mean()),
              "save() then load() gives the same model");
}

#else
void check(const ColorGmm& m) {
  fz::require(m.size() >= 1 && m.size() <= ColorGmm::max_components, "a loaded mixture has 1 to max_components components");
  double total = 0.0;
  for (const ColorGmm::Component& c : m.components()) {
    fz::require(c.weight > 0.0 && c.weight <= 1.0, "a loaded weight is in (0, 1]");
    total += c.weight;
    fz::require(fz::all_finite(c.mean) && fz::all_finite(c.covariance), "a loaded component is finite");
    const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.covariance, Eigen::EigenvaluesOnly).eigenvalues()[0];
    fz::require(lo > 0.0, "a loaded covariance is positive definite");
    fz::require(std::isfinite(m.log_likelihood(c.mean)), "the log-likelihood at a loaded mean is finite");
  }
  fz::require(std::abs(total - 1.0) <= 1e-6, "loaded weights sum to 1");
  const std::string path = scratch("gmm_round_trip");
  fz::require(fz::attempt([&] { m.save(path); }), "a loaded mixture can be saved");
  std::optional<ColorGmm> again;
  fz::require(fz::attempt([&] { again.emplace(ColorGmm::load(path)); }), "a saved mixture loads");
  std::remove(path.c_str());
  fz::require(again->size() == m.size(), "save() then load() keeps the components");
  for (int k = 0; k < m.size(); ++k) {
    const auto &a = m.components()[static_cast<std::size_t>(k)], &b = again->components()[static_cast<std::size_t>(k)];
    fz::require(a.weight == b.weight && a.mean == b.mean && a.covariance == b.covariance, "save() then load() keeps every double");
  }
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string input = scratch("input");
  {
    std::FILE* f = std::fopen(input.c_str(), "wb");
    fz::require(f != nullptr, "the fuzzer's scratch file can be written");
    if (size > 0) fz::require(std::fwrite(data, 1, size, f) == size, "the fuzzer's scratch file can be written");
    std::fclose(f);
  }
#if SENSORIMOTOR_FUZZ_LOADER == 1
  std::optional<BackgroundModel> model;
  if (fz::attempt([&] { model.emplace(BackgroundModel::load(input)); }, {"BackgroundModel::load"})) check(*model);
#else
  std::optional<ColorGmm> model;
  if (fz::attempt([&] { model.emplace(ColorGmm::load(input)); }, {"ColorGmm::load"})) check(*model);
#endif
  return 0;
}
