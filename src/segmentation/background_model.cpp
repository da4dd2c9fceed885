#include <sensorimotor/segmentation/background_model.hpp>

#include "kernels.hpp"
#include "storage.hpp"

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sensorimotor {
namespace {

constexpr const char* kFormat = "sensorimotor.BackgroundModel";
constexpr const char* kLoad = "BackgroundModel::load";
constexpr double kLogColourVolume = 16.635532333438686;  // log 256³
constexpr double kLog2Pi = 1.8378770664093453;

// Σ from the upper-triangle layout (bb, bg, br, gg, gr, rr).
Eigen::Matrix3d unpack(const float* c) {
  Eigen::Matrix3d S;
  S << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  return S;
}

bool valid_disparity(float d) { return d > 0.0f && d <= static_cast<float>(BackgroundModel::max_disparity); }

}  // namespace

void BackgroundModel::Params::validate() const {
  constexpr const char* fn = "BackgroundModel::Params::validate";
  check::in_range(smoothing_sigma, 0.0, kMaxSmoothingSigma, fn, "smoothing_sigma");
  const int mode = static_cast<int>(covariance);
  if (mode != 0 && mode != 1) check::fail(fn, "covariance", "must be a CovarianceMode", std::to_string(mode));
  check::in_range(variance_floor, 1e-3, 1e4, fn, "variance_floor");
  check::in_range(disparity_sigma, 1e-3, 1e3, fn, "disparity_sigma");
  check::positive(disparity_range, fn, "disparity_range");
  check::in_range(disparity_range, 0.0, 1e6, fn, "disparity_range");
  if (!(min_disparity_fraction > 0.0 && min_disparity_fraction <= 1.0)) {
    check::fail(fn, "min_disparity_fraction", "must be in (0, 1]", check::to_text(min_disparity_fraction));
  }
}

BackgroundModel::BackgroundModel() : BackgroundModel(Params{}) {}

BackgroundModel::BackgroundModel(const Params& params)
    : params_((params.validate(), params)), taps_(detail::gaussian_taps(params.smoothing_sigma)) {}

void BackgroundModel::reset() {
  frozen_ = false;
  has_disparity_ = false;
  frames_ = 0;
  size_ = cv::Size();
  for (cv::Mat* m : {&sum_, &sum_sq_, &disparity_count_, &disparity_sum_, &smoothed_, &smooth_scratch_}) m->release();
  mean_.release();
  covariance_.release();
  disparity_mean_.release();
  planes_.release();
  stride_ = 0;
}

void BackgroundModel::add(const cv::Mat& frame, const cv::Mat& disparity) {
  constexpr const char* fn = "BackgroundModel::add";
  if (frozen_) check::fail(fn, "model", "must not be frozen (reset() to learn a new one)", "a frozen model");
  check::image_type(frame, CV_8UC3, fn, "frame");
  if (static_cast<long long>(frame.cols) * frame.rows > max_pixels) {
    check::fail(fn, "frame", "must have at most " + std::to_string(max_pixels) + " pixels", check::to_text(frame.size()));
  }
  if (frames_ > 0 && frame.size() != size_) {
    check::fail(fn, "frame", "must have the size of the first frame " + check::to_text(size_), check::to_text(frame.size()));
  }
  const bool with_disparity = !disparity.empty();
  if (with_disparity) check::image_type_size(disparity, CV_32FC1, frame.size(), fn, "disparity");
  if (frames_ > 0 && with_disparity != has_disparity_) {
    check::fail(fn, "disparity", has_disparity_ ? "must be given, as with the first frame" : "must be empty, as with the first frame",
                with_disparity ? "a disparity image" : "an empty image");
  }
  if (frames_ == 0) {
    size_ = frame.size();
    has_disparity_ = with_disparity;
    sum_ = cv::Mat::zeros(size_, CV_64FC3);
    sum_sq_ = cv::Mat::zeros(size_, CV_64FC(6));
    if (has_disparity_) {
      disparity_count_ = cv::Mat::zeros(size_, CV_32SC1);
      disparity_sum_ = cv::Mat::zeros(size_, CV_64FC1);
    }
  }
  detail::smooth_into(detail::fastest_segmentation_simd(), frame, taps_, smooth_scratch_, smoothed_);
  for (int y = 0; y < size_.height; ++y) {
    const float* s = smoothed_.ptr<float>(y);
    double* m = sum_.ptr<double>(y);
    double* q = sum_sq_.ptr<double>(y);
    for (int x = 0; x < size_.width; ++x, s += 3, m += 3, q += 6) {
      const double b = s[0], g = s[1], r = s[2];
      m[0] += b;
      m[1] += g;
      m[2] += r;
      q[0] += b * b;
      q[1] += b * g;
      q[2] += b * r;
      q[3] += g * g;
      q[4] += g * r;
      q[5] += r * r;
    }
    if (has_disparity_) {
      const float* d = disparity.ptr<float>(y);
      int* n = disparity_count_.ptr<int>(y);
      double* t = disparity_sum_.ptr<double>(y);
      for (int x = 0; x < size_.width; ++x) {
        if (valid_disparity(d[x])) {
          ++n[x];
          t[x] += d[x];
        }
      }
    }
  }
  ++frames_;
}

void BackgroundModel::freeze() {
  constexpr const char* fn = "BackgroundModel::freeze";
  if (frozen_) check::fail(fn, "model", "must not be frozen already", "a frozen model");
  if (frames_ < 2) check::fail(fn, "frames", "must be >= 2 (add() more background frames)", std::to_string(frames_));
  const double n = static_cast<double>(frames_);
  const double floor = params_.variance_floor;
  mean_.create(size_, CV_32FC3);
  covariance_.create(size_, CV_32FC(6));
  for (int y = 0; y < size_.height; ++y) {
    const double* m = sum_.ptr<double>(y);
    const double* q = sum_sq_.ptr<double>(y);
    float* mean = mean_.ptr<float>(y);
    float* cov = covariance_.ptr<float>(y);
    for (int x = 0; x < size_.width; ++x, m += 3, q += 6, mean += 3, cov += 6) {
      const Eigen::Vector3d mu(m[0] / n, m[1] / n, m[2] / n);
      Eigen::Matrix3d S;
      S << q[0] / n, q[1] / n, q[2] / n, q[1] / n, q[3] / n, q[4] / n, q[2] / n, q[4] / n, q[5] / n;
      S -= mu * mu.transpose();
      if (params_.covariance == CovarianceMode::diagonal) {
        const Eigen::Vector3d variances = S.diagonal().cwiseMax(floor);  // evaluated first: S is overwritten
        S = variances.asDiagonal();
      } else {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
        eigen.computeDirect(S);
        // Also at least kMinEigenvalueRatio of the largest: Σ_u is stored in float, whose rounding
        // (6e-8 of |Σ_u|) can make a floored eigenvalue of 1e-3 under a variance of 16000
        // negative, and load() then refuses the saved model.
        const double lowest = std::max(floor, kMinEigenvalueRatio * eigen.eigenvalues().maxCoeff());
        S = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(lowest).asDiagonal() * eigen.eigenvectors().transpose();
      }
      for (int c = 0; c < 3; ++c) mean[c] = static_cast<float>(mu[c]);
      cov[0] = static_cast<float>(S(0, 0));
      cov[1] = static_cast<float>(S(0, 1));
      cov[2] = static_cast<float>(S(0, 2));
      cov[3] = static_cast<float>(S(1, 1));
      cov[4] = static_cast<float>(S(1, 2));
      cov[5] = static_cast<float>(S(2, 2));
    }
  }
  if (has_disparity_) {
    disparity_mean_.create(size_, CV_32FC1);
    const double needed = params_.min_disparity_fraction * n;
    for (int y = 0; y < size_.height; ++y) {
      const int* count = disparity_count_.ptr<int>(y);
      const double* t = disparity_sum_.ptr<double>(y);
      float* d = disparity_mean_.ptr<float>(y);
      for (int x = 0; x < size_.width; ++x) {
        d[x] = count[x] > 0 && count[x] >= needed ? static_cast<float>(t[x] / count[x]) : std::numeric_limits<float>::quiet_NaN();
      }
    }
  }
  for (cv::Mat* m : {&sum_, &sum_sq_, &disparity_count_, &disparity_sum_, &smoothed_, &smooth_scratch_}) m->release();
  build_planes();
  frozen_ = true;
}

// The kernel planes from mean_, covariance_ and disparity_mean_ (floats), so that a loaded
// model has exactly the planes of the model it was saved from.
void BackgroundModel::build_planes() {
  using namespace detail;
  stride_ = plane_stride(size_.width);
  const int h = size_.height;
  planes_ = cv::Mat::zeros(kBackgroundPlanes * h, stride_, CV_32F);
  const std::size_t P = static_cast<std::size_t>(h) * static_cast<std::size_t>(stride_);
  float* base = planes_.ptr<float>();
  for (int y = 0; y < h; ++y) {
    const float* mean = mean_.ptr<float>(y);
    const float* cov = covariance_.ptr<float>(y);
    const float* dm = has_disparity_ ? disparity_mean_.ptr<float>(y) : nullptr;
    for (int x = 0; x < size_.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(stride_) + static_cast<std::size_t>(x);
      const Eigen::Matrix3d L = unpack(cov + 6 * x).llt().matrixL();
      const Eigen::Matrix3d Li = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
      for (int c = 0; c < 3; ++c) base[static_cast<std::size_t>(kMeanB + c) * P + i] = mean[3 * x + c];
      base[kL00 * P + i] = static_cast<float>(Li(0, 0));
      base[kL10 * P + i] = static_cast<float>(Li(1, 0));
      base[kL11 * P + i] = static_cast<float>(Li(1, 1));
      base[kL20 * P + i] = static_cast<float>(Li(2, 0));
      base[kL21 * P + i] = static_cast<float>(Li(2, 1));
      base[kL22 * P + i] = static_cast<float>(Li(2, 2));
      // log 256³ p(I | Θ_b1) = log 256³ − 1.5 log 2π − ½ log det Σ − m / 2, ½ log det Σ = Σ log L_ii.
      base[kLogNorm * P + i] = static_cast<float>(kLogColourVolume - 1.5 * kLog2Pi - std::log(L(0, 0)) - std::log(L(1, 1)) -
                                                  std::log(L(2, 2)));
      base[kDisparityMean * P + i] = dm != nullptr ? dm[x] : std::numeric_limits<float>::quiet_NaN();
    }
  }
}

double BackgroundModel::log_likelihood(int x, int y, const cv::Vec3d& bgr, double disparity) const {
  constexpr const char* fn = "BackgroundModel::log_likelihood";
  if (!frozen_) check::fail(fn, "model", "must be frozen", "an unfrozen model");
  check::point_inside(cv::Point2d(x, y), size_, fn, "(x, y)");
  for (int c = 0; c < 3; ++c) {
    if (!(std::abs(bgr[c]) <= max_colour)) check::fail(fn, "bgr", "must be finite and within ±1e4 grey levels", check::to_text(bgr[c]));
  }
  const Eigen::Matrix3d S = unpack(covariance_.ptr<float>(y) + 6 * x);
  const float* m = mean_.ptr<float>(y) + 3 * x;
  const Eigen::Vector3d d(bgr[0] - m[0], bgr[1] - m[1], bgr[2] - m[2]);
  double log_p = -1.5 * kLog2Pi - 0.5 * std::log(S.determinant()) - 0.5 * d.dot(S.ldlt().solve(d));  // eq. (12)
  if (has_disparity_ && disparity > 0.0 && disparity <= max_disparity) {
    const double mean_d = disparity_mean_.at<float>(y, x);
    if (std::isfinite(mean_d)) {
      const double s = params_.disparity_sigma;
      log_p += -0.5 * std::log(2.0 * 3.14159265358979323846 * s * s) - (disparity - mean_d) * (disparity - mean_d) / (2.0 * s * s);  // eq. (13)
    }
  }
  return log_p;
}

void BackgroundModel::save(const std::string& path) const {
  constexpr const char* fn = "BackgroundModel::save";
  if (!frozen_) check::fail(fn, "model", "must be frozen", "an unfrozen model");
  cv::FileStorage fs;
  detail::storage::open(fs, path, cv::FileStorage::WRITE, fn);
  fs << "format" << kFormat;
  fs << "version" << format_version;
  fs << "smoothing_sigma" << params_.smoothing_sigma;
  fs << "covariance_mode" << (params_.covariance == CovarianceMode::full ? "full" : "diagonal");
  fs << "variance_floor" << params_.variance_floor;
  fs << "disparity_sigma" << params_.disparity_sigma;
  fs << "disparity_range" << params_.disparity_range;
  fs << "min_disparity_fraction" << params_.min_disparity_fraction;
  fs << "frames" << static_cast<int>(std::min<std::size_t>(frames_, static_cast<std::size_t>(std::numeric_limits<int>::max())));
  fs << "width" << size_.width;
  fs << "height" << size_.height;
  fs << "has_disparity" << (has_disparity_ ? 1 : 0);
  fs << "mean" << static_cast<const cv::Mat&>(mean_);
  fs << "covariance" << static_cast<const cv::Mat&>(covariance_);
  if (has_disparity_) fs << "disparity_mean" << static_cast<const cv::Mat&>(disparity_mean_);
  fs.release();
}

BackgroundModel BackgroundModel::load(const std::string& path) {
  namespace st = detail::storage;
  cv::FileStorage fs;
  st::open(fs, path, cv::FileStorage::READ, kLoad);
  return st::guarded(kLoad, path, [&] {
    st::check_header(fs, kFormat, format_version, kLoad);
    Params p;
    p.smoothing_sigma = st::read_real(fs["smoothing_sigma"], kLoad, "smoothing_sigma");
    const cv::FileNode mode = fs["covariance_mode"];
    if (!mode.isString() || (mode.string() != "full" && mode.string() != "diagonal")) {
      check::fail(kLoad, "covariance_mode", "must be 'full' or 'diagonal'", mode.isString() ? "'" + mode.string() + "'" : st::node_kind(mode));
    }
    p.covariance = mode.string() == "full" ? CovarianceMode::full : CovarianceMode::diagonal;
    p.variance_floor = st::read_real(fs["variance_floor"], kLoad, "variance_floor");
    p.disparity_sigma = st::read_real(fs["disparity_sigma"], kLoad, "disparity_sigma");
    p.disparity_range = st::read_real(fs["disparity_range"], kLoad, "disparity_range");
    p.min_disparity_fraction = st::read_real(fs["min_disparity_fraction"], kLoad, "min_disparity_fraction");
    try {
      p.validate();
    } catch (const InvalidArgument& e) {
      check::fail(kLoad, "params", "must be valid", e.what());
    }
    BackgroundModel model(p);
    const int frames = st::read_int(fs["frames"], kLoad, "frames");
    check::at_least(frames, 2, kLoad, "frames");
    const int width = st::read_int(fs["width"], kLoad, "width");
    const int height = st::read_int(fs["height"], kLoad, "height");
    check::at_least(width, 1, kLoad, "width");
    check::at_least(height, 1, kLoad, "height");
    if (static_cast<long long>(width) * height > max_pixels) {
      check::fail(kLoad, "width * height", "must be <= " + std::to_string(max_pixels),
                  std::to_string(static_cast<long long>(width) * height));
    }
    model.has_disparity_ = st::read_bool(fs["has_disparity"], kLoad, "has_disparity");
    model.size_ = cv::Size(width, height);
    model.frames_ = static_cast<std::size_t>(frames);
    model.mean_ = st::read_mat(fs["mean"], CV_32FC3, height, width, kLoad, "mean");
    model.covariance_ = st::read_mat(fs["covariance"], CV_32FC(6), height, width, kLoad, "covariance");
    if (model.has_disparity_) model.disparity_mean_ = st::read_mat(fs["disparity_mean"], CV_32FC1, height, width, kLoad, "disparity_mean");
    for (int y = 0; y < height; ++y) {
      const float* m = model.mean_.ptr<float>(y);
      const float* c = model.covariance_.ptr<float>(y);
      const float* d = model.has_disparity_ ? model.disparity_mean_.ptr<float>(y) : nullptr;
      for (int x = 0; x < width; ++x) {
        const std::string at = "(" + std::to_string(x) + ", " + std::to_string(y) + ")";
        for (int k = 0; k < 3; ++k) {
          if (!(std::abs(m[3 * x + k]) <= 1e4f)) check::fail(kLoad, "mean" + at, "must be finite and within ±1e4", check::to_text(m[3 * x + k]));
        }
        const Eigen::Matrix3d S = unpack(c + 6 * x);
        bool ok = S.allFinite() && S.cwiseAbs().maxCoeff() <= 1e8;
        if (ok) {
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
          eigen.computeDirect(S, Eigen::EigenvaluesOnly);
          ok = eigen.eigenvalues().minCoeff() >= 1e-4;
        }
        if (!ok) check::fail(kLoad, "covariance" + at, "must be symmetric positive definite (eigenvalues >= 1e-4, entries <= 1e8)", "another matrix");
        if (d != nullptr && !(std::isnan(d[x]) || (d[x] > 0.0f && d[x] <= 1e6f))) {
          check::fail(kLoad, "disparity_mean" + at, "must be NaN or in (0, 1e6]", check::to_text(d[x]));
        }
        if (d != nullptr && std::isnan(d[x])) model.disparity_mean_.ptr<float>(y)[x] = std::numeric_limits<float>::quiet_NaN();  // one NaN, as freeze() writes
      }
    }
    model.build_planes();
    model.frozen_ = true;
    return model;
  });
}

}  // namespace sensorimotor
