#include <sensorimotor/segmentation/color_gmm.hpp>

#include "storage.hpp"

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

namespace sensorimotor {
namespace {

constexpr const char* kFormat = "sensorimotor.ColorGmm";
constexpr const char* kLoad = "ColorGmm::load";
constexpr double kLog2Pi = 1.8378770664093453;

// Uniform integer in [0, n), n >= 1, without modulo bias (same draws on every standard library).
std::size_t uniform_index(std::mt19937_64& rng, std::size_t n) {
  const std::uint64_t range = static_cast<std::uint64_t>(n);
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % range;
  std::uint64_t v = rng();
  while (v >= limit) v = rng();
  return static_cast<std::size_t>(v % range);
}

// Uniform double in [0, 1) from the top 53 bits.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); }

// The iterative solver, not computeDirect(): the closed form loses the small eigenvalues of an
// ill-conditioned Σ (a floored 1e-3 under a variance of 3.6e5 came back as -2.5e-4).
Eigen::Matrix3d floored(const Eigen::Matrix3d& S, double floor) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (S + S.transpose()));
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(floor).asDiagonal() * eigen.eigenvectors().transpose();
}

void check_component(const ColorGmm::Component& c, const char* fn, const std::string& name) {
  if (!(c.weight > 0.0 && c.weight <= 1.0)) check::fail(fn, name + ".weight", "must be in (0, 1]", check::to_text(c.weight));
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(c.mean[i]) <= 1e4)) check::fail(fn, name + ".mean", "must be finite and within ±1e4", check::to_text(c.mean[i]));
  }
  const Eigen::Matrix3d& S = c.covariance;
  if (!S.allFinite()) check::fail(fn, name + ".covariance", "must be finite", "a non-finite entry");
  const double scale = S.cwiseAbs().maxCoeff();
  if (!((S - S.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) {
    check::fail(fn, name + ".covariance", "must be symmetric", "an asymmetric matrix");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S, Eigen::EigenvaluesOnly);
  const double lo = eigen.eigenvalues().minCoeff(), hi = eigen.eigenvalues().maxCoeff();
  if (!(lo >= 1e-6 && hi <= 1e8)) {
    check::fail(fn, name + ".covariance", "must have eigenvalues in [1e-6, 1e8]", "[" + check::to_text(lo) + ", " + check::to_text(hi) + "]");
  }
}

}  // namespace

void ColorGmm::Params::validate() const {
  constexpr const char* fn = "ColorGmm::Params::validate";
  check::in_range(components, 1, max_components, fn, "components");
  check::in_range(max_iterations, 1, 10000, fn, "max_iterations");
  check::in_range(tolerance, 0.0, 1.0, fn, "tolerance");
  check::in_range(variance_floor, 1e-3, 1e4, fn, "variance_floor");
  if (max_samples < 1 || max_samples > 10000000) {
    check::fail(fn, "max_samples", "must be in [1, 10000000]", std::to_string(max_samples));
  }
}

ColorGmm::ColorGmm(std::vector<Component> components) : components_(std::move(components)) {
  constexpr const char* fn = "ColorGmm";
  const int k = static_cast<int>(std::min<std::size_t>(components_.size(), 1000000));
  if (components_.empty() || k > max_components) {
    check::fail(fn, "components", "must hold 1 to " + std::to_string(max_components) + " components", std::to_string(components_.size()));
  }
  double total = 0.0;
  for (std::size_t i = 0; i < components_.size(); ++i) {
    check_component(components_[i], fn, "components[" + std::to_string(i) + "]");
    total += components_[i].weight;
  }
  if (!(std::abs(total - 1.0) <= 1e-6)) check::fail(fn, "components", "must have weights summing to 1", check::to_text(total));
  precompute();
}

void ColorGmm::precompute() {
  inverse_factor_.resize(components_.size());
  log_scale_.resize(components_.size());
  for (std::size_t k = 0; k < components_.size(); ++k) {
    const Eigen::Matrix3d L = components_[k].covariance.llt().matrixL();
    inverse_factor_[k] = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
    // log ω_k − 1.5 log 2π − ½ log det Σ_k, ½ log det Σ_k = Σ log L_ii.
    log_scale_[k] = std::log(components_[k].weight) - 1.5 * kLog2Pi - std::log(L(0, 0)) - std::log(L(1, 1)) - std::log(L(2, 2));
  }
}

double ColorGmm::log_likelihood(const Eigen::Vector3d& bgr) const {
  constexpr const char* fn = "ColorGmm::log_likelihood";
  if (empty()) check::fail(fn, "model", "must have components (fit or load one)", "an empty model");
  check::finite(bgr, fn, "bgr");
  // eq. (14) by log-sum-exp.
  double terms[max_components];
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < components_.size(); ++k) {
    const Eigen::Vector3d z = inverse_factor_[k] * (bgr - components_[k].mean);
    terms[k] = log_scale_[k] - 0.5 * z.squaredNorm();
    best = std::max(best, terms[k]);
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < components_.size(); ++k) sum += std::exp(terms[k] - best);
  return best + std::log(sum);
}

void ColorGmm::log_likelihood(const cv::Mat& image, cv::Mat& out) const {
  constexpr const char* fn = "ColorGmm::log_likelihood";
  if (empty()) check::fail(fn, "model", "must have components (fit or load one)", "an empty model");
  check::image_not_empty(image, fn, "image");
  if (image.type() != CV_8UC3 && image.type() != CV_32FC3) {
    check::fail(fn, "image", "must have type CV_8UC3 or CV_32FC3", cv::typeToString(image.type()));
  }
  if (&out == &image || (out.u != nullptr && out.u == image.u)) check::fail(fn, "out", "must not share pixels with image", "the same buffer");
  out.create(image.size(), CV_32FC1);
  for (int y = 0; y < image.rows; ++y) {
    float* o = out.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      Eigen::Vector3d c;
      if (image.type() == CV_8UC3) {
        const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
        c = Eigen::Vector3d(p[0], p[1], p[2]);
      } else {
        const cv::Vec3f& p = image.at<cv::Vec3f>(y, x);
        c = Eigen::Vector3d(p[0], p[1], p[2]);
      }
      o[x] = static_cast<float>(log_likelihood(c));
    }
  }
}

ColorGmm ColorGmm::fit(const cv::Mat& image, const cv::Mat& mask, const Params& params) {
  constexpr const char* fn = "ColorGmm::fit";
  params.validate();
  check::image_not_empty(image, fn, "image");
  if (image.type() != CV_8UC3 && image.type() != CV_32FC3) {
    check::fail(fn, "image", "must have type CV_8UC3 or CV_32FC3", cv::typeToString(image.type()));
  }
  if (!mask.empty()) check::image_type_size(mask, CV_8UC1, image.size(), fn, "mask");

  std::vector<Eigen::Vector3d> all;
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      if (m != nullptr && m[x] == 0) continue;
      Eigen::Vector3d c;
      if (image.type() == CV_8UC3) {
        const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
        c = Eigen::Vector3d(p[0], p[1], p[2]);
      } else {
        const cv::Vec3f& p = image.at<cv::Vec3f>(y, x);
        c = Eigen::Vector3d(p[0], p[1], p[2]);
        if (!c.allFinite() || c.cwiseAbs().maxCoeff() > 1e4) {
          check::fail(fn, "image", "must hold finite colours within ±1e4", "(" + std::to_string(x) + ", " + std::to_string(y) + ")");
        }
      }
      all.push_back(c);
    }
  }
  const std::size_t K = static_cast<std::size_t>(params.components);
  if (all.size() < K) {
    check::fail(fn, "mask", "must select at least components = " + std::to_string(K) + " pixels", std::to_string(all.size()));
  }
  std::mt19937_64 rng(params.seed);
  // A seeded subset when there are too many samples (partial Fisher–Yates), never fewer
  // samples than components.
  const std::size_t keep = std::max(params.max_samples, K);
  if (all.size() > keep) {
    for (std::size_t i = 0; i < keep; ++i) std::swap(all[i], all[i + uniform_index(rng, all.size() - i)]);
    all.resize(keep);
  }
  const std::size_t N = all.size();
  const double floor = params.variance_floor;

  // k-means++ seeds.
  std::vector<Eigen::Vector3d> centres{all[uniform_index(rng, N)]};
  std::vector<double> d2(N);
  while (centres.size() < K) {
    double total = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& c : centres) best = std::min(best, (all[i] - c).squaredNorm());
      d2[i] = best;
      total += best;
    }
    std::size_t pick = uniform_index(rng, N);
    if (total > 0.0) {
      const double u = uniform01(rng) * total;
      double run = 0.0;
      for (pick = 0; pick + 1 < N; ++pick) {
        run += d2[pick];
        if (run > u) break;
      }
    }
    centres.push_back(all[pick]);
  }
  // Start: hard assignment to the nearest seed, per-cluster mean and floored covariance.
  Eigen::Vector3d global_mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : all) global_mean += c;
  global_mean /= static_cast<double>(N);
  Eigen::Matrix3d global_cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& c : all) global_cov += (c - global_mean) * (c - global_mean).transpose();
  global_cov = floored(global_cov / static_cast<double>(N), floor);

  std::vector<Component> comp(K);
  {
    std::vector<Eigen::Vector3d> sum(K, Eigen::Vector3d::Zero());
    std::vector<Eigen::Matrix3d> sq(K, Eigen::Matrix3d::Zero());
    std::vector<double> count(K, 0.0);
    for (const Eigen::Vector3d& c : all) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < K; ++k) {
        if ((c - centres[k]).squaredNorm() < (c - centres[best]).squaredNorm()) best = k;
      }
      sum[best] += c;
      sq[best] += c * c.transpose();
      count[best] += 1.0;
    }
    double total = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      if (count[k] >= 2.0) {
        comp[k].mean = sum[k] / count[k];
        comp[k].covariance = floored(sq[k] / count[k] - comp[k].mean * comp[k].mean.transpose(), floor);
      } else {
        comp[k].mean = centres[k];
        comp[k].covariance = global_cov;
      }
      comp[k].weight = std::max(count[k], 1.0);
      total += comp[k].weight;
    }
    for (Component& c : comp) c.weight /= total;
  }

  ColorGmm model;
  model.components_ = comp;
  model.precompute();
  FitReport report;
  report.samples = N;
  std::vector<double> resp(N * K);
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < params.max_iterations; ++it) {
    // E-step: responsibilities by log-sum-exp, and the mean log-likelihood.
    double total_log = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      double* r = resp.data() + i * K;
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < K; ++k) {
        const Eigen::Vector3d z = model.inverse_factor_[k] * (all[i] - model.components_[k].mean);
        r[k] = model.log_scale_[k] - 0.5 * z.squaredNorm();
        best = std::max(best, r[k]);
      }
      double sum = 0.0;
      for (std::size_t k = 0; k < K; ++k) sum += (r[k] = std::exp(r[k] - best));
      for (std::size_t k = 0; k < K; ++k) r[k] /= sum;
      total_log += best + std::log(sum);
    }
    const double mean_log = total_log / static_cast<double>(N);
    report.iterations = it + 1;
    report.mean_log_likelihood = mean_log;
    if (it > 0 && mean_log - previous < params.tolerance) {
      report.converged = true;
      break;
    }
    previous = mean_log;
    // M-step with floored covariances; a component that lost every sample keeps its place.
    for (std::size_t k = 0; k < K; ++k) {
      double nk = 0.0;
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < N; ++i) {
        nk += resp[i * K + k];
        s += resp[i * K + k] * all[i];
      }
      Component& c = model.components_[k];
      if (nk < 1e-9 * static_cast<double>(N)) {
        c.weight = 1e-9;
        continue;
      }
      c.mean = s / nk;
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < N; ++i) {
        const Eigen::Vector3d d = all[i] - c.mean;
        S += resp[i * K + k] * d * d.transpose();
      }
      c.covariance = floored(S / nk, floor);
      c.weight = nk / static_cast<double>(N);
    }
    double total = 0.0;
    for (const Component& c : model.components_) total += c.weight;
    for (Component& c : model.components_) c.weight /= total;
    model.precompute();
  }
  // The returned model goes through the constructor's checks (symmetric to 1e-9, weights).
  for (Component& c : model.components_) c.covariance = 0.5 * (c.covariance + c.covariance.transpose());
  ColorGmm out(model.components_);
  out.report_ = report;
  return out;
}

void ColorGmm::save(const std::string& path) const {
  constexpr const char* fn = "ColorGmm::save";
  if (empty()) check::fail(fn, "model", "must have components", "an empty model");
  cv::FileStorage fs;
  detail::storage::open(fs, path, cv::FileStorage::WRITE, fn);
  fs << "format" << kFormat;
  fs << "version" << format_version;
  fs << "components" << "[";
  for (const Component& c : components_) {
    fs << "{";
    fs << "weight" << c.weight;
    fs << "mean" << "[" << c.mean[0] << c.mean[1] << c.mean[2] << "]";
    fs << "covariance" << "[";
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) fs << c.covariance(r, col);
    }
    fs << "]";
    fs << "}";
  }
  fs << "]";
  fs.release();
}

ColorGmm ColorGmm::load(const std::string& path) {
  namespace st = detail::storage;
  cv::FileStorage fs;
  st::open(fs, path, cv::FileStorage::READ, kLoad);
  return st::guarded(kLoad, path, [&] {
    st::check_header(fs, kFormat, format_version, kLoad);
    const cv::FileNode list = fs["components"];
    if (!list.isSeq()) check::fail(kLoad, "components", "must be a sequence", st::node_kind(list));
    if (list.size() < 1 || list.size() > static_cast<std::size_t>(max_components)) {
      check::fail(kLoad, "components", "must hold 1 to " + std::to_string(max_components) + " components", std::to_string(list.size()));
    }
    std::vector<Component> components;
    std::size_t i = 0;
    for (cv::FileNodeIterator it = list.begin(); it != list.end(); ++it, ++i) {
      const cv::FileNode n = *it;
      const std::string name = "components[" + std::to_string(i) + "]";
      if (!n.isMap()) check::fail(kLoad, name, "must be a map", st::node_kind(n));
      Component c;
      c.weight = st::read_real(n["weight"], kLoad, name + ".weight");
      const cv::FileNode mean = n["mean"], cov = n["covariance"];
      if (!mean.isSeq() || mean.size() != 3) check::fail(kLoad, name + ".mean", "must be a sequence of 3 numbers", st::node_kind(mean));
      if (!cov.isSeq() || cov.size() != 9) check::fail(kLoad, name + ".covariance", "must be a sequence of 9 numbers", st::node_kind(cov));
      int k = 0;
      for (cv::FileNodeIterator m = mean.begin(); m != mean.end(); ++m, ++k) {
        c.mean[k] = st::read_real(*m, kLoad, name + ".mean[" + std::to_string(k) + "]");
      }
      k = 0;
      for (cv::FileNodeIterator m = cov.begin(); m != cov.end(); ++m, ++k) {
        c.covariance(k / 3, k % 3) = st::read_real(*m, kLoad, name + ".covariance[" + std::to_string(k) + "]");
      }
      components.push_back(c);
    }
    try {
      return ColorGmm(std::move(components));
    } catch (const InvalidArgument& e) {
      check::fail(kLoad, "components", "must form a valid mixture", e.what());
    }
  });
}

}  // namespace sensorimotor
