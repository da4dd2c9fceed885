// Fuzz target: sensorimotor::BackgroundModel (segmentation/background_model.hpp): add(),
// freeze(), log_likelihood(), save() and load().
//
// Fuzzed Params (including absurd ones), then a few frames of a small size — usually the
// first frame's CV_8UC3 size, sometimes another size or type, a view into a larger matrix —
// each with or without a CV_32F disparity image holding NaN, ±Inf, zeros and negative values,
// then freeze() and queries. Contract: InvalidArgument exactly when a documented rule is broken
// (the model below tracks the first frame's size and disparity choice and the frame count);
// otherwise a frozen model whose Ī_u lies in [0, 255], whose Σ_u is symmetric with every
// eigenvalue at least the variance floor (diagonal mode: no off-diagonal), whose D̄_u is NaN
// or a mean of valid disparities (> 0, finite), whose log-likelihood is finite, and which
// save() and load() reproduce bit for bit.

#include "fuzz_support.hpp"

#include <sensorimotor/segmentation/background_model.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include <unistd.h>

namespace fz = sensorimotor::fuzz;
using sensorimotor::BackgroundModel;
using sensorimotor::CovarianceMode;

namespace {

bool params_valid(const BackgroundModel::Params& p) {
  const auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  return in(p.smoothing_sigma, 0.0, 8.0) && in(p.variance_floor, 1e-3, 1e4) && in(p.disparity_sigma, 1e-3, 1e3) &&
         p.disparity_range > 0.0 && p.disparity_range <= 1e6 && p.min_disparity_fraction > 0.0 &&
         p.min_disparity_fraction <= 1.0 &&
         (p.covariance == CovarianceMode::full || p.covariance == CovarianceMode::diagonal);
}

cv::Mat disparity_image(fz::Input& in, cv::Size size) {
  cv::Mat d(size, in.chance(16) ? in.image_type(CV_32FC1) : CV_32FC1);
  if (d.type() != CV_32FC1) {
    in.fill(d);
    return d;
  }
  const double base = in.uniform(0.5, 60.0);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      d.at<float>(y, x) = in.chance(40) ? in.number_f(-10.0f, 100.0f) : static_cast<float>(base + 0.1 * ((x + y) % 5));
    }
  }
  return d;
}

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  if (a.empty()) return true;
  const std::size_t row = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
  }
  return true;
}

std::string scratch_path() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_" + std::to_string(getpid()) +
         "_background.yml";
}

void check_model(const BackgroundModel& m) {
  const BackgroundModel::Params& p = m.params();
  const cv::Size size = m.size();
  fz::require(m.frozen(), "freeze() leaves the model frozen");
  fz::require(m.mean().type() == CV_32FC3 && m.mean().size() == size, "mean() is CV_32FC3 of the model's size");
  fz::require(m.covariance().type() == CV_32FC(6) && m.covariance().size() == size,
              "covariance() is CV_32FC(6) of the model's size");
  for (int y = 0; y < size.height; ++y) {
    const float* mu = m.mean().ptr<float>(y);
    const float* c = m.covariance().ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      for (int k = 0; k < 3; ++k) fz::require(mu[3 * x + k] >= -1e-3f && mu[3 * x + k] <= 255.001f, "mean in [0, 255]");
      const float* s = c + 6 * x;
      Eigen::Matrix3d S;
      S << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
      fz::require(fz::all_finite(S), "covariance finite");
      if (p.covariance == CovarianceMode::diagonal) {
        fz::require(s[1] == 0.0f && s[2] == 0.0f && s[4] == 0.0f, "diagonal mode has no off-diagonal covariance");
      }
      const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues()[0];
      fz::require(lo >= p.variance_floor * (1.0 - 1e-3) - 1e-6 * S.cwiseAbs().maxCoeff(), "the smallest eigenvalue of Σ_u is at least the floor",
                  fz::text(lo) + " < " + fz::text(p.variance_floor));
    }
  }
  if (m.has_disparity()) {
    fz::require(m.disparity_mean().type() == CV_32FC1 && m.disparity_mean().size() == size,
                "disparity_mean() is CV_32F of the model's size");
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const float d = m.disparity_mean().at<float>(y, x);
        fz::require(std::isnan(d) || (std::isfinite(d) && d > 0.0f), "D̄_u is NaN or a positive finite mean");
      }
    }
  } else {
    fz::require(m.disparity_mean().empty(), "no disparity model without disparity frames");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  BackgroundModel::Params p;
  if (in.chance(128)) {
    p.smoothing_sigma = in.number(0.0, 3.0);
    p.covariance = in.chance(8) ? static_cast<CovarianceMode>(in.integer(-2, 5)) : (in.boolean() ? CovarianceMode::full : CovarianceMode::diagonal);
    p.variance_floor = in.number(1e-3, 50.0);
    p.disparity_sigma = in.number(1e-3, 5.0);
    p.disparity_range = in.number(1.0, 300.0);
    p.min_disparity_fraction = in.number(0.0, 1.0);
  }
  std::optional<BackgroundModel> model;
  const bool valid = fz::attempt([&] { model.emplace(p); }, {"BackgroundModel"});
  fz::require(valid == params_valid(p), "BackgroundModel(params) throws exactly for invalid params");
  if (!valid) return 0;

  const cv::Size first(in.integer(1, 24), in.integer(1, 18));
  const int frames = in.integer(0, 5);
  const bool with_disparity = in.boolean();
  std::size_t added = 0;
  for (int k = 0; k < frames; ++k) {
    cv::Size s = first;
    if (in.chance(16)) s = cv::Size(in.integer(0, 26), in.integer(0, 20));
    const int type = in.image_type(CV_8UC3);
    const cv::Mat frame = in.image(type, s);
    const bool give = in.chance(16) ? !with_disparity : with_disparity;
    const cv::Mat disparity = give ? disparity_image(in, in.chance(16) ? cv::Size(in.integer(0, 26), in.integer(0, 20)) : s)
                                   : cv::Mat();
    const bool ok = fz::attempt([&] { model->add(frame, disparity); }, {"BackgroundModel::add"});
    const cv::Size fixed = added == 0 ? s : model->size();
    const bool expected = !frame.empty() && frame.type() == CV_8UC3 && s == fixed &&
                          (added == 0 || !disparity.empty() == model->has_disparity()) &&
                          (disparity.empty() || (disparity.type() == CV_32FC1 && disparity.size() == s));
    fz::require(ok == expected, "add() throws exactly for a wrong frame or disparity",
                "frame " + std::to_string(s.width) + "x" + std::to_string(s.height) + " type " + std::to_string(type));
    if (ok) ++added;
    fz::require(model->frames() == added, "frames() counts the frames added");
  }
  const bool frozen = fz::attempt([&] { model->freeze(); }, {"BackgroundModel::freeze"});
  fz::require(frozen == (added >= 2), "freeze() succeeds exactly with >= 2 frames");
  if (!frozen) {
    fz::require(!fz::attempt([&] { model->save(scratch_path()); }, {"BackgroundModel::save"}),
                "save() of an unfrozen model throws");
    return 0;
  }
  check_model(*model);
  fz::require(!fz::attempt([&] { model->add(cv::Mat(model->size(), CV_8UC3, cv::Scalar::all(0))); }, {"BackgroundModel::add"}),
              "add() to a frozen model throws");

  const int x = in.integer(-2, model->size().width + 1), y = in.integer(-2, model->size().height + 1);
  const cv::Vec3d bgr(in.number(0, 255), in.number(0, 255), in.number(0, 255));
  const double d = in.number(-1, 100);
  double ll = 0.0;
  const bool inside = x >= 0 && y >= 0 && x < model->size().width && y < model->size().height;
  const bool ok = fz::attempt([&] { ll = model->log_likelihood(x, y, bgr, d); }, {"BackgroundModel::log_likelihood"});
  const auto grey = [](double v) { return std::abs(v) <= BackgroundModel::max_colour; };
  fz::require(ok == (inside && grey(bgr[0]) && grey(bgr[1]) && grey(bgr[2])),
              "log_likelihood throws exactly outside the model or for a colour not finite within ±1e4");
  if (ok) fz::require(!std::isnan(ll) && ll < 1e6, "log_likelihood is a number, not +Inf");

  const std::string path = scratch_path();
  fz::require(fz::attempt([&] { model->save(path); }), "a frozen model can be saved");
  std::optional<BackgroundModel> again;
  fz::require(fz::attempt([&] { again.emplace(BackgroundModel::load(path)); }), "a saved model loads");
  std::remove(path.c_str());
  fz::require(again->frozen() && again->size() == model->size() && again->frames() == model->frames() &&
                  again->has_disparity() == model->has_disparity(),
              "load() restores size, frame count and disparity");
  fz::require(same_bits(again->mean(), model->mean()) && same_bits(again->covariance(), model->covariance()) &&
                  same_bits(again->disparity_mean(), model->disparity_mean()),
              "save() then load() reproduces the model bit for bit");
  return 0;
}
