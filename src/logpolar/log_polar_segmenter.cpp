#include "two_level_split_impl.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/logpolar/log_polar_segmenter.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

namespace sensorimotor {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// A channel whose variance over the window is below this (grey levels²) has no structure.
constexpr double kFlatVariance = 0.25;

}  // namespace

void LogPolarSegmenter::Params::validate() const {
  constexpr const char* fn = "LogPolarSegmenter::Params";
  if (!(radius > 1.0) || !std::isfinite(radius)) check::fail(fn, "radius", "must be > 1 and finite", check::to_text(radius));
  check::at_least(rho_bins, 4, fn, "rho_bins");
  check::at_least(theta_bins, 8, fn, "theta_bins");
  if (smoothing < 0 || 2 * smoothing >= theta_bins) {
    check::fail(fn, "smoothing", "must be in [0, theta_bins / 2)", std::to_string(smoothing));
  }
}

LogPolarSegmenter::LogPolarSegmenter() : LogPolarSegmenter(Params()) {}

LogPolarSegmenter::LogPolarSegmenter(const Params& params) : params_(params) {
  params_.validate();
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  xi_step_ = std::log(params_.radius) / nr;  // eq. (4): ξ = ln r on a uniform grid
  grid_.resize(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nt));
  cos_.resize(static_cast<std::size_t>(nt));
  sin_.resize(static_cast<std::size_t>(nt));
  for (int j = 0; j < nt; ++j) {
    const double theta = kTwoPi * j / nt;  // eq. (5)
    cos_[static_cast<std::size_t>(j)] = std::cos(theta);
    sin_[static_cast<std::size_t>(j)] = std::sin(theta);
    for (int i = 0; i < nr; ++i) {
      const double r = std::exp(i * xi_step_);
      const double ox = r * cos_[static_cast<std::size_t>(j)];
      const double oy = r * sin_[static_cast<std::size_t>(j)];
      Sample& s = grid_[static_cast<std::size_t>(j) * nr + i];
      s.dx = static_cast<int>(std::floor(ox));
      s.dy = static_cast<int>(std::floor(oy));
      s.fx = static_cast<float>(ox - s.dx);
      s.fy = static_cast<float>(oy - s.dy);
    }
  }
  planes_.resize(static_cast<std::size_t>(kOpponentChannels) * grid_.size());
  row_.resize(static_cast<std::size_t>(nr));
  errors_.resize(static_cast<std::size_t>(kOpponentChannels) * nt);
  totals_.resize(errors_.size());
  splits_.resize(errors_.size());
  u_.resize(static_cast<std::size_t>(nt));
  u_smooth_.resize(static_cast<std::size_t>(nt));
  edges_.resize(static_cast<std::size_t>(nt));
  order_.resize(static_cast<std::size_t>(nt));
  active_.reserve(static_cast<std::size_t>(nt));
  crossings_.reserve(static_cast<std::size_t>(nt));
  blob_.border_radius.resize(static_cast<std::size_t>(nt));
  blob_.border_bins.resize(static_cast<std::size_t>(nt));
  blob_.valid_bins.resize(static_cast<std::size_t>(nt));
  blob_.logpolar.create(nt, nr, CV_8UC3);
  blob_.channel_logpolar.create(nt, nr, CV_32FC1);
}

const LogPolarBlob& LogPolarSegmenter::segment(const cv::Mat& frame, cv::Point2d centre) {
  constexpr const char* fn = "LogPolarSegmenter::segment";
  check::image_type(frame, CV_8UC3, fn, "frame");
  check::finite(centre.x, fn, "centre.x");
  check::finite(centre.y, fn, "centre.y");
  check::point_inside(centre, frame.size(), fn, "centre");
  blob_.centre = cv::Point(std::min(frame.cols - 1, static_cast<int>(std::lround(centre.x))),
                           std::min(frame.rows - 1, static_cast<int>(std::lround(centre.y))));
  sample(frame);
  split_channels();
  rasterise(frame);
  return blob_;
}

// Bilinear samples of the window on the grid, the display image and the five channels.
void LogPolarSegmenter::sample(const cv::Mat& frame) {
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  const int w = frame.cols, h = frame.rows;
  const int cx = blob_.centre.x, cy = blob_.centre.y;
  const std::size_t plane = grid_.size();
  const std::size_t step = frame.step[0];
  for (int j = 0; j < nt; ++j) {
    std::uint8_t* display = blob_.logpolar.ptr<std::uint8_t>(j);
    int valid = 0;
    for (int i = 0; i < nr; ++i) {
      const Sample& s = grid_[static_cast<std::size_t>(j) * nr + i];
      const int x0 = cx + s.dx, y0 = cy + s.dy;
      // The sample point must lie within the pixel centres [0, w − 1] × [0, h − 1]; along a
      // ray from an inside centre the valid samples are a prefix.
      if (x0 < 0 || y0 < 0 || x0 + (s.fx > 0.0f) > w - 1 || y0 + (s.fy > 0.0f) > h - 1) break;
      const int x1 = s.fx > 0.0f ? x0 + 1 : x0;
      const int y1 = s.fy > 0.0f ? y0 + 1 : y0;
      const std::uint8_t* r0 = frame.data + static_cast<std::size_t>(y0) * step;
      const std::uint8_t* r1 = frame.data + static_cast<std::size_t>(y1) * step;
      const float w11 = s.fx * s.fy, w10 = s.fx - w11, w01 = s.fy - w11, w00 = 1.0f - s.fx - s.fy + w11;
      float bgr[3];
      for (int c = 0; c < 3; ++c) {
        bgr[c] = w00 * r0[3 * x0 + c] + w10 * r0[3 * x1 + c] + w01 * r1[3 * x0 + c] + w11 * r1[3 * x1 + c];
        display[3 * i + c] = static_cast<std::uint8_t>(bgr[c] + 0.5f);
      }
      const OpponentValues v = opponent(bgr[2], bgr[1], bgr[0], params_.rectify);
      const std::size_t at = static_cast<std::size_t>(j) * nr + i;
      for (int c = 0; c < kOpponentChannels; ++c) planes_[c * plane + at] = v[static_cast<std::size_t>(c)];
      valid = i + 1;
    }
    if (valid < nr) std::memset(display + 3 * valid, 0, static_cast<std::size_t>(3 * (nr - valid)));
    blob_.valid_bins[static_cast<std::size_t>(j)] = valid;
  }
}

// eq. (6)–(7) on every row of every channel; the least-error channel's border, smoothed.
void LogPolarSegmenter::split_channels() {
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  const std::size_t plane = grid_.size();
  std::size_t samples = 0;
  for (int j = 0; j < nt; ++j) samples += static_cast<std::size_t>(blob_.valid_bins[static_cast<std::size_t>(j)]);
  for (int c = 0; c < kOpponentChannels; ++c) {
    double error = 0.0, total = 0.0;
    for (int j = 0; j < nt; ++j) {
      const int n = blob_.valid_bins[static_cast<std::size_t>(j)];
      const std::size_t at = static_cast<std::size_t>(c) * nt + j;
      if (n < 2) {
        splits_[at] = n;
        errors_[at] = totals_[at] = 0.0;
        continue;
      }
      const float* v = &planes_[c * plane + static_cast<std::size_t>(j) * nr];
      for (int i = 0; i < n; ++i) row_[static_cast<std::size_t>(i)] = v[i];
      const TwoLevelSplit s = detail::split_row(row_.data(), n);
      splits_[at] = s.last_inner + 1;
      errors_[at] = s.error;
      totals_[at] = s.total;
      error += s.error;
      total += s.total;
    }
    blob_.channel_errors[static_cast<std::size_t>(c)] =
        total > kFlatVariance * static_cast<double>(samples) ? error / total : 1.0;
  }
  // The least error wins; ties go to I, the channel of objects without a particular colour.
  int best = static_cast<int>(OpponentChannel::I);
  for (int c = 0; c < static_cast<int>(OpponentChannel::I); ++c) {
    if (blob_.channel_errors[static_cast<std::size_t>(c)] < blob_.channel_errors[static_cast<std::size_t>(best)]) best = c;
  }
  blob_.channel = static_cast<OpponentChannel>(best);
  blob_.error = blob_.channel_errors[static_cast<std::size_t>(best)];
  std::memcpy(blob_.channel_logpolar.ptr<float>(0), &planes_[static_cast<std::size_t>(best) * plane], plane * sizeof(float));

  // Border in bin units: between the last inner bin k and k + 1, u = k + 0.5 (ξ_s = u · step).
  for (int j = 0; j < nt; ++j) {
    const int inner = splits_[static_cast<std::size_t>(best) * nt + j];
    blob_.border_bins[static_cast<std::size_t>(j)] = inner;
    u_[static_cast<std::size_t>(j)] = inner - 0.5;
  }
  // Local circular averaging of ξ_s(θ), clamped to each row's samples.
  const int s = params_.smoothing;
  for (int j = 0; j < nt; ++j) {
    double sum = 0.0;
    for (int d = -s; d <= s; ++d) sum += u_[static_cast<std::size_t>((j + d + nt) % nt)];
    const double hi = blob_.valid_bins[static_cast<std::size_t>(j)] - 0.5;
    u_smooth_[static_cast<std::size_t>(j)] = std::clamp(sum / (2 * s + 1), -0.5, std::max(-0.5, hi));
    blob_.border_radius[static_cast<std::size_t>(j)] = std::exp(u_smooth_[static_cast<std::size_t>(j)] * xi_step_);
  }
}

// The star-shaped polygon of the border → mask (even-odd scanline fill at pixel centres),
// bounding box, area and I_b.
void LogPolarSegmenter::rasterise(const cv::Mat& frame) {
  const int nt = params_.theta_bins;
  const int w = frame.cols, h = frame.rows;
  if (blob_.mask.size() != frame.size() || blob_.mask.type() != CV_8UC1) {
    blob_.mask.create(frame.size(), CV_8UC1);
    blob_.mask.setTo(0);
    crop_.create(frame.size(), CV_8UC3);
    cleared_ = cv::Rect();
  } else if (!cleared_.empty()) {
    blob_.mask(cleared_).setTo(0);
  }

  const double cx = blob_.centre.x, cy = blob_.centre.y;
  for (int j = 0; j < nt; ++j) {
    const int k = (j + 1) % nt;
    const double rj = blob_.border_radius[static_cast<std::size_t>(j)];
    const double rk = blob_.border_radius[static_cast<std::size_t>(k)];
    Edge& e = edges_[static_cast<std::size_t>(j)];
    e.x0 = cx + rj * cos_[static_cast<std::size_t>(j)];
    e.y0 = cy + rj * sin_[static_cast<std::size_t>(j)];
    e.x1 = cx + rk * cos_[static_cast<std::size_t>(k)];
    e.y1 = cy + rk * sin_[static_cast<std::size_t>(k)];
    e.y_first = static_cast<int>(std::ceil(std::min(e.y0, e.y1)));
    e.y_end = static_cast<int>(std::ceil(std::max(e.y0, e.y1)));  // horizontal edges: empty
    order_[static_cast<std::size_t>(j)] = j;
  }
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    return edges_[static_cast<std::size_t>(a)].y_first < edges_[static_cast<std::size_t>(b)].y_first;
  });
  int y_lo = h, y_hi = -1, x_lo = w, x_hi = -1, area = 0;
  active_.clear();
  std::size_t next = 0;
  const int y_start = std::max(0, edges_[static_cast<std::size_t>(order_[0])].y_first);
  int y_stop = 0;
  for (const Edge& e : edges_) y_stop = std::max(y_stop, e.y_end);
  y_stop = std::min(h, y_stop);
  for (int y = y_start; y < y_stop; ++y) {
    while (next < order_.size() && edges_[static_cast<std::size_t>(order_[next])].y_first <= y) {
      active_.push_back(order_[next++]);
    }
    active_.erase(std::remove_if(active_.begin(), active_.end(),
                                 [this, y](int e) { return edges_[static_cast<std::size_t>(e)].y_end <= y; }),
                  active_.end());
    crossings_.clear();
    for (const int a : active_) {
      const Edge& e = edges_[static_cast<std::size_t>(a)];
      crossings_.push_back(e.x0 + (y - e.y0) * (e.x1 - e.x0) / (e.y1 - e.y0));
    }
    std::sort(crossings_.begin(), crossings_.end());
    std::uint8_t* row = blob_.mask.ptr<std::uint8_t>(y);
    for (std::size_t p = 0; p + 1 < crossings_.size(); p += 2) {
      const int xa = std::max(0, static_cast<int>(std::ceil(crossings_[p])));
      const int xb = std::min(w, static_cast<int>(std::ceil(crossings_[p + 1])));
      if (xa >= xb) continue;
      std::memset(row + xa, 255, static_cast<std::size_t>(xb - xa));
      area += xb - xa;
      x_lo = std::min(x_lo, xa);
      x_hi = std::max(x_hi, xb - 1);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  blob_.area = area;
  blob_.bbox = area > 0 ? cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1) : cv::Rect();
  cleared_ = blob_.bbox;
  // I_b: the frame inside the box, black outside the mask, in a buffer reused between calls.
  blob_.image = crop_(cv::Rect(0, 0, blob_.bbox.width, blob_.bbox.height));
  if (area > 0) {
    blob_.image.setTo(0);
    frame(blob_.bbox).copyTo(blob_.image, blob_.mask(blob_.bbox));
  }
}

}  // namespace sensorimotor
