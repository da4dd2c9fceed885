// Fuzz target: sensorimotor::ColorGmm (segmentation/color_gmm.hpp): fit(), log_likelihood()
// per colour and per image, save() and load().
//
// Fuzzed Params (components, iterations, tolerance, floor, subset size, seed; iterations kept
// at most 40 when valid so that a run stays fast), a small image (CV_8UC3 or CV_32FC3 holding
// NaN, Inf and huge values, sometimes another type) and a mask (sometimes of another size or
// type, selecting few pixels). Contract: InvalidArgument exactly for invalid params, a wrong
// image or mask, a non-finite or out-of-range float colour, or fewer selected pixels than
// components; otherwise K components with weights in (0, 1] summing to 1, finite means,
// symmetric covariances whose eigenvalues are at least the floor, a report with at most
// max_samples samples and at most max_iterations iterations, a per-image log-likelihood equal
// to the per-colour one, and a save()/load() round trip that keeps every double.

#include "fuzz_support.hpp"

#include <sensorimotor/segmentation/color_gmm.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <unistd.h>

namespace fz = sensorimotor::fuzz;
using sensorimotor::ColorGmm;

namespace {

bool params_valid(const ColorGmm::Params& p) {
  return p.components >= 1 && p.components <= ColorGmm::max_components && p.max_iterations >= 1 &&
         p.max_iterations <= 10000 && p.tolerance >= 0.0 && p.tolerance <= 1.0 && p.variance_floor >= 1e-3 &&
         p.variance_floor <= 1e4 && p.max_samples >= 1 && p.max_samples <= 10000000;
}

std::string scratch_path() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sensorimotor_fuzz_" + std::to_string(getpid()) +
         "_gmm.yml";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  ColorGmm::Params p;
  p.components = in.count_int(1, 5);
  p.max_iterations = in.count_int(1, 40);
  p.tolerance = in.number(0.0, 1e-3);
  p.variance_floor = in.number(1e-3, 30.0);
  p.max_samples = in.chance(200) ? in.count_size(1, 400) : p.max_samples;
  p.seed = in.bits(2);
  const bool valid_params = params_valid(p);
  if (valid_params) p.max_iterations = std::min(p.max_iterations, 40);

  const cv::Size s(in.integer(0, 20), in.integer(0, 16));
  const int type = in.chance(128) ? CV_32FC3 : in.image_type(CV_8UC3);
  cv::Mat image = in.image(type, s);
  bool colours_ok = true;
  if (type == CV_32FC3 && !image.empty()) {
    // Grey-level floats, a few of them special.
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        cv::Vec3f& c = image.at<cv::Vec3f>(y, x);
        for (int k = 0; k < 3; ++k) {
          if (!std::isfinite(c[k]) || std::abs(c[k]) > 1e4f) c[k] = static_cast<float>(in.uniform(0, 255));
          if (in.chance(2)) c[k] = in.number_f(0.0f, 255.0f);
        }
      }
    }
  }
  cv::Mat mask;
  if (in.boolean()) {
    const cv::Size ms = in.chance(16) ? cv::Size(in.integer(0, 20), in.integer(0, 16)) : s;
    mask = cv::Mat(ms, in.image_type(CV_8UC1), cv::Scalar::all(0));
    const int keep = in.integer(0, 255);
    if (mask.type() == CV_8UC1) {
      for (int y = 0; y < mask.rows; ++y) {
        for (int x = 0; x < mask.cols; ++x) mask.at<std::uint8_t>(y, x) = in.byte() < keep ? 255 : 0;
      }
    }
  }
  // The samples fit() must take, counted here.
  const bool image_ok = !image.empty() && (image.type() == CV_8UC3 || image.type() == CV_32FC3);
  const bool mask_ok = mask.empty() || (mask.type() == CV_8UC1 && mask.size() == image.size());
  std::size_t selected = 0;
  if (image_ok && mask_ok) {
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        if (!mask.empty() && mask.at<std::uint8_t>(y, x) == 0) continue;
        ++selected;
        if (image.type() == CV_32FC3) {
          const cv::Vec3f& c = image.at<cv::Vec3f>(y, x);
          for (int k = 0; k < 3; ++k) colours_ok = colours_ok && std::isfinite(c[k]) && std::abs(c[k]) <= 1e4f;
        }
      }
    }
  }

  std::optional<ColorGmm> model;
  const bool ok = fz::attempt([&] { model.emplace(ColorGmm::fit(image, mask, p)); }, {"ColorGmm"});
  const bool expected = valid_params && image_ok && mask_ok && colours_ok && selected >= static_cast<std::size_t>(p.components);
  fz::require(ok == expected, "fit() throws exactly for invalid params, images, masks, colours or too few pixels",
              "selected " + std::to_string(selected));
  if (!ok) return 0;

  const ColorGmm& m = *model;
  fz::require(m.size() == p.components, "fit() returns `components` components");
  double total = 0.0;
  for (const ColorGmm::Component& c : m.components()) {
    fz::require(c.weight > 0.0 && c.weight <= 1.0, "a weight is in (0, 1]");
    total += c.weight;
    fz::require(fz::all_finite(c.mean) && fz::all_finite(c.covariance), "components are finite");
    fz::require((c.covariance - c.covariance.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + c.covariance.cwiseAbs().maxCoeff()),
                "a covariance is symmetric");
    const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.covariance, Eigen::EigenvaluesOnly).eigenvalues()[0];
    fz::require(lo >= p.variance_floor * (1.0 - 1e-6) - 1e-9 * c.covariance.cwiseAbs().maxCoeff(),
                "every eigenvalue of Σ_k is at least the floor", fz::text(lo));
  }
  fz::require(std::abs(total - 1.0) <= 1e-6, "the weights sum to 1");
  const ColorGmm::FitReport& r = m.fit_report();
  fz::require(r.samples >= static_cast<std::size_t>(p.components) && r.samples <= std::min(selected, std::max(p.max_samples, static_cast<std::size_t>(p.components))),
              "the report counts at most max(max_samples, components) of the selected samples");
  fz::require(r.iterations >= 0 && r.iterations <= p.max_iterations, "at most max_iterations EM iterations");
  fz::require(std::isfinite(r.mean_log_likelihood), "the mean log-likelihood is finite");

  // Per image = per colour (the image pass is float: 1e-3 relative).
  bool image_finite = true;
  if (image.type() == CV_32FC3) {
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const cv::Vec3f& v = image.at<cv::Vec3f>(y, x);
        image_finite = image_finite && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
      }
    }
  }
  cv::Mat ll;
  fz::require(fz::attempt([&] { m.log_likelihood(image, ll); }, {"ColorGmm::log_likelihood"}) == image_finite,
              "log_likelihood(image) throws exactly for a non-finite colour");
  if (!image_finite) return 0;
  fz::require(ll.type() == CV_32FC1 && ll.size() == image.size(), "log_likelihood(image) is CV_32F of the image's size");
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      Eigen::Vector3d c;
      if (image.type() == CV_8UC3) {
        const cv::Vec3b& v = image.at<cv::Vec3b>(y, x);
        c = Eigen::Vector3d(v[0], v[1], v[2]);
      } else {
        const cv::Vec3f& v = image.at<cv::Vec3f>(y, x);
        c = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      if (!c.allFinite()) continue;
      const double direct = m.log_likelihood(c);
      fz::require(!std::isnan(direct) && direct < 1e6, "log p(I | Θ_h) is a number below +Inf");
      if (std::isfinite(direct) && direct > -1e4) {
        fz::require(fz::near(ll.at<float>(y, x), direct, 1e-3), "log_likelihood(image) equals the per-colour value",
                    fz::text(ll.at<float>(y, x)) + " vs " + fz::text(direct));
      }
    }
  }

  const std::string path = scratch_path();
  fz::require(fz::attempt([&] { m.save(path); }), "a fitted model can be saved");
  std::optional<ColorGmm> again;
  fz::require(fz::attempt([&] { again.emplace(ColorGmm::load(path)); }), "a saved model loads");
  std::remove(path.c_str());
  fz::require(again->size() == m.size(), "load() keeps the component count");
  for (int k = 0; k < m.size(); ++k) {
    const ColorGmm::Component &a = m.components()[static_cast<std::size_t>(k)], &b = again->components()[static_cast<std::size_t>(k)];
    fz::require(a.weight == b.weight && a.mean == b.mean && a.covariance == b.covariance, "save() then load() keeps every double");
  }
  return 0;
}
