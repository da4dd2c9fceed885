#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/logpolar/log_polar_segmenter.hpp>
#include <sensorimotor/logpolar/two_level_split.hpp>

#include "sample_kernel.hpp"

#include <opencv2/core/hal/intrin.hpp>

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
// Most grid samples n_ρ · n_θ (a 1024 × 1024 grid).
constexpr long long kMaxGridSamples = 1LL << 20;

}  // namespace

void LogPolarSegmenter::Params::validate() const {
  constexpr const char* fn = "LogPolarSegmenter::Params";
  if (!(radius > 1.0) || !std::isfinite(radius)) check::fail(fn, "radius", "must be > 1 and finite", check::to_text(radius));
  if (radius > 16000.0) check::fail(fn, "radius", "must be <= 16000", check::to_text(radius));
  check::at_least(rho_bins, 4, fn, "rho_bins");
  check::at_least(theta_bins, 8, fn, "theta_bins");
  if (static_cast<long long>(rho_bins) * theta_bins > kMaxGridSamples) {  // the taps and planes stay < 100 MB
    check::fail(fn, "rho_bins * theta_bins", "must be <= " + std::to_string(kMaxGridSamples),
                std::to_string(static_cast<long long>(rho_bins) * theta_bins));
  }
  if (smoothing < 0 || 2LL * smoothing >= theta_bins) {
    check::fail(fn, "smoothing", "must be in [0, theta_bins / 2)", std::to_string(smoothing));
  }
}

LogPolarSegmenter::LogPolarSegmenter() : LogPolarSegmenter(Params()) {}

LogPolarSegmenter::LogPolarSegmenter(const Params& params) : LogPolarSegmenter(params, detail::fastest_row_split()) {}

LogPolarSegmenter::LogPolarSegmenter(const Params& params, detail::RowSplitPath path) : params_(params), path_(path) {
  params_.validate();
  if (!detail::row_split_available(path_)) {
    check::fail("LogPolarSegmenter", "path", "must be compiled into this build and supported by this CPU",
                std::to_string(static_cast<int>(path_)));
  }
  avx2_sampler_ = path_ != detail::RowSplitPath::baseline && detail::avx2_sampler_available();
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  stride_ = (nt + detail::kRowSplitBlock - 1) / detail::kRowSplitBlock * detail::kRowSplitBlock;
  const auto cells = static_cast<std::size_t>(nr) * static_cast<std::size_t>(stride_);
  xi_step_ = std::log(params_.radius) / nr;  // eq. (4): ξ = ln r on a uniform grid
  taps_.resize(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nt));
  reach_.resize(taps_.size());
  cos_.resize(static_cast<std::size_t>(nt));
  sin_.resize(static_cast<std::size_t>(nt));
  if (avx2_sampler_) {
    for (auto* v : {&avx2_offset_, &avx2_bottom_, &avx2_right_, &avx2_w_top_, &avx2_w_bottom_}) v->assign(cells, 0);
    avx2_valid_.assign(static_cast<std::size_t>(stride_), 0);
  }
  for (int j = 0; j < nt; ++j) {
    const double theta = kTwoPi * j / nt;  // eq. (5)
    cos_[static_cast<std::size_t>(j)] = std::cos(theta);
    sin_[static_cast<std::size_t>(j)] = std::sin(theta);
    for (int i = 0; i < nr; ++i) {
      const double r = std::exp(i * xi_step_);
      const double ox = r * cos_[static_cast<std::size_t>(j)];
      const double oy = r * sin_[static_cast<std::size_t>(j)];
      const int dx = static_cast<int>(std::floor(ox));
      const int dy = static_cast<int>(std::floor(oy));
      const int fx = static_cast<int>(std::lround((ox - dx) * 32.0));  // 5 bits each, as cv::remap
      const int fy = static_cast<int>(std::lround((oy - dy) * 32.0));
      Tap& t = taps_[static_cast<std::size_t>(i) * nt + j];
      for (int c = 0; c < 3; ++c) {
        t.hx[c] = static_cast<std::int16_t>(32 - fx);
        t.hx[3 + c] = static_cast<std::int16_t>(fx);
      }
      t.hx[6] = t.hx[7] = 0;
      t.wy = (32 - fy) | (fy << 16);
      t.right = fx > 0 ? 3 : 0;
      t.offset = 0;
      t.below = 0;
      if (avx2_sampler_) {
        const std::size_t k = static_cast<std::size_t>(i) * static_cast<std::size_t>(stride_) + static_cast<std::size_t>(j);
        avx2_right_[k] = t.right;
        avx2_w_top_[k] = (32 - fx) * (32 - fy) | (fx * (32 - fy)) << 16;
        avx2_w_bottom_[k] = (32 - fx) * fy | (fx * fy) << 16;
      }
      Reach& q = reach_[static_cast<std::size_t>(i) * nt + j];
      q.dx = static_cast<std::int16_t>(dx);
      q.dy = static_cast<std::int16_t>(dy);
      q.x_need = static_cast<std::int16_t>(dx + (fx > 0 ? 1 : 0));
      q.y_need = static_cast<std::int16_t>(dy + (fy > 0 ? 1 : 0));
    }
  }
  if (!avx2_sampler_) colour_.assign(3 * cells, 0);  // (the AVX2 sampler writes the channels directly)
  planes_.assign(static_cast<std::size_t>(kOpponentChannels) * cells, 0.0f);
  weights_.resize(static_cast<std::size_t>(nr));
  for (int k = 0; k + 1 < nr; ++k) {
    weights_[static_cast<std::size_t>(k)] =
        static_cast<float>(nr / (static_cast<double>(k + 1) * static_cast<double>(nr - 1 - k)));
  }
  for (auto* v : {&mean_, &total_, &gain_}) v->resize(static_cast<std::size_t>(stride_));
  best_k_.resize(static_cast<std::size_t>(stride_));
  row_.resize(static_cast<std::size_t>(nr));
  errors_.resize(static_cast<std::size_t>(kOpponentChannels) * nt);
  totals_.resize(errors_.size());
  splits_.resize(errors_.size());
  u_.resize(static_cast<std::size_t>(nt));
  u_smooth_.resize(static_cast<std::size_t>(nt));
  radius_steps_ = 2 * (2 * params_.smoothing + 1);
  radius_table_.resize(static_cast<std::size_t>(nr * radius_steps_ + 1));
  for (std::size_t q = 0; q < radius_table_.size(); ++q) {
    radius_table_[q] = std::exp((static_cast<double>(q) / radius_steps_ - 0.5) * xi_step_);
  }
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
  // A frame whose pixels live in the buffers segment() writes (the last blob's logpolar or
  // image) would change under the sampling: it is copied first (only then is there an allocation).
  const auto in_buffer = [&frame](const cv::Mat& buffer) {
    return !buffer.empty() && frame.datastart < buffer.dataend && buffer.datastart < frame.dataend;
  };
  cv::Mat own;
  if (in_buffer(blob_.logpolar) || in_buffer(crop_)) frame.copyTo(own);
  const cv::Mat& input = own.empty() ? frame : own;
  sample(input);
  split_channels();
  rasterise(input);
  return blob_;
}

// Bilinear samples of the window on the grid (5-bit weights), the display image and the
// five channels.
void LogPolarSegmenter::sample(const cv::Mat& frame) {
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  const int cx = blob_.centre.x, cy = blob_.centre.y;
  const std::size_t cells = static_cast<std::size_t>(nr) * static_cast<std::size_t>(stride_);
  if (frame.step[0] != step_) {
    step_ = frame.step[0];
    const auto step = static_cast<std::int32_t>(step_);
    for (std::size_t k = 0; k < taps_.size(); ++k) {
      const Reach& q = reach_[k];
      taps_[k].offset = q.dy * step + 3 * q.dx;
      taps_[k].below = q.y_need > q.dy ? step : 0;  // no weight below: read the top row twice
      if (avx2_sampler_) {
        const std::size_t at = k / static_cast<std::size_t>(nt) * static_cast<std::size_t>(stride_) + k % static_cast<std::size_t>(nt);
        avx2_offset_[at] = taps_[k].offset;
        avx2_bottom_[at] = taps_[k].offset + taps_[k].below;
      }
    }
  }
  // A sample reads the pixels c + (dx, dy) … c + (x_need, y_need); they must lie in the frame.
  // Along a ray both move monotonically outward, so the valid samples are a prefix, found by
  // bisection.
  const int x_lo = -cx, x_hi = frame.cols - 1 - cx, y_lo = -cy, y_hi = frame.rows - 1 - cy;
  auto inside = [&](const Reach& q) { return q.dx >= x_lo && q.dy >= y_lo && q.x_need <= x_hi && q.y_need <= y_hi; };
  const std::uint8_t* origin = frame.data + static_cast<std::size_t>(cy) * step_ + 3 * static_cast<std::size_t>(cx);
  const std::uint8_t* end = frame.data + static_cast<std::size_t>(frame.rows - 1) * step_ + 3 * static_cast<std::size_t>(frame.cols);
  for (int j = 0; j < nt; ++j) {
    auto reach = [&](int i) -> const Reach& { return reach_[static_cast<std::size_t>(i) * nt + j]; };
    int valid = nr;
    if (!inside(reach(nr - 1))) {
      int lo = 0, hi = nr - 1;  // reach(hi) is outside; find the first outside
      if (!inside(reach(0))) {
        hi = 0;
      } else {
        while (hi - lo > 1) {
          const int mid = (lo + hi) / 2;
          (inside(reach(mid)) ? lo : hi) = mid;
        }
      }
      valid = hi;
    }
    blob_.valid_bins[static_cast<std::size_t>(j)] = valid;
  }
  // Bin by bin, ray by ray: the colour planes are written in order.
  std::uint8_t* display = blob_.logpolar.data;
  const std::size_t display_row = blob_.logpolar.step[0];
  if (avx2_sampler_) {
    std::copy(blob_.valid_bins.begin(), blob_.valid_bins.end(), avx2_valid_.begin());
    detail::Avx2SampleArgs a{};
    a.origin = origin;
    a.limit = end - origin - 8;
    a.rho_bins = nr;
    a.theta_bins = nt;
    a.stride = stride_;
    a.offset = avx2_offset_.data();
    a.bottom = avx2_bottom_.data();
    a.right = avx2_right_.data();
    a.w_top = avx2_w_top_.data();
    a.w_bottom = avx2_w_bottom_.data();
    a.valid = avx2_valid_.data();
    for (int c = 0; c < kOpponentChannels; ++c) a.planes[c] = &planes_[static_cast<std::size_t>(c) * cells];
    a.rectify = params_.rectify;
    a.display = display;
    a.display_row = display_row;
    detail::sample_avx2(a);  // and the channels
    return;
  }
  std::uint16_t* b = colour_.data();
  std::uint16_t* g = b + cells;
  std::uint16_t* r = g + cells;
  for (int i = 0; i < nr; ++i) {
    const Tap* bin = &taps_[static_cast<std::size_t>(i) * nt];
    std::uint16_t* bi = b + static_cast<std::size_t>(i) * stride_;
    std::uint16_t* gi = g + static_cast<std::size_t>(i) * stride_;
    std::uint16_t* ri = r + static_cast<std::size_t>(i) * stride_;
    for (int j = 0; j < nt; ++j) {
      const int valid = blob_.valid_bins[static_cast<std::size_t>(j)];
      std::uint8_t* out = display + static_cast<std::size_t>(j) * display_row + 3 * static_cast<std::size_t>(i);
      if (i >= valid) {
        bi[j] = gi[j] = ri[j] = 0;
        out[0] = out[1] = out[2] = 0;
        continue;
      }
      const Tap& t = bin[j];
      const std::uint8_t* p00 = origin + t.offset;
      const std::uint8_t* p10 = p00 + t.below;
#if CV_SIMD128
      // b, g, r of both pixels of a row in one register: horizontal blend by 16-bit products,
      // vertical blend of the two rows by a dot product. Reads 8 bytes per row, so not at the
      // end of the frame, and writes 4 display bytes, so not for the last sample of a ray.
      if (p10 + 8 <= end && i + 1 < valid) {
        cv::v_uint16x8 top, bottom;
        cv::v_expand(cv::v_load_halves(p00, p10), top, bottom);
        const cv::v_uint16x8 hx = cv::v_reinterpret_as_u16(cv::v_load(t.hx));
        const cv::v_uint16x8 h0 = cv::v_mul_wrap(top, hx), h1 = cv::v_mul_wrap(bottom, hx);
        const cv::v_uint16x8 row0 = h0 + cv::v_rotate_right<3>(h0);  // ≤ 255 · 32
        const cv::v_uint16x8 row1 = h1 + cv::v_rotate_right<3>(h1);
        cv::v_uint16x8 pairs, unused;
        cv::v_zip(row0, row1, pairs, unused);
        const cv::v_int32x4 v = cv::v_dotprod(cv::v_reinterpret_as_s16(pairs),
                                              cv::v_reinterpret_as_s16(cv::v_setall_s32(t.wy)));  // × 1024
        const cv::v_int32x4 fine = (v + cv::v_setall_s32(16)) >> 5;       // grey levels × 32
        const cv::v_int32x4 coarse = (v + cv::v_setall_s32(512)) >> 10;  // grey levels
        // Both fit 16 signed bits: the native signed packs suffice.
        const cv::v_uint16x8 f16 = cv::v_reinterpret_as_u16(cv::v_pack(fine, fine));
        bi[j] = cv::v_extract_n<0>(f16);
        gi[j] = cv::v_extract_n<1>(f16);
        ri[j] = cv::v_extract_n<2>(f16);
        const cv::v_int16x8 c16 = cv::v_pack(coarse, coarse);
        const unsigned bytes = cv::v_reinterpret_as_u32(cv::v_pack_u(c16, c16)).get0();
        std::memcpy(out, &bytes, 4);
        continue;
      }
#endif
      const int fx = t.hx[3], gx = t.hx[0], fy = t.wy >> 16, gy = t.wy & 0xFFFF;
      const int w00 = gx * gy, w01 = fx * gy, w10 = gx * fy, w11 = fx * fy;
      const int rt = t.right;
      const int vb = w00 * p00[0] + w01 * p00[rt] + w10 * p10[0] + w11 * p10[rt];
      const int vg = w00 * p00[1] + w01 * p00[rt + 1] + w10 * p10[1] + w11 * p10[rt + 1];
      const int vr = w00 * p00[2] + w01 * p00[rt + 2] + w10 * p10[2] + w11 * p10[rt + 2];
      out[0] = static_cast<std::uint8_t>((vb + 512) >> 10);
      out[1] = static_cast<std::uint8_t>((vg + 512) >> 10);
      out[2] = static_cast<std::uint8_t>((vr + 512) >> 10);
      bi[j] = static_cast<std::uint16_t>((vb + 16) >> 5);  // grey levels × 32
      gi[j] = static_cast<std::uint16_t>((vg + 16) >> 5);
      ri[j] = static_cast<std::uint16_t>((vr + 16) >> 5);
    }
  }

  // The channels (opponent()) over the contiguous planes.
  float* out[kOpponentChannels];
  for (int c = 0; c < kOpponentChannels; ++c) out[c] = &planes_[static_cast<std::size_t>(c) * cells];
  std::size_t k = 0;
#if CV_SIMD128
  const cv::v_float32x4 scale = cv::v_setall_f32(1.0f / 32.0f), half = cv::v_setall_f32(0.5f),
                        third = cv::v_setall_f32(1.0f / 3.0f), zero = cv::v_setzero_f32();
  const bool rectify = params_.rectify;
  for (; k + 8 <= cells; k += 8) {
    cv::v_uint32x4 b0, b1, g0, g1, r0, r1;
    cv::v_expand(cv::v_load(b + k), b0, b1);
    cv::v_expand(cv::v_load(g + k), g0, g1);
    cv::v_expand(cv::v_load(r + k), r0, r1);
    const cv::v_uint32x4 bs[2] = {b0, b1}, gs[2] = {g0, g1}, rs[2] = {r0, r1};
    for (int h = 0; h < 2; ++h) {
      const cv::v_float32x4 vb = cv::v_cvt_f32(cv::v_reinterpret_as_s32(bs[h])) * scale;
      const cv::v_float32x4 vg = cv::v_cvt_f32(cv::v_reinterpret_as_s32(gs[h])) * scale;
      const cv::v_float32x4 vr = cv::v_cvt_f32(cv::v_reinterpret_as_s32(rs[h])) * scale;
      cv::v_float32x4 ch[4] = {vr - (vg + vb) * half, vg - (vb + vr) * half, vb - (vr + vg) * half,
                               (vr + vg) * half - cv::v_abs(vr - vg) * half - vb};
      for (int c = 0; c < 4; ++c) {
        if (rectify) ch[c] = cv::v_max(ch[c], zero);
        cv::v_store(out[c] + k + 4 * h, ch[c]);
      }
      cv::v_store(out[4] + k + 4 * h, (vr + vg + vb) * third);
    }
  }
#endif
  for (; k < cells; ++k) {
    const OpponentValues v = detail::opponent_unchecked(r[k] / 32.0f, g[k] / 32.0f, b[k] / 32.0f, params_.rectify);
    for (int c = 0; c < kOpponentChannels; ++c) out[c][k] = v[static_cast<std::size_t>(c)];
  }
}

// Mean of channel plane `v` over the inner bins of every row (its splits) against the mean
// over the outer bins.
bool LogPolarSegmenter::inner_carries_colour(const float* v, int channel) {
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  const int* split = &splits_[static_cast<std::size_t>(channel) * nt];
  const int* valid = blob_.valid_bins.data();
  // Per θ row j: Σ over the inner bins and over all valid bins, accumulated across rows (the
  // loop over j vectorises). For n_ρ <= 1024 the sums are exact, in any order: a colour
  // channel is an integer / 64 of magnitude <= 16320 / 64, and 1024 of them stay below 2^24 / 64.
  float* in_sum = mean_.data();
  float* all_sum = total_.data();
  int* in_end = best_k_.data();
  long inner_n = 0, all_n = 0;
  for (int j = 0; j < nt; ++j) {
    in_end[j] = std::min(split[j], valid[j]);
    in_sum[j] = all_sum[j] = 0.0f;
    inner_n += in_end[j];
    all_n += valid[j];
  }
  int j0 = 0;
#if CV_SIMD128
  for (; j0 + 4 <= nt; j0 += 4) {  // four θ rows at a time, down the bins
    const cv::v_int32x4 in_lim = cv::v_load(in_end + j0), all_lim = cv::v_load(valid + j0);
    cv::v_float32x4 in_acc = cv::v_setzero_f32(), all_acc = in_acc;
    const float* col = v + j0;
    cv::v_int32x4 bin = cv::v_setzero_s32();
    const cv::v_int32x4 one = cv::v_setall_s32(1);
    for (int i = 0; i < nr; ++i, col += stride_, bin += one) {
      const cv::v_float32x4 x = cv::v_load(col);
      in_acc += x & cv::v_reinterpret_as_f32(bin < in_lim);
      all_acc += x & cv::v_reinterpret_as_f32(bin < all_lim);
    }
    cv::v_store(in_sum + j0, in_acc);
    cv::v_store(all_sum + j0, all_acc);
  }
#endif
  for (int i = 0; i < nr; ++i) {  // the remaining rows (bin-major: one ρ bin of every θ row is contiguous)
    const float* row = v + static_cast<std::size_t>(i) * stride_;
    for (int j = j0; j < nt; ++j) {
      in_sum[j] += i < in_end[j] ? row[j] : 0.0f;
      all_sum[j] += i < valid[j] ? row[j] : 0.0f;
    }
  }
  double inner = 0.0, all = 0.0;
  for (int j = 0; j < nt; ++j) {
    inner += in_sum[j];
    all += all_sum[j];
  }
  const long outer_n = all_n - inner_n;
  if (inner_n == 0 || outer_n == 0) return false;
  return inner / static_cast<double>(inner_n) > (all - inner) / static_cast<double>(outer_n);
}

// eq. (6)–(7) on every row of every channel; the least-error channel's border, smoothed.
// Full rows are split together, each sum running across the rows (bin-major planes); rows
// cut by the frame border are split one by one by detail::split_row.
void LogPolarSegmenter::split_channels() {
  const int nr = params_.rho_bins;
  const int nt = params_.theta_bins;
  const int stride = stride_;
  const std::size_t cells = static_cast<std::size_t>(nr) * static_cast<std::size_t>(stride);
  std::size_t samples = 0;
  for (int j = 0; j < nt; ++j) samples += static_cast<std::size_t>(blob_.valid_bins[static_cast<std::size_t>(j)]);
  float* mean = mean_.data();
  float* total = total_.data();
  float* gain = gain_.data();
  std::int32_t* best_k = best_k_.data();
  const float flat = kFlatVariance * static_cast<float>(samples);
  for (int c = 0; c < kOpponentChannels; ++c) {
    const float* v = &planes_[static_cast<std::size_t>(c) * cells];
    // As detail::split_row for every full row at once (rows across SIMD lanes): the mean m
    // and Σ (v − m)².
    detail::row_moments(path_, v, nr, stride, stride, mean, total);
    // Rows cut by the frame border, one by one.
    double error = 0.0, all = 0.0;
    for (int j = 0; j < nt; ++j) {
      const int n = blob_.valid_bins[static_cast<std::size_t>(j)];
      const std::size_t at = static_cast<std::size_t>(c) * nt + j;
      if (n == nr) {
        totals_[at] = std::max(0.0f, total[j]);
      } else if (n < 2) {
        splits_[at] = n;
        errors_[at] = totals_[at] = 0.0;
      } else {
        for (int i = 0; i < n; ++i) row_[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i) * stride + j];
        const TwoLevelSplit sp = detail::split_row(row_.data(), n);
        splits_[at] = sp.last_inner + 1;
        totals_[at] = sp.total;
        errors_[at] = sp.error;
        error += sp.error;
      }
      all += totals_[at];
    }
    // A structureless colour channel cannot win (error 1): its splits are not needed.
    if (c != static_cast<int>(OpponentChannel::I) && !(all > flat)) {
      blob_.channel_errors[static_cast<std::size_t>(c)] = 1.0;
      continue;
    }
    // Then the first maximum of P_k² w_k with P_k = S_k − (k + 1) m, S_k = Σ_{i≤k} v_i.
    detail::row_best_splits(path_, v, nr, stride, stride, mean, weights_.data(), gain, best_k);
    for (int j = 0; j < nt; ++j) {
      if (blob_.valid_bins[static_cast<std::size_t>(j)] != nr) continue;
      const std::size_t at = static_cast<std::size_t>(c) * nt + j;
      splits_[at] = best_k[j] + 1;
      errors_[at] = std::max(0.0, totals_[at] - gain[j]);
      error += errors_[at];
    }
    blob_.channel_errors[static_cast<std::size_t>(c)] = all > flat ? error / all : 1.0;
  }
  // The least error wins; ties go to I, the channel of objects without a particular colour.
  // 000 §III-A: "if the object has a particular color in R, G, B, or Y, it is segmented by
  // this color channel": a colour channel wins only when the inner part (the object at the
  // centre) carries more of its colour than the outer part, else a neutral object next to a
  // coloured patch of background would be cut along the patch (checked lazily, winner first).
  int best = static_cast<int>(OpponentChannel::I);
  for (;;) {
    best = static_cast<int>(OpponentChannel::I);
    for (int c = 0; c < static_cast<int>(OpponentChannel::I); ++c) {
      if (blob_.channel_errors[static_cast<std::size_t>(c)] < blob_.channel_errors[static_cast<std::size_t>(best)]) best = c;
    }
    if (best == static_cast<int>(OpponentChannel::I) ||
        inner_carries_colour(&planes_[static_cast<std::size_t>(best) * cells], best)) {
      break;
    }
    blob_.channel_errors[static_cast<std::size_t>(best)] = 1.0;
  }
  blob_.channel = static_cast<OpponentChannel>(best);
  blob_.error = blob_.channel_errors[static_cast<std::size_t>(best)];
  // The chosen plane (n_ρ × n_θ of stride `stride`) transposed to θ rows × ρ columns.
  const cv::Mat chosen(nr, nt, CV_32FC1, &planes_[static_cast<std::size_t>(best) * cells], static_cast<std::size_t>(stride) * sizeof(float));
  cv::transpose(chosen, blob_.channel_logpolar);

  // Border in bin units: between the last inner bin k and k + 1, u = k + 0.5 (ξ_s = u · step).
  for (int j = 0; j < nt; ++j) {
    const int inner = splits_[static_cast<std::size_t>(best) * nt + j];
    blob_.border_bins[static_cast<std::size_t>(j)] = inner;
    u_[static_cast<std::size_t>(j)] = inner - 0.5;
  }
  // Local circular averaging of ξ_s(θ), clamped to each row's samples.
  const int s = params_.smoothing;
  for (int j = 0; j < nt; ++j) {
    double acc = 0.0;
    for (int d = -s; d <= s; ++d) acc += u_[static_cast<std::size_t>((j + d + nt) % nt)];
    const double hi = blob_.valid_bins[static_cast<std::size_t>(j)] - 0.5;
    u_smooth_[static_cast<std::size_t>(j)] = std::clamp(acc / (2 * s + 1), -0.5, std::max(-0.5, hi));
    // exp on the grid of u: multiples of 1 / (2 (2s + 1)) from −0.5 to n_ρ − 0.5.
    const auto q = static_cast<std::size_t>(std::lround((u_smooth_[static_cast<std::size_t>(j)] + 0.5) * radius_steps_));
    blob_.border_radius[static_cast<std::size_t>(j)] = radius_table_[q];
  }
}

void LogPolarSegmenter::clear_span(int y, int xa, int xb) {
  std::memset(blob_.mask.ptr<std::uint8_t>(y) + xa, 0, static_cast<std::size_t>(xb - xa));
  std::memset(crop_.ptr<std::uint8_t>(y) + 3 * xa, 0, static_cast<std::size_t>(3 * (xb - xa)));
}

// The star-shaped polygon of the border → mask (even-odd scanline fill at pixel centres),
// bounding box, area and I_b.
void LogPolarSegmenter::rasterise(const cv::Mat& frame) {
  const int nt = params_.theta_bins;
  const int w = frame.cols, h = frame.rows;
  // The mask and I_b live in frame-size buffers that are black outside the last blob's box.
  if (blob_.mask.size() != frame.size() || blob_.mask.type() != CV_8UC1) {
    blob_.mask.create(frame.size(), CV_8UC1);
    blob_.mask.setTo(0);
    crop_.create(frame.size(), CV_8UC3);
    crop_.setTo(0);
    spans_.clear();
    spans_.reserve(static_cast<std::size_t>(4 * h));
    new_spans_.reserve(static_cast<std::size_t>(4 * h));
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
  new_spans_.clear();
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
    for (std::size_t p = 0; p + 1 < crossings_.size(); p += 2) {
      const int xa = std::max(0, static_cast<int>(std::ceil(crossings_[p])));
      const int xb = std::min(w, static_cast<int>(std::ceil(crossings_[p + 1])));
      if (xa >= xb) continue;
      new_spans_.push_back({y, xa, xb});
      area += xb - xa;
      x_lo = std::min(x_lo, xa);
      x_hi = std::max(x_hi, xb - 1);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  // The last blob's spans are cleared where the new blob does not cover them (consecutive
  // blobs mostly overlap: far less to clear than the last box), then the new spans written.
  // Both lists are sorted by row, then by x, and disjoint within a row.
  std::size_t n = 0;
  for (const Span& old : spans_) {
    while (n < new_spans_.size() && (new_spans_[n].y < old.y || (new_spans_[n].y == old.y && new_spans_[n].xb <= old.xa))) ++n;
    int x = old.xa;
    for (std::size_t m = n; x < old.xb && m < new_spans_.size() && new_spans_[m].y == old.y && new_spans_[m].xa < old.xb; ++m) {
      if (new_spans_[m].xa > x) clear_span(old.y, x, new_spans_[m].xa);
      x = std::max(x, new_spans_[m].xb);
    }
    if (x < old.xb) clear_span(old.y, x, old.xb);
  }
  for (const Span& sp : new_spans_) {
    std::memset(blob_.mask.ptr<std::uint8_t>(sp.y) + sp.xa, 255, static_cast<std::size_t>(sp.xb - sp.xa));
    std::memcpy(crop_.ptr<std::uint8_t>(sp.y) + 3 * sp.xa, frame.ptr<std::uint8_t>(sp.y) + 3 * sp.xa,
                static_cast<std::size_t>(3 * (sp.xb - sp.xa)));
  }
  std::swap(spans_, new_spans_);
  blob_.area = area;
  blob_.bbox = area > 0 ? cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1) : cv::Rect();
  // I_b: the frame inside the box, black outside the mask (a view of the reused buffer).
  blob_.image = area > 0 ? crop_(blob_.bbox) : crop_(cv::Rect(0, 0, 0, 0));
}

}  // namespace sensorimotor
