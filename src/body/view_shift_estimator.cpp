#include <sensorimotor/body/view_shift_estimator.hpp>
#include <sensorimotor/core/validate.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor {
namespace {

// Sub-pixel offset of a phase-correlation peak b between its neighbours a (at −1) and c
// (at +1), in [−½, ½]: a pure shift by δ makes the peak a sampled Dirichlet kernel, whose
// larger neighbour r and the peak satisfy |δ| = r / (r + b) (Foroosh, Zerubia & Berthod 2002).
double subpixel(double a, double b, double c) {
  if (c >= a) return c > 0.0 ? std::min(c / (c + b), 0.5) : 0.0;
  return a > 0.0 ? -std::min(a / (a + b), 0.5) : 0.0;
}

// Fraction of the overlap of I_2 and I_1 moved by d where |I_2(x) − I_1(x − d)| ≤ tolerance,
// counted on every other row of the overlap (the candidates differ by far more than that
// sampling changes).
double agreement(const cv::Mat& first, const cv::Mat& second, cv::Point d, double tolerance) {
  const int w = second.cols - std::abs(d.x), h = second.rows - std::abs(d.y);
  if (w <= 0 || h <= 0) return 0.0;
  const cv::Rect in_second(std::max(0, d.x), std::max(0, d.y), w, h);
  const cv::Rect in_first(in_second.x - d.x, in_second.y - d.y, w, h);
  // Grey-level differences are integers: |a − b| ≤ tolerance ⟺ |a − b| ≤ floor(tolerance).
  const int limit = tolerance >= 255.0 ? 255 : static_cast<int>(std::floor(tolerance));
  long long agree = 0, counted = 0;
  for (int y = 0; y < h; y += 2) {
    const std::uint8_t* a = second.ptr<std::uint8_t>(in_second.y + y) + in_second.x;
    const std::uint8_t* b = first.ptr<std::uint8_t>(in_first.y + y) + in_first.x;
    int x = 0;
#if CV_SIMD128
    const cv::v_uint8x16 most = cv::v_setall_u8(static_cast<std::uint8_t>(limit)), one = cv::v_setall_u8(1);
    for (; x + 16 <= w; x += 16) {
      const cv::v_uint8x16 close = cv::v_absdiff(cv::v_load(a + x), cv::v_load(b + x)) <= most;
      agree += cv::v_reduce_sum(close & one);
    }
#endif
    for (; x < w; ++x) agree += std::abs(a[x] - b[x]) <= limit;
    counted += w;
  }
  return static_cast<double>(agree) / static_cast<double>(counted);
}

// The normalised cross-power spectrum of two CCS-packed spectra (cv::dft's real-input
// layout), out = A B* / |A B*| element by element (0 where the product is 0): complex pairs
// (Re, Im) along the rows, and in the first column (and the last, for an even width) the
// packed column transform: real elements at its ends, pairs (Re, Im) down the rows between.
// (One pass instead of cv::mulSpectrums and a normalisation.)
void cross_power_ccs(const cv::Mat& a, const cv::Mat& b, cv::Mat& out) {
  const auto pair = [](float ar, float ai, float br, float bi, float& re, float& im) {
    re = ar * br + ai * bi;
    im = ai * br - ar * bi;
    const float m2 = re * re + im * im;
    const float f = m2 > 0.0f ? 1.0f / std::sqrt(m2) : 0.0f;
    re *= f;
    im *= f;
  };
  const auto real = [](float x, float y) {
    const float p = x * y;
    return p > 0.0f ? 1.0f : (p < 0.0f ? -1.0f : 0.0f);
  };
  const int W = a.cols, H = a.rows;
  const int pairs_end = W % 2 == 0 ? W - 1 : W;  // inner pairs at columns (1, 2), (3, 4), … < pairs_end
  for (int y = 0; y < H; ++y) {
    const float* pa = a.ptr<float>(y);
    const float* pb = b.ptr<float>(y);
    float* po = out.ptr<float>(y);
    int x = 1;
#if CV_SIMD128
    const cv::v_float32x4 zero = cv::v_setzero_f32(), one = cv::v_setall_f32(1.0f);
    for (; x + 8 < pairs_end + 1; x += 8) {  // four pairs
      cv::v_float32x4 ar, ai, br, bi;
      cv::v_load_deinterleave(pa + x, ar, ai);
      cv::v_load_deinterleave(pb + x, br, bi);
      const cv::v_float32x4 re = ar * br + ai * bi, im = ai * br - ar * bi;
      const cv::v_float32x4 m2 = re * re + im * im;
      const cv::v_float32x4 f = cv::v_select(m2 > zero, one / cv::v_sqrt(m2), zero);
      cv::v_store_interleave(po + x, re * f, im * f);
    }
#endif
    for (; x + 1 < pairs_end; x += 2) pair(pa[x], pa[x + 1], pb[x], pb[x + 1], po[x], po[x + 1]);
  }
  for (const int c : {0, W - 1}) {
    if (c == W - 1 && W % 2 != 0) continue;
    out.at<float>(0, c) = real(a.at<float>(0, c), b.at<float>(0, c));
    int y = 1;
    for (; y + 1 < H; y += 2) {
      pair(a.at<float>(y, c), a.at<float>(y + 1, c), b.at<float>(y, c), b.at<float>(y + 1, c), out.at<float>(y, c), out.at<float>(y + 1, c));
    }
    if (y < H) out.at<float>(y, c) = real(a.at<float>(y, c), b.at<float>(y, c));  // (even H: the vertical Nyquist row)
  }
}

// The `count` largest values of a CV_32FC1 surface, in (value descending, raster index
// ascending) order: the order in which repeated cv::minMaxLoc calls would find them. One pass
// keeping a sorted list for the few candidates of the usual `peaks`; a partial sort of every
// value for many (the list's insertions would cost count² then). `top` is reused.
void largest_values(const cv::Mat& surface, std::size_t count, std::vector<std::pair<float, int>>& top) {
  top.clear();
  const auto before = [](const std::pair<float, int>& a, const std::pair<float, int>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  const int W = surface.cols;
  if (count > 256) {
    for (int y = 0; y < surface.rows; ++y) {
      const float* row = surface.ptr<float>(y);
      for (int x = 0; x < W; ++x) {  // (a NaN, which the DFT of finite pixels cannot give, as −∞: a strict order)
        top.emplace_back(std::isnan(row[x]) ? -std::numeric_limits<float>::infinity() : row[x], y * W + x);
      }
    }
    std::partial_sort(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(count), top.end(), before);
    top.resize(count);
    return;
  }
  float threshold = -std::numeric_limits<float>::infinity();  // the last kept value, once `count` are kept
  for (int y = 0; y < surface.rows; ++y) {
    const float* row = surface.ptr<float>(y);
    int x = 0;
    const auto consider = [&](int at) {
      const std::pair<float, int> c(row[at], y * W + at);
      if (!(c.first >= threshold) && top.size() == count) return;
      if (top.size() == count) {
        if (!before(c, top.back())) return;
        top.pop_back();
      }
      top.insert(std::upper_bound(top.begin(), top.end(), c, before), c);
      if (top.size() == count) threshold = top.back().first;
    };
#if CV_SIMD128
    for (; x + 4 <= W; x += 4) {
      if (top.size() == count && cv::v_check_all(cv::v_load(row + x) < cv::v_setall_f32(threshold))) continue;
      for (int l = 0; l < 4; ++l) consider(x + l);
    }
#endif
    for (; x < W; ++x) consider(x);
  }
}

}  // namespace

void detail::DftPlan::run(const cv::Mat& src, cv::Mat& dst, int flags) {
  const int f = flags | (src.isContinuous() && dst.isContinuous() ? CV_HAL_DFT_IS_CONTINUOUS : 0);
  if (!plan_ || size_ != src.size() || flags_ != f) {
    plan_ = cv::hal::DFT2D::create(src.cols, src.rows, CV_32F, src.channels(), dst.channels(), f, 0);
    size_ = src.size();
    flags_ = f;
  }
  plan_->apply(src.data, src.step, dst.data, dst.step);
}

void ViewShiftEstimator::Params::validate() const {
  constexpr const char* f = "ViewShiftEstimator::Params::validate";
  check::at_least(downscale, 1, f, "downscale");
  check::positive(min_step, f, "min_step");
  check::at_least(peaks, 1, f, "peaks");
  check::non_negative(match_tolerance, f, "match_tolerance");
  check::in_range(min_agreement, 0.0, 1.0, f, "min_agreement");
  if (min_pairs < 1) check::fail(f, "min_pairs", "must be >= 1", std::to_string(min_pairs));  // (as size_t: no wrap to -1)
}

ViewShiftEstimator::ViewShiftEstimator(Eigen::Index head_joints) : ViewShiftEstimator(head_joints, Params{}) {}

namespace {
Eigen::Index checked_head_joints(Eigen::Index n) {
  if (n < 1 || n > ViewShiftEstimator::max_head_joints) {
    check::fail("ViewShiftEstimator", "head_joints", "must be in [1, " + std::to_string(ViewShiftEstimator::max_head_joints) + "]",
                std::to_string(n));
  }
  return n;
}
}  // namespace

ViewShiftEstimator::ViewShiftEstimator(Eigen::Index head_joints, const Params& params)
    : head_joints_(checked_head_joints(head_joints)),
      params_((params.validate(), params)),
      previous_q_(Eigen::VectorXd::Zero(head_joints)),
      dq_(Eigen::VectorXd::Zero(head_joints)),
      sum_sq_(Eigen::MatrixXd::Zero(2, head_joints)),
      sum_qq_(Eigen::MatrixXd::Zero(head_joints, head_joints)) {}

bool ViewShiftEstimator::observe(const cv::Mat& gray, const Eigen::VectorXd& q_h) {
  constexpr const char* f = "ViewShiftEstimator::observe";
  check::image_type(gray, CV_8UC1, f, "gray");
  if (!fits(gray.size())) {
    check::fail(f, "gray", "must be at least 8x8 px after a downscale by " + std::to_string(params_.downscale),
                check::to_text(gray.size()));
  }
  if (has_previous_) check::image_size(gray, previous_.size(), f, "gray");
  check::vector_size(q_h, head_joints_, f, "q_h");
  check::finite(q_h, f, "q_h");

  bool kept = false;
  dq_ = q_h - previous_q_;  // same size: no allocation
  const Eigen::VectorXd& dq = dq_;
  // A step beyond 1e100 is no head turn, and its squares would overflow the sums for good.
  if (has_previous_ && dq.norm() >= params_.min_step && dq.norm() <= 1e100) {
    const cv::Size reduced(gray.cols / params_.downscale, gray.rows / params_.downscale);
    // Zero-padded to the sizes cv::dft transforms fastest.
    const cv::Size padded(cv::getOptimalDFTSize(reduced.width), cv::getOptimalDFTSize(reduced.height));
    if (window_.size() != reduced) {
      cv::createHanningWindow(window_, reduced, CV_32F);
      has_spectrum_ = false;
    }
    // Windowed frame → CCS spectrum (= cv::dft of a real image), into `spectrum`; `small` keeps
    // the reduced frame for the agreement.
    const auto transform = [&](const cv::Mat& frame, DeepMat& small, DeepMat& spectrum) -> const cv::Mat& {
      const cv::Mat* bytes = &frame;
      if (params_.downscale > 1) {
        cv::resize(frame, small, reduced, 0.0, 0.0, cv::INTER_AREA);
        bytes = &small;
      }
      if (float_.size() != padded) {  // the padding stays 0: only the frame's part is written
        float_.create(padded, CV_32FC1);
        float_.setTo(0.0f);
      }
      for (int y = 0; y < reduced.height; ++y) {  // w I (= convertTo, then multiply)
        const std::uint8_t* in = bytes->ptr<std::uint8_t>(y);
        const float* w = window_.ptr<float>(y);
        float* out = float_.ptr<float>(y);
        for (int x = 0; x < reduced.width; ++x) out[x] = static_cast<float>(in[x]) * w[x];
      }
      spectrum.create(padded, CV_32FC1);
      forward_.run(float_, spectrum, 0);
      return *bytes;
    };
    // Consecutive pairs share a frame: the previous frame's spectrum is kept from the last pair.
    if (!has_spectrum_) (void)transform(previous_, small_[0], spectrum_[0]);
    const cv::Mat& first = params_.downscale > 1 ? static_cast<const cv::Mat&>(small_[0]) : static_cast<const cv::Mat&>(previous_);
    const cv::Mat& second = transform(gray, small_[1], spectrum_[1]);
    cross_.create(padded, CV_32FC1);
    cross_power_ccs(spectrum_[1], spectrum_[0], cross_);  // F(w I_2) F(w I_1)* / |…|
    surface_.create(padded, CV_32FC1);
    inverse_.run(cross_, surface_, CV_HAL_DFT_INVERSE | CV_HAL_DFT_SCALE);  // = cv::idft(…, DFT_REAL_OUTPUT | DFT_SCALE)
    const int W = surface_.cols, H = surface_.rows;
    const auto at = [&](int x, int y) { return static_cast<double>(surface_.at<float>((y + H) % H, (x + W) % W)); };
    // The highest peak, then the highest outside the 5 × 5 (wrapped) neighbourhoods of those
    // found, `peaks` times. The k-th lies among the 25 (k − 1) + 1 largest values (the larger
    // ones are all suppressed), so one pass over the surface finds every candidate.
    const std::size_t cells = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    largest_values(surface_, std::min(cells, 25 * (static_cast<std::size_t>(params_.peaks) - 1) + 1), candidates_);
    picked_.clear();
    double best = -1.0;
    cv::Point2d best_shift;
    for (const auto& [value, index] : candidates_) {
      if (static_cast<int>(picked_.size()) == params_.peaks) break;
      if (!std::isfinite(value) || value <= 0.0f) break;
      const cv::Point p(index % W, index / W);
      const auto near = [](int d, int n) {
        const int m = ((d % n) + n) % n;
        return m <= 2 || m >= n - 2;
      };
      bool suppressed = false;
      for (const cv::Point& q : picked_) suppressed = suppressed || (near(p.x - q.x, W) && near(p.y - q.y, H));
      if (suppressed) continue;
      picked_.push_back(p);
      const cv::Point wrapped(p.x > W / 2 ? p.x - W : p.x, p.y > H / 2 ? p.y - H : p.y);
      const double fit = agreement(first, second, wrapped, params_.match_tolerance);
      if (fit > best) {
        best = fit;
        best_shift = cv::Point2d(wrapped.x + subpixel(at(p.x - 1, p.y), at(p.x, p.y), at(p.x + 1, p.y)),
                                 wrapped.y + subpixel(at(p.x, p.y - 1), at(p.x, p.y), at(p.x, p.y + 1)));
      }
    }
    // This frame's spectrum and reduced frame open the next pair.
    std::swap(spectrum_[0], spectrum_[1]);
    std::swap(small_[0], small_[1]);
    has_spectrum_ = true;
    if (best >= params_.min_agreement) {
      const cv::Point2d s = best_shift * params_.downscale;
      const Eigen::Vector2d shift(s.x, s.y);
      sum_sq_.noalias() += shift * dq.transpose();
      sum_qq_.noalias() += dq * dq.transpose();
      ++pairs_;
      last_shift_ = s;
      last_agreement_ = best;
      kept = true;
    }
  } else {
    has_spectrum_ = false;  // a skipped pair computed none for this frame
  }
  gray.copyTo(previous_);
  previous_q_ = q_h;
  has_previous_ = true;
  return kept;
}

bool ViewShiftEstimator::fits(cv::Size size) const {
  return size.width / params_.downscale >= 8 && size.height / params_.downscale >= 8;
}

std::optional<Eigen::MatrixXd> ViewShiftEstimator::jacobian() const {
  if (pairs_ < params_.min_pairs) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sum_qq_, Eigen::EigenvaluesOnly);
  if (!(eig.eigenvalues().minCoeff() >= params_.min_step * params_.min_step)) return std::nullopt;
  // J Σqq = Σsq; Σqq is symmetric positive definite here.
  Eigen::MatrixXd J = sum_qq_.llt().solve(sum_sq_.transpose()).transpose();
  if (!J.allFinite()) return std::nullopt;  // Σqq barely invertible (a min_step below 1e-154 squares to 0)
  return J;
}

void ViewShiftEstimator::forget_frame() {
  has_previous_ = false;
  has_spectrum_ = false;
}

void ViewShiftEstimator::reset() {
  forget_frame();
  sum_sq_.setZero();
  sum_qq_.setZero();
  pairs_ = 0;
  last_shift_ = {};
  last_agreement_ = 0.0;
}

}  // namespace sensorimotor
