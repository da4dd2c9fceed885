#include <sensorimotor/segmentation/snapshot_segmenter.hpp>

#include "kernels.hpp"

#include <sensorimotor/core/validate.hpp>

#include <Eigen/LU>
#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

namespace sensorimotor {
namespace {

constexpr double kLogColourVolume = 16.635532333438686;  // log 256³
constexpr double kPi = 3.14159265358979323846;
constexpr double kMinWeight = 1e-6;
// Params::track_gain: pixels with m_u <= kGainInlier fit eq. (12); g stays in [kMinGain, kMaxGain].
constexpr float kGainInlier = 16.0f;
constexpr double kMinGain = 0.5, kMaxGain = 2.0;

void check_weights(const MixtureWeights& w, const char* fn, const char* name) {
  const std::string n(name);
  for (const auto& [v, field] : {std::pair{w.background, ".background"}, std::pair{w.hand, ".hand"}, std::pair{w.object, ".object"},
                                 std::pair{w.outlier, ".outlier"}}) {
    if (!(v > 0.0 && v < 1.0)) check::fail(fn, n + field, "must be in (0, 1)", check::to_text(v));
  }
  const double total = w.background + w.hand + w.object + w.outlier;
  if (!(std::abs(total - 1.0) <= 1e-6)) check::fail(fn, name, "must sum to 1", check::to_text(total));
}

// Eigen-decomposition of a symmetric 2×2 matrix: λ1 >= λ2 and the unit major axis e1, its
// sign chosen so that e1.x > 0 (or e1.y > 0 when e1.x = 0).
struct Axes {
  double l1 = 0, l2 = 0;
  Eigen::Vector2d e1 = Eigen::Vector2d::UnitX();
};

Axes axes_of(const Eigen::Matrix2d& S) {
  Axes out;
  const double half_trace = 0.5 * (S(0, 0) + S(1, 1));
  const double d = 0.5 * (S(0, 0) - S(1, 1));
  const double r = std::hypot(d, S(0, 1));
  out.l1 = half_trace + r;
  out.l2 = half_trace - r;
  if (r > 0.0) {
    // (cos 2θ, sin 2θ) = (d, S01) / r: e1 = (cos θ, sin θ).
    const double theta = 0.5 * std::atan2(S(0, 1), d);
    out.e1 = Eigen::Vector2d(std::cos(theta), std::sin(theta));
  }
  if (out.e1.x() < 0.0 || (out.e1.x() == 0.0 && out.e1.y() < 0.0)) out.e1 = -out.e1;
  return out;
}

// Σ with its eigenvalues clamped to [lo, hi].
Eigen::Matrix2d clamp_eigenvalues(const Eigen::Matrix2d& S, double lo, double hi) {
  const Axes a = axes_of(S);
  const double l1 = std::clamp(a.l1, lo, hi), l2 = std::clamp(a.l2, lo, hi);
  const Eigen::Vector2d e2(-a.e1.y(), a.e1.x());
  return l1 * a.e1 * a.e1.transpose() + l2 * e2 * e2.transpose();
}

// The pixel at c and the next byte, as floats (B, G, R, next); staged through an aligned
// copy (OpenCV's v_load_expand_q reads the four bytes as one int).
inline cv::v_float32x4 bgrx(const std::uint8_t* c) {
  alignas(4) std::uint8_t bytes[4];
  std::memcpy(bytes, c, 4);
  return cv::v_cvt_f32(cv::v_reinterpret_as_s32(cv::v_load_expand_q(bytes)));
}

// Bilinear sample of a CV_8UC3 image and a CV_32F image of the same size at (x, y), pixels
// outside 0: the general path, for points whose four taps (and the byte after the right ones)
// are not all inside the image.
void sample_border(const cv::Mat& bgr, const cv::Mat& p, double x, double y, float colour[3], float& prob) {
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  colour[0] = colour[1] = colour[2] = 0.0f;
  prob = 0.0f;
  if (!(fx0 >= -1.0 && fy0 >= -1.0 && fx0 < bgr.cols && fy0 < bgr.rows)) return;
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  const float fx = static_cast<float>(x - fx0), fy = static_cast<float>(y - fy0);
  const float w[4] = {(1.0f - fx) * (1.0f - fy), fx * (1.0f - fy), (1.0f - fx) * fy, fx * fy};
  for (int k = 0; k < 4; ++k) {
    const int xx = x0 + (k & 1), yy = y0 + (k >> 1);
    if (xx < 0 || yy < 0 || xx >= bgr.cols || yy >= bgr.rows) continue;
    const std::uint8_t* c = bgr.data + static_cast<std::size_t>(yy) * bgr.step[0] + 3 * static_cast<std::size_t>(xx);
    const float pk = reinterpret_cast<const float*>(p.data + static_cast<std::size_t>(yy) * p.step[0])[xx];
    colour[0] += w[k] * c[0];
    colour[1] += w[k] * c[1];
    colour[2] += w[k] * c[2];
    prob += w[k] * pk;
  }
}

// The window of Fig. 5: pixel (i, j) is the bilinear sample of the frame and of P(Θ_o) at
// ū + (i − (w − 1)/2) e1 + (j − (h − 1)/2) e2 (pixels outside the frame 0), its colour
// weighted by the sampled P and rounded to bytes. Interior points (the four taps and the byte
// after the right ones inside the frame) blend the colour one lane per channel, with the
// arithmetic of the general path.
void warp_window(const cv::Mat& bgr, const cv::Mat& p, const Eigen::Vector2d& mean, const Eigen::Vector2d& e1,
                 const Eigen::Vector2d& e2, cv::Mat& window, cv::Mat& window_probability) {
  const cv::Size win = window.size();
  const double x_end = bgr.cols - 2.0, y_end = bgr.rows - 1.0;
  const std::size_t bgr_step = bgr.step[0], p_step = p.step[0];
  for (int j = 0; j < win.height; ++j) {
    std::uint8_t* wrow = window.ptr<std::uint8_t>(j);
    float* prow = window_probability.ptr<float>(j);
    const double wy = j - 0.5 * (win.height - 1);
    for (int i = 0; i < win.width; ++i) {
      const double wx = i - 0.5 * (win.width - 1);
      const double x = mean.x() + wx * e1.x() + wy * e2.x(), y = mean.y() + wx * e1.y() + wy * e2.y();
      std::uint8_t* out = wrow + 3 * i;
      if (x >= 0.0 && y >= 0.0 && x < x_end && y < y_end) {
        const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);  // floor: x, y >= 0
        const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
        const float w0 = (1.0f - fx) * (1.0f - fy), w1 = fx * (1.0f - fy), w2 = (1.0f - fx) * fy, w3 = fx * fy;
        const std::uint8_t* c0 = bgr.data + static_cast<std::size_t>(y0) * bgr_step + 3 * static_cast<std::size_t>(x0);
        const std::uint8_t* c1 = c0 + bgr_step;
        const float* p0 = reinterpret_cast<const float*>(p.data + static_cast<std::size_t>(y0) * p_step) + x0;
        const float* p1 = reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(p0) + p_step);
        const float prob = w0 * p0[0] + w1 * p0[1] + w2 * p1[0] + w3 * p1[1];
        const cv::v_float32x4 blend = cv::v_setall_f32(w0) * bgrx(c0) + cv::v_setall_f32(w1) * bgrx(c0 + 3) +
                                      cv::v_setall_f32(w2) * bgrx(c1) + cv::v_setall_f32(w3) * bgrx(c1 + 3);
        // saturate_cast<uchar>(colour · P) per lane: round to nearest, saturate to [0, 255].
        const cv::v_int32x4 rounded = cv::v_round(blend * cv::v_setall_f32(prob));
        const cv::v_int16x8 half = cv::v_pack(rounded, rounded);
        alignas(16) std::uint8_t bytes[16];
        cv::v_store_aligned(bytes, cv::v_pack_u(half, half));
        out[0] = bytes[0];
        out[1] = bytes[1];
        out[2] = bytes[2];
        prow[i] = prob;
      } else {
        float colour[3], prob;
        sample_border(bgr, p, x, y, colour, prob);
        prow[i] = prob;
        for (int c = 0; c < 3; ++c) out[c] = cv::saturate_cast<std::uint8_t>(colour[c] * prob);
      }
    }
  }
}

// The buffers and constants of the outline test (SnapshotSegmenter::Params::refine_outline).
struct OutlineArgs {
  const cv::Mat* frame = nullptr;       // raw CV_8UC3
  const cv::Mat* mean = nullptr;        // Ī_u, CV_32FC3
  float gain = 1.0f;                    // g: the background colour is g Ī_u (Params::track_gain)
  const std::vector<float>* taps = nullptr;
  int radius = 4;                       // r of the colour window
  double tolerance = 0.35;              // τ
  float mx = 0, my = 0, a = 0, b = 0, c = 0, inside_q = 0;  // the ellipse test of the E-pass
  std::uint8_t* label = nullptr;        // w × h each
  std::uint8_t* rows = nullptr;
  std::uint8_t* interior = nullptr;
};

// The smoothed colour at (x, y): smooth_bgr's separable taps, rows first, borders replicated.
cv::Vec3f smoothed_at(const cv::Mat& bgr, const std::vector<float>& taps, int x, int y) {
  const int r = static_cast<int>(taps.size()) - 1;
  float out[3] = {0, 0, 0};
  for (int k = -r; k <= r; ++k) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(std::clamp(y + k, 0, bgr.rows - 1));
    float h[3] = {0, 0, 0};
    for (int j = -r; j <= r; ++j) {
      const std::uint8_t* px = row + 3 * std::clamp(x + j, 0, bgr.cols - 1);
      const float w = taps[static_cast<std::size_t>(std::abs(j))];
      for (int ch = 0; ch < 3; ++ch) h[ch] += w * px[ch];
    }
    const float w = taps[static_cast<std::size_t>(std::abs(k))];
    for (int ch = 0; ch < 3; ++ch) out[ch] += w * h[ch];
  }
  return cv::Vec3f(out[0], out[1], out[2]);
}

// The outline test on `probability` (see the class): refuted pixels get 0; returns the mass
// removed, in all and inside the ellipse.
void refine_outline(const OutlineArgs& o, cv::Mat& probability, double& removed, double& removed_inside) {
  removed = removed_inside = 0.0;
  const int w = probability.cols, h = probability.rows;
  const std::size_t ws = static_cast<std::size_t>(w);
  int x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (int y = 0; y < h; ++y) {
    const float* p = probability.ptr<float>(y);
    std::uint8_t* l = o.label + static_cast<std::size_t>(y) * ws;
    for (int x = 0; x < w; ++x) {
      l[x] = p[x] > 0.5f ? 1 : 0;
      if (l[x] != 0) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  if (x1 < 0) return;
  // rows(x, y): L on x − 2 … x + 2 of row y; interior(x, y): rows on y − 2 … y + 2 (beyond
  // the image: outside L). Outside the label's bounding box both are 0.
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* l = o.label + static_cast<std::size_t>(y) * ws;
    std::uint8_t* rw = o.rows + static_cast<std::size_t>(y) * ws;
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t all = x >= 2 && x + 2 < w ? 1 : 0;
      for (int j = -2; j <= 2 && all != 0; ++j) all = l[x + j];
      rw[x] = all;
    }
  }
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* in = o.interior + static_cast<std::size_t>(y) * ws;
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t all = y - 2 >= y0 && y + 2 <= y1 ? 1 : 0;
      for (int k = -2; k <= 2 && all != 0; ++k) all = o.rows[static_cast<std::size_t>(y + k) * ws + static_cast<std::size_t>(x)];
      in[x] = all;
    }
  }
  const int r = o.radius;
  const double tau2 = o.tolerance * o.tolerance;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* l = o.label + static_cast<std::size_t>(y) * ws;
    const std::uint8_t* in = o.interior + static_cast<std::size_t>(y) * ws;
    float* p = probability.ptr<float>(y);
    const float* bg = o.mean->ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      if (l[x] == 0 || in[x] != 0) continue;
      double sum[3] = {0, 0, 0};
      int count = 0;
      for (int yy = std::max(y0, y - r); yy <= std::min(y1, y + r); ++yy) {
        const std::uint8_t* iy = o.interior + static_cast<std::size_t>(yy) * ws;
        const std::uint8_t* cy = o.frame->ptr<std::uint8_t>(yy);
        for (int xx = std::max(x0, x - r); xx <= std::min(x1, x + r); ++xx) {
          if (iy[xx] == 0) continue;
          for (int ch = 0; ch < 3; ++ch) sum[ch] += cy[3 * xx + ch];
          ++count;
        }
      }
      if (count == 0) continue;
      const cv::Vec3f I = smoothed_at(*o.frame, *o.taps, x, y);
      double d[3], e[3], dd = 0.0, ed = 0.0;
      for (int ch = 0; ch < 3; ++ch) {
        const double background = static_cast<double>(o.gain * bg[3 * x + ch]);
        d[ch] = sum[ch] / count - background;
        e[ch] = I[ch] - background;
        dd += d[ch] * d[ch];
        ed += e[ch] * d[ch];
      }
      if (dd < 100.0) continue;
      const double alpha = ed / dd;
      double rho2 = 0.0;
      for (int ch = 0; ch < 3; ++ch) rho2 += (e[ch] - alpha * d[ch]) * (e[ch] - alpha * d[ch]);
      if (!(alpha < 0.5 && rho2 <= tau2 * dd + 100.0)) continue;
      const float dx = static_cast<float>(x) - o.mx, dy = static_cast<float>(y) - o.my;
      const float q = std::fma(std::fma(o.a, dx, 2.0f * o.b * dy), dx, o.c * dy * dy);
      removed += p[x];
      if (q <= o.inside_q) removed_inside += p[x];
      p[x] = 0.0f;
    }
  }
}

}  // namespace

void SnapshotSegmenter::Params::validate() const {
  constexpr const char* fn = "SnapshotSegmenter::Params::validate";
  check_weights(initial_weights, fn, "initial_weights");
  check::in_range(outlier_density, 1e-6, 1e6, fn, "outlier_density");
  if (!(hand_border >= 0.0 && hand_border < 1.0)) check::fail(fn, "hand_border", "must be in [0, 1)", check::to_text(hand_border));
  check::in_range(hand_border_sigma, 0.5, 100.0, fn, "hand_border_sigma");
  check::in_range(outline_radius, 2, 16, fn, "outline_radius");
  check::in_range(outline_tolerance, 0.0, 1.0, fn, "outline_tolerance");
  check::in_range(initial_extent, 0.01, 10.0, fn, "initial_extent");
  check::in_range(track_inflation, 1.0, 10.0, fn, "track_inflation");
  check::in_range(max_iterations, 1, 1000, fn, "max_iterations");
  check::in_range(em_subsample, 1, 4, fn, "em_subsample");
  check::in_range(tolerance, 1e-6, 100.0, fn, "tolerance");
  check::in_range(min_object_mass, 0.0, 1e9, fn, "min_object_mass");
  check::in_range(min_extent, 0.1, 1e4, fn, "min_extent");
  check::in_range(ellipse_scale, 0.1, 10.0, fn, "ellipse_scale");
  if (window_size.width < 8 || window_size.height < 8 || window_size.width > 1024 || window_size.height > 1024) {
    check::fail(fn, "window_size", "must have each side in [8, 1024]", check::to_text(window_size));
  }
}

SnapshotSegmenter::SnapshotSegmenter(BackgroundModel background, ColorGmm hand, const Params& params)
    : params_((params.validate(), params)),
      background_(std::move(background)),
      hand_(std::move(hand)),
      simd_(detail::fastest_segmentation_simd()) {
  constexpr const char* fn = "SnapshotSegmenter";
  if (!background_.frozen()) check::fail(fn, "background", "must be a frozen BackgroundModel", "an unfrozen model");
  if (hand_.empty()) check::fail(fn, "hand", "must be a ColorGmm with components", "an empty model");
  taps_ = detail::gaussian_taps(background_.params().smoothing_sigma);
  hand_constants_.resize(static_cast<std::size_t>(hand_.size()) * detail::kHandFloats);
  for (int k = 0; k < hand_.size(); ++k) {
    float* h = hand_constants_.data() + static_cast<std::size_t>(k) * detail::kHandFloats;
    const ColorGmm::Component& c = hand_.components()[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d& Li = hand_.inverse_factor_[static_cast<std::size_t>(k)];
    for (int i = 0; i < 3; ++i) h[i] = static_cast<float>(c.mean[i]);
    h[3] = static_cast<float>(Li(0, 0));
    h[4] = static_cast<float>(Li(1, 0));
    h[5] = static_cast<float>(Li(1, 1));
    h[6] = static_cast<float>(Li(2, 0));
    h[7] = static_cast<float>(Li(2, 1));
    h[8] = static_cast<float>(Li(2, 2));
    // (1 − β) 256³ ω_k N(·; Ī_k, Σ_k)
    h[9] = static_cast<float>(hand_.log_scale_[static_cast<std::size_t>(k)] + kLogColourVolume + std::log1p(-params_.hand_border));
    border_mean_ += c.weight * c.mean;
  }
  ensure_buffers();
  // The result's buffers, so that the first segment() allocates as little as the others.
  const cv::Size size = background_.size();
  result_.probability.create(size, CV_32FC1);
  result_.window.create(params_.window_size, CV_8UC3);
  result_.window_probability.create(params_.window_size, CV_32FC1);
  if (params_.record_likelihood) result_.negative_log_likelihood.reserve(static_cast<std::size_t>(params_.max_iterations) + 1);
}

void SnapshotSegmenter::ensure_buffers() {
  const cv::Size size = background_.size();
  const int stride = background_.stride_;
  ratios_.create(2 * size.height, stride, CV_32FC1);
  ratios_.setTo(cv::Scalar::all(0));
  const std::size_t floats = detail::smoothing_scratch_floats(stride, static_cast<int>(taps_.size()) - 1) +
                             static_cast<std::size_t>(stride) + static_cast<std::size_t>(stride) / 4 + 1;
  scratch_.create(1, static_cast<int>(floats), CV_32FC1);
  if (params_.em_subsample > 1) {
    const int s = params_.em_subsample;
    grid_width_ = (size.width + s - 1) / s;
    grid_height_ = (size.height + s - 1) / s;
    grid_stride_ = detail::plane_stride(grid_width_);
    grid_.create(2 * grid_height_, grid_stride_, CV_32FC1);
    grid_.setTo(cv::Scalar::all(-1));
  }
  if (params_.refine_outline) {
    const std::size_t pixels = static_cast<std::size_t>(size.area());
    outline_label_.assign(pixels, 0);
    outline_rows_.assign(pixels, 0);
    outline_interior_.assign(pixels, 0);
  }
}

cv::Mat SnapshotSegmenter::background_ratio() const {
  const cv::Size size = background_.size();
  return ratios_(cv::Rect(0, 0, size.width, size.height));
}

cv::Mat SnapshotSegmenter::hand_ratio() const {
  const cv::Size size = background_.size();
  return ratios_(cv::Rect(0, size.height, size.width, size.height));
}

void SnapshotSegmenter::set_simd(detail::SegmentationSimd path) {
  if (!detail::segmentation_simd_available(path)) {
    check::fail("SnapshotSegmenter::set_simd", "path", "must be available on this CPU",
                path == detail::SegmentationSimd::avx2 ? "avx2" : "avx512");
  }
  simd_ = path;
}

void SnapshotSegmenter::reset() {
  have_previous_ = false;
  gain_ = 1.0;
}

void SnapshotSegmenter::responsibilities(const Segmentation& at, cv::Mat& out) const {
  constexpr const char* fn = "SnapshotSegmenter::responsibilities";
  const Eigen::Matrix2d& S = at.covariance;
  const double det = S.determinant();
  if (!at.mean.allFinite() || !S.allFinite() || !(det > 0.0)) {
    check::fail(fn, "at", "must hold a finite mean and a positive definite covariance", "det = " + check::to_text(det));
  }
  check_weights(at.weights, fn, "at.weights");
  const cv::Size size = background_.size();
  out.create(size, CV_32FC4);
  const cv::Mat lb = background_ratio(), lh = hand_ratio();
  const Eigen::Matrix2d inv = S.inverse();
  const double log_k = std::log(static_cast<double>(size.area())) - std::log(2.0 * kPi) - 0.5 * std::log(det);
  const MixtureWeights& w = at.weights;
  const double clamp = detail::kLogClamp;
  for (int y = 0; y < size.height; ++y) {
    const float* b = lb.ptr<float>(y);
    const float* h = lh.ptr<float>(y);
    cv::Vec4f* o = out.ptr<cv::Vec4f>(y);
    for (int x = 0; x < size.width; ++x) {
      if (b[x] < 0.0f) {
        o[x] = cv::Vec4f(0, 0, 0, 0);
        continue;
      }
      const Eigen::Vector2d d(x - at.mean.x(), y - at.mean.y());
      const double ratio_o = std::exp(std::max(log_k - 0.5 * d.dot(inv * d), -clamp));
      const double tb = w.background * b[x], th = w.hand * h[x], to = w.object * ratio_o, tt = w.outlier * params_.outlier_density;
      const double den = tb + th + to + tt;  // eq. (16); eq. (19) below
      o[x] = cv::Vec4f(static_cast<float>(tb / den), static_cast<float>(th / den), static_cast<float>(to / den),
                       static_cast<float>(tt / den));
    }
  }
}

const Segmentation& SnapshotSegmenter::segment(const cv::Mat& frame, const cv::Mat& disparity, const cv::Mat& excluded,
                                               const std::optional<ObjectPrior>& prior) {
  run(frame, disparity, excluded, prior, result_);
  return result_;
}

void SnapshotSegmenter::segment(const cv::Mat& frame, const cv::Mat& disparity, const cv::Mat& excluded,
                                const std::optional<ObjectPrior>& prior, Segmentation& out) {
  run(frame, disparity, excluded, prior, out);
}

void SnapshotSegmenter::run(const cv::Mat& frame, const cv::Mat& disparity, const cv::Mat& excluded,
                            const std::optional<ObjectPrior>& prior, Segmentation& out) {
  constexpr const char* fn = "SnapshotSegmenter::segment";
  const cv::Size size = background_.size();
  check::image_type_size(frame, CV_8UC3, size, fn, "frame");
  if (!disparity.empty()) {
    if (!background_.has_disparity()) {
      check::fail(fn, "disparity", "must be empty for a background model learned without disparity", "a disparity image");
    }
    check::image_type_size(disparity, CV_32FC1, size, fn, "disparity");
  }
  if (!excluded.empty()) check::image_type_size(excluded, CV_8UC1, size, fn, "excluded");
  if (prior) {
    check::finite(prior->mean, fn, "prior.mean");
    if (!(prior->mean.cwiseAbs().maxCoeff() <= 1e6)) {
      check::fail(fn, "prior.mean", "must lie within ±1e6 px", check::to_text(prior->mean.cwiseAbs().maxCoeff()));
    }
    const Eigen::Matrix2d& S = prior->covariance;
    check::finite(S, fn, "prior.covariance");
    if (!(std::abs(S(0, 1) - S(1, 0)) <= 1e-9 * (std::abs(S(0, 0)) + std::abs(S(1, 1))))) {
      check::fail(fn, "prior.covariance", "must be symmetric", check::to_text(S(0, 1)) + " vs " + check::to_text(S(1, 0)));
    }
    const Axes ax = axes_of(S);
    if (!(ax.l2 >= 1e-6 && ax.l1 <= 1e12)) {
      check::fail(fn, "prior.covariance", "must have eigenvalues in [1e-6, 1e12]",
                  "[" + check::to_text(ax.l2) + ", " + check::to_text(ax.l1) + "]");
    }
  }
  if (&out.probability == &frame || &out.probability == &disparity || &out.probability == &excluded) {
    check::fail(fn, "out", "must not hold an input image", "an input");
  }

  // Once per frame: smoothing, ℓ_b and ℓ_h (the paper's constant likelihoods).
  const int stride = background_.stride_;
  const std::size_t plane = static_cast<std::size_t>(size.height) * static_cast<std::size_t>(stride);
  float* scratch = scratch_.ptr<float>();
  detail::RatioArgs ra;
  ra.smooth.bgr = frame.data;
  ra.smooth.bgr_step = frame.step[0];
  ra.smooth.width = size.width;
  ra.smooth.height = size.height;
  ra.smooth.stride = stride;
  ra.smooth.taps = taps_.data();
  ra.smooth.radius = static_cast<int>(taps_.size()) - 1;
  detail::bind_smoothing_scratch(ra.smooth, scratch);
  ra.row_disparity = scratch + detail::smoothing_scratch_floats(stride, ra.smooth.radius);
  ra.row_excluded = reinterpret_cast<std::uint8_t*>(ra.row_disparity + stride);
  ra.background = background_.planes_.ptr<float>();
  ra.plane_floats = plane;
  ra.use_disparity = !disparity.empty();
  if (ra.use_disparity) {
    const double s = background_.params().disparity_sigma;
    ra.disparity = disparity.ptr<float>();
    ra.disparity_step = disparity.step[0];
    ra.disparity_gain = static_cast<float>(1.0 / (2.0 * s * s));
    ra.disparity_log = static_cast<float>(std::log(background_.params().disparity_range) - 0.5 * std::log(2.0 * kPi * s * s));
  }
  if (!excluded.empty()) {
    ra.excluded = excluded.data;
    ra.excluded_step = excluded.step[0];
  }
  ra.components = hand_.size();
  ra.hand = hand_constants_.data();
  if (params_.hand_border > 0.0) {
    const double sm2 = params_.hand_border_sigma * params_.hand_border_sigma;
    ra.border = true;
    for (int c = 0; c < 3; ++c) ra.border_mean[c] = static_cast<float>(border_mean_[c]);
    ra.border_gain = static_cast<float>(1.0 / (2.0 * sm2));
    ra.border_scale = static_cast<float>(params_.hand_border * std::exp(kLogColourVolume) / (2.0 * kPi * sm2));
    ra.border_min_length2 = static_cast<float>(sm2);
  }
  ra.gain = static_cast<float>(gain_);
  ra.gain_sums = params_.track_gain;
  ra.gain_inlier = kGainInlier;
  ra.ratio_b = ratios_.ptr<float>();
  ra.ratio_h = ra.ratio_b + plane;
  const int sub = params_.em_subsample;
  if (sub > 1) {  // the grid G_s of the EM iterations (padding ℓ_b = −1)
    ra.grid_step = sub;
    ra.grid_width = grid_width_;
    ra.grid_stride = grid_stride_;
    ra.grid_b = grid_.ptr<float>();
    ra.grid_h = ra.grid_b + static_cast<std::size_t>(grid_height_) * static_cast<std::size_t>(grid_stride_);
  }
  detail::run_ratio_pass(simd_, ra);
  const long long n = ra.valid;
  const double frame_gain = gain_;  // this frame's g (the outline test reads Ī_u at it)
  if (params_.track_gain && ra.gain_count >= std::max(100.0, 0.05 * static_cast<double>(n)) && ra.gain_den > 0.0) {
    gain_ = std::clamp(ra.gain_num / ra.gain_den, kMinGain, kMaxGain);
  }
  const double pixels = static_cast<double>(size.area());

  const bool on_grid = sub > 1 && ra.grid_valid > 0;
  const double grid_area = on_grid ? static_cast<double>(sub) * sub : 1.0;  // pixels a grid pixel stands for
  const long long n_iter = on_grid ? ra.grid_valid : n;

  // Start of the object's Gaussian and the weights.
  Eigen::Vector2d mean((size.width - 1) * 0.5, (size.height - 1) * 0.5);
  Eigen::Matrix2d cov = Eigen::Vector2d(std::pow(params_.initial_extent * size.width, 2), std::pow(params_.initial_extent * size.height, 2))
                            .asDiagonal();
  MixtureWeights w = params_.initial_weights;
  if (params_.track && have_previous_) {
    mean = previous_mean_;
    cov = previous_covariance_ * (params_.track_inflation * params_.track_inflation);
    w = previous_weights_;
  }
  if (prior) {
    mean = prior->mean;
    cov = 0.5 * (prior->covariance + prior->covariance.transpose());
  }
  const double min_var = params_.min_extent * params_.min_extent;
  const double max_var = std::pow(10.0 * std::max(size.width, size.height), 2);
  cov = clamp_eigenvalues(cov, min_var, max_var);

  const auto configure = [&](detail::EmArgs& e, bool grid) {
    if (grid) {
      e.ratio_b = ra.grid_b;
      e.ratio_h = ra.grid_h;
      e.width = grid_width_;
      e.height = grid_height_;
      e.stride = grid_stride_;
      e.step = sub;
    } else {
      e.ratio_b = ra.ratio_b;
      e.ratio_h = ra.ratio_h;
      e.width = size.width;
      e.height = size.height;
      e.stride = stride;
    }
    e.mx = static_cast<float>(mean.x());
    e.my = static_cast<float>(mean.y());
    const double det = cov.determinant();
    e.a = static_cast<float>(cov(1, 1) / det);
    e.b = static_cast<float>(-cov(0, 1) / det);
    e.c = static_cast<float>(cov(0, 0) / det);
    e.log_k = static_cast<float>(std::log(pixels) - std::log(2.0 * kPi) - 0.5 * std::log(det));  // log N p(u | Θ_o) at ū
    e.wb = static_cast<float>(w.background);
    e.wh = static_cast<float>(w.hand);
    e.wo = static_cast<float>(w.object);
    e.wt = static_cast<float>(w.outlier * params_.outlier_density);
    e.likelihood = params_.record_likelihood;
  };
  const double log_uniform = std::log(std::exp(kLogColourVolume) * pixels);  // −log of the uniform density 1 / (256³ N)

  if (params_.record_likelihood) out.negative_log_likelihood.reserve(static_cast<std::size_t>(params_.max_iterations) + 1);
  out.negative_log_likelihood.clear();
  out.iterations = 0;
  out.converged = false;
  bool lost = n == 0;
  for (int it = 0; it < params_.max_iterations && !lost; ++it) {
    detail::EmArgs e;
    configure(e, on_grid);
    detail::run_em_pass(simd_, e);  // E-step, eq. (19)
    if (params_.record_likelihood) {
      out.negative_log_likelihood.push_back(grid_area * (static_cast<double>(n_iter) * log_uniform - e.sum_log));  // eq. (18)
    }
    if (grid_area * e.s0 < std::max(params_.min_object_mass, 1e-9)) {
      lost = true;
      break;
    }
    // M-step, eq. (20)–(21) with the object responsibilities; sums are relative to ū.
    const Eigen::Vector2d shift(e.sx / e.s0, e.sy / e.s0);
    Eigen::Matrix2d next;
    next << e.sxx / e.s0 - shift.x() * shift.x(), e.sxy / e.s0 - shift.x() * shift.y(), e.sxy / e.s0 - shift.x() * shift.y(),
        e.syy / e.s0 - shift.y() * shift.y();
    next = clamp_eigenvalues(next, min_var, max_var);
    MixtureWeights next_w = w;
    if (params_.estimate_weights) {  // eq. (22)
      const double nn = static_cast<double>(n_iter);
      next_w.object = std::max(e.s0 / nn, kMinWeight);
      next_w.background = std::max(e.sb / nn, kMinWeight);
      next_w.hand = std::max(e.sh / nn, kMinWeight);
      next_w.outlier = std::max(1.0 - (e.s0 + e.sb + e.sh) / nn, kMinWeight);
      const double total = next_w.object + next_w.background + next_w.hand + next_w.outlier;
      next_w.object /= total;
      next_w.background /= total;
      next_w.hand /= total;
      next_w.outlier /= total;
    }
    const double moved = shift.norm();
    const double changed = (next - cov).norm();
    const double dw = std::max({std::abs(next_w.object - w.object), std::abs(next_w.background - w.background),
                                std::abs(next_w.hand - w.hand), std::abs(next_w.outlier - w.outlier)});
    mean += shift;
    cov = next;
    w = next_w;
    ++out.iterations;
    if (moved <= params_.tolerance && changed <= 2.0 * params_.tolerance * std::sqrt(axes_of(cov).l1) &&
        (!params_.estimate_weights || dw <= 1e-3)) {
      out.converged = true;
      break;
    }
  }

  // Final E-step at the returned parameters: the probability image and the ellipse's fill.
  out.probability.create(size, CV_32FC1);
  const double k = params_.ellipse_scale;
  detail::EmArgs e;
  configure(e, false);
  e.write = true;
  e.inside_q = static_cast<float>(k * k);
  e.probability = out.probability.ptr<float>();
  e.probability_step = out.probability.step[0];
  if (n > 0) {
    detail::run_em_pass(simd_, e);
    if (params_.record_likelihood) out.negative_log_likelihood.push_back(static_cast<double>(n) * log_uniform - e.sum_log);
    if (params_.refine_outline) {
      OutlineArgs o;
      o.frame = &frame;
      o.mean = &background_.mean();
      o.gain = static_cast<float>(frame_gain);
      o.taps = &taps_;
      o.radius = params_.outline_radius;
      o.tolerance = params_.outline_tolerance;
      o.mx = e.mx;
      o.my = e.my;
      o.a = e.a;
      o.b = e.b;
      o.c = e.c;
      o.inside_q = e.inside_q;
      o.label = outline_label_.data();
      o.rows = outline_rows_.data();
      o.interior = outline_interior_.data();
      double removed = 0.0, removed_inside = 0.0;
      cv::Mat probability = out.probability;
      refine_outline(o, probability, removed, removed_inside);
      e.s0 = std::max(e.s0 - removed, 0.0);
      e.inside_mass = std::max(e.inside_mass - removed_inside, 0.0);
    }
  } else {
    out.probability.setTo(cv::Scalar::all(0));
  }
  out.mean = mean;
  out.covariance = cov;
  out.weights = w;
  out.pixels = n;
  out.object_mass = n > 0 ? e.s0 : 0.0;
  out.found = !lost && out.object_mass >= params_.min_object_mass;
  out.fill = e.inside_count > 0 ? e.inside_mass / e.inside_count : 0.0;

  // The enclosing ellipse and the warp into the constant window (Fig. 5).
  const Axes ax = axes_of(cov);
  const double a = k * std::sqrt(ax.l1), b = k * std::sqrt(std::max(ax.l2, 0.0));
  out.ellipse = cv::RotatedRect(cv::Point2f(static_cast<float>(mean.x()), static_cast<float>(mean.y())),
                                cv::Size2f(static_cast<float>(2 * a), static_cast<float>(2 * b)),
                                static_cast<float>(std::atan2(ax.e1.y(), ax.e1.x()) * 180.0 / kPi));
  const cv::Size win = params_.window_size;
  out.window.create(win, CV_8UC3);
  out.window_probability.create(win, CV_32FC1);
  const double scale = std::min(win.width / (2.0 * a), b > 0.0 ? win.height / (2.0 * b) : win.height / (2.0 * a));
  const Eigen::Vector2d e1 = ax.e1 / scale, e2 = Eigen::Vector2d(-ax.e1.y(), ax.e1.x()) / scale;
  warp_window(frame, out.probability, mean, e1, e2, out.window, out.window_probability);

  // Tracking state for the next frame.
  have_previous_ = out.found;
  if (out.found) {
    previous_mean_ = mean;
    previous_covariance_ = cov;
    previous_weights_ = w;
  }
}

}  // namespace sensorimotor
