#include <sensorimotor/body/view_shift_estimator.hpp>
#include <sensorimotor/core/validate.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sensorimotor {
namespace {

// Sub-pixel offset of a phase-correlation peak b between its neighbours a (at −1) and c
// (at +1), in [−½, ½]: a pure shift by δ makes the peak a sampled Dirichlet kernel, whose
// larger neighbour r and the peak satisfy |δ| = r / (r + b) (Foroosh, Zerubia & Berthod 2002).
double subpixel(double a, double b, double c) {
  if (c >= a) return c > 0.0 ? std::min(c / (c + b), 0.5) : 0.0;
  return a > 0.0 ? -std::min(a / (a + b), 0.5) : 0.0;
}

// Fraction of the overlap of I_2 and I_1 moved by d where |I_2(x) − I_1(x − d)| ≤ tolerance.
// `scratch` is a CV_8UC1 buffer of the frames' size (its top-left overlap-sized view is used).
double agreement(const cv::Mat& first, const cv::Mat& second, cv::Point d, double tolerance, cv::Mat& scratch) {
  const int w = second.cols - std::abs(d.x), h = second.rows - std::abs(d.y);
  if (w <= 0 || h <= 0) return 0.0;
  const cv::Rect in_second(std::max(0, d.x), std::max(0, d.y), w, h);
  const cv::Rect in_first(in_second.x - d.x, in_second.y - d.y, w, h);
  cv::Mat diff = scratch(cv::Rect(0, 0, w, h));
  cv::absdiff(second(in_second), first(in_first), diff);
  cv::compare(diff, tolerance, diff, cv::CMP_LE);
  return static_cast<double>(cv::countNonZero(diff)) / (static_cast<double>(w) * h);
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
    const cv::Mat* bytes[2] = {&previous_, &gray};
    if (window_.size() != reduced) cv::createHanningWindow(window_, reduced, CV_32F);
    for (int i = 0; i < 2; ++i) {
      if (params_.downscale > 1) {
        cv::resize(*bytes[i], small_[i], reduced, 0.0, 0.0, cv::INTER_AREA);
        bytes[i] = &small_[i];
      }
      bytes[i]->convertTo(float_[i], CV_32F);
      cv::multiply(float_[i], window_, float_[i]);
      spectrum_[i].create(reduced, CV_32FC2);
      forward_.run(float_[i], spectrum_[i], CV_HAL_DFT_COMPLEX_OUTPUT);  // = cv::dft(…, DFT_COMPLEX_OUTPUT)
    }
    cv::mulSpectrums(spectrum_[1], spectrum_[0], cross_, 0, true);  // F(w I_2) F(w I_1)*
    for (int y = 0; y < cross_.rows; ++y) {
      auto* row = cross_.ptr<cv::Vec2f>(y);
      for (int x = 0; x < cross_.cols; ++x) {
        const float m2 = row[x][0] * row[x][0] + row[x][1] * row[x][1];
        row[x] = m2 > 0.0f ? row[x] * (1.0f / std::sqrt(m2)) : cv::Vec2f(0.0f, 0.0f);
      }
    }
    surface_.create(reduced, CV_32FC1);
    inverse_.run(cross_, surface_, CV_HAL_DFT_INVERSE | CV_HAL_DFT_REAL_OUTPUT | CV_HAL_DFT_SCALE);  // = cv::idft
    surface_.copyTo(search_);
    scratch_.create(reduced, CV_8UC1);
    const int W = surface_.cols, H = surface_.rows;
    const auto at = [&](int x, int y) { return static_cast<double>(surface_.at<float>((y + H) % H, (x + W) % W)); };
    double best = -1.0;
    cv::Point2d best_shift;
    for (int k = 0; k < params_.peaks; ++k) {
      double top = 0.0;
      cv::Point p;
      cv::minMaxLoc(search_, nullptr, &top, nullptr, &p);
      if (!std::isfinite(top) || top <= 0.0) break;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          search_.at<float>((p.y + dy + H) % H, (p.x + dx + W) % W) = -std::numeric_limits<float>::infinity();
        }
      }
      const cv::Point wrapped(p.x > W / 2 ? p.x - W : p.x, p.y > H / 2 ? p.y - H : p.y);
      const double fit = agreement(*bytes[0], *bytes[1], wrapped, params_.match_tolerance, scratch_);
      if (fit > best) {
        best = fit;
        best_shift = cv::Point2d(wrapped.x + subpixel(at(p.x - 1, p.y), at(p.x, p.y), at(p.x + 1, p.y)),
                                 wrapped.y + subpixel(at(p.x, p.y - 1), at(p.x, p.y), at(p.x, p.y + 1)));
      }
    }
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

void ViewShiftEstimator::forget_frame() { has_previous_ = false; }

void ViewShiftEstimator::reset() {
  forget_frame();
  sum_sq_.setZero();
  sum_qq_.setZero();
  pairs_ = 0;
  last_shift_ = {};
  last_agreement_ = 0.0;
}

}  // namespace sensorimotor
