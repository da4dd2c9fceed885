// The per-pixel passes of the segmentation module, written once with OpenCV's universal
// intrinsics and compiled by each including translation unit for its own register width
// (cv::v_float32 is the widest the unit enables). Everything has internal linkage and uses no
// standard-library function or template, so nothing compiled for a wide ISA can stand in for
// a baseline symbol.
//
//   smoothing   separable Gaussian, horizontal pass into a ring of rows, vertical pass per
//               output row (smooth_bgr's arithmetic, shared by both passes below)
//   ratio pass  ℓ_b = exp(clamp(log 256³ p(I|Θ_b1) [+ log D_max p(D|Θ_b2)])) and
//               ℓ_h = Σ_k exp(clamp(log 256³ ω_k N(I; Ī_k, Σ_k))) per pixel, once per frame
//   EM pass     ℓ_o = exp(clamp(log_k − q/2)), the responsibilities of eq. (19) and their
//               moments for eq. (20)–(22), optionally Σ log Σ_x ω_x ℓ_x (eq. 18)
//
// exp and log are Cephes-style: exp(x) = 2ⁿ e^r with n = round(x / ln 2), r reduced with a
// two-part ln 2 and a degree-6 polynomial; log from the exponent and a degree-9 polynomial of
// the mantissa in [√½, √2). Both are within a few ulp of the true value on the ranges used.
//
// Requires <opencv2/core/hal/intrin.hpp>, <cstdint>, <cstddef> and pixel_pass_args.hpp.

namespace sensorimotor::detail {
namespace {

using vf = cv::v_float32;
using vi = cv::v_int32;
constexpr int kLanes = cv::v_float32::nlanes;

inline vf splat(float v) { return cv::vx_setall_f32(v); }

// x in [−87, 88] (a clamped log-ratio; vexp clamps any x first).
inline vf vexp_in_range(const vf& x) {
  const vi n = cv::v_floor(cv::v_fma(x, splat(1.44269504088896341f), splat(0.5f)));
  const vf nf = cv::v_cvt_f32(n);
  vf r = cv::v_fma(nf, splat(-0.693359375f), x);
  r = cv::v_fma(nf, splat(2.12194440e-4f), r);
  vf p = splat(1.9875691500e-4f);
  p = cv::v_fma(p, r, splat(1.3981999507e-3f));
  p = cv::v_fma(p, r, splat(8.3334519073e-3f));
  p = cv::v_fma(p, r, splat(4.1665795894e-2f));
  p = cv::v_fma(p, r, splat(1.6666665459e-1f));
  p = cv::v_fma(p, r, splat(5.0000001201e-1f));
  const vf y = cv::v_fma(p, r * r, r + splat(1.0f));
  const vi e = cv::v_shl<23>(n + cv::vx_setall_s32(127));
  return y * cv::v_reinterpret_as_f32(e);
}

inline vf vexp(const vf& x) { return vexp_in_range(cv::v_min(cv::v_max(x, splat(-87.0f)), splat(88.0f))); }

// x > 0 and normal.
inline vf vlog(const vf& x) {
  const vi bits = cv::v_reinterpret_as_s32(x);
  vi e = cv::v_shr<23>(bits) - cv::vx_setall_s32(127);
  vf m = cv::v_reinterpret_as_f32((bits & cv::vx_setall_s32(0x007fffff)) | cv::vx_setall_s32(0x3f800000));
  const vf big = m > splat(1.41421356237309505f);
  m = cv::v_select(big, m * splat(0.5f), m);
  e = e - cv::v_reinterpret_as_s32(big);  // a true lane is all ones: −1
  const vf f = m - splat(1.0f);
  const vf z = f * f;
  vf y = splat(7.0376836292e-2f);
  y = cv::v_fma(y, f, splat(-1.1514610310e-1f));
  y = cv::v_fma(y, f, splat(1.1676998740e-1f));
  y = cv::v_fma(y, f, splat(-1.2420140846e-1f));
  y = cv::v_fma(y, f, splat(1.4249322787e-1f));
  y = cv::v_fma(y, f, splat(-1.6668057665e-1f));
  y = cv::v_fma(y, f, splat(2.0000714765e-1f));
  y = cv::v_fma(y, f, splat(-2.4999993993e-1f));
  y = cv::v_fma(y, f, splat(3.3333331174e-1f));
  y = y * f * z;
  const vf ef = cv::v_cvt_f32(e);
  y = cv::v_fma(ef, splat(-2.12194440e-4f), y);
  y = cv::v_fma(z, splat(-0.5f), y);
  return cv::v_fma(ef, splat(0.693359375f), f + y);
}

inline vf clamp_log(const vf& v) { return cv::v_min(cv::v_max(v, splat(-kLogClamp)), splat(kLogClamp)); }

// Lane offsets 0, 1, …, kLanes − 1.
inline vf iota() {
  alignas(64) float lanes[kLanes];
  for (int i = 0; i < kLanes; ++i) lanes[i] = static_cast<float>(i);
  return cv::vx_load_aligned(lanes);
}

inline int clamp_row(int y, int height) { return y < 0 ? 0 : (y >= height ? height - 1 : y); }

// Source row y of the frame, deinterleaved into the padded row (plane c at padded + c * pitch,
// pixel x at offset radius + x) with replicated borders up to stride + 2 radius.
void load_padded_row(const SmoothArgs& s, int y) {
  const int pitch = s.stride + 2 * s.radius + kPlaneAlign;
  const std::uint8_t* src = s.bgr + static_cast<std::size_t>(y) * s.bgr_step;
  float* pb = s.padded + s.radius;
  float* pg = pb + pitch;
  float* pr = pg + pitch;
  int x = 0;
#if CV_SIMD
  constexpr int n8 = cv::v_uint8::nlanes;
  for (; x + n8 <= s.width; x += n8) {
    cv::v_uint8 b, g, r;
    cv::v_load_deinterleave(src + 3 * x, b, g, r);
    const cv::v_uint8* channels[3] = {&b, &g, &r};
    float* planes[3] = {pb, pg, pr};
    for (int c = 0; c < 3; ++c) {
      cv::v_uint16 h0, h1;
      cv::v_expand(*channels[c], h0, h1);
      cv::v_uint32 q0, q1, q2, q3;
      cv::v_expand(h0, q0, q1);
      cv::v_expand(h1, q2, q3);
      float* dst = planes[c] + x;
      cv::v_store(dst, cv::v_cvt_f32(cv::v_reinterpret_as_s32(q0)));
      cv::v_store(dst + kLanes, cv::v_cvt_f32(cv::v_reinterpret_as_s32(q1)));
      cv::v_store(dst + 2 * kLanes, cv::v_cvt_f32(cv::v_reinterpret_as_s32(q2)));
      cv::v_store(dst + 3 * kLanes, cv::v_cvt_f32(cv::v_reinterpret_as_s32(q3)));
    }
  }
#endif
  for (; x < s.width; ++x) {
    pb[x] = static_cast<float>(src[3 * x]);
    pg[x] = static_cast<float>(src[3 * x + 1]);
    pr[x] = static_cast<float>(src[3 * x + 2]);
  }
  float* planes[3] = {pb, pg, pr};
  for (int c = 0; c < 3; ++c) {
    float* p = planes[c];
    const float first = p[0], last = p[s.width - 1];
    for (int k = 1; k <= s.radius; ++k) p[-k] = first;
    for (int k = s.width; k < s.stride + s.radius + kPlaneAlign; ++k) p[k] = last;
  }
}

// Horizontal pass of source row y into its ring slot. R is the radius when known at compile
// time (the taps unrolled and held in registers), −1 for s.radius; the arithmetic is the same.
template <int R>
void filter_row(const SmoothArgs& s, int y) {
  load_padded_row(s, y);
  const int radius = R >= 0 ? R : s.radius;
  const int pitch = s.stride + 2 * radius + kPlaneAlign;
  const int slot = y % (2 * radius + 1);
  vf taps[kMaxRadius + 1];
  for (int k = 0; k <= radius; ++k) taps[k] = splat(s.taps[k]);
  for (int c = 0; c < 3; ++c) {
    const float* p = s.padded + c * pitch + radius;
    float* dst = s.ring + (static_cast<std::size_t>(slot) * 3 + static_cast<std::size_t>(c)) * static_cast<std::size_t>(s.stride);
    for (int x = 0; x < s.stride; x += kLanes) {
      vf acc = taps[0] * cv::vx_load(p + x);
      for (int k = 1; k <= radius; ++k) acc = cv::v_fma(taps[k], cv::vx_load(p + x - k) + cv::vx_load(p + x + k), acc);
      cv::v_store(dst + x, acc);
    }
  }
}

// Starts a pass: filters source rows 0 … radius.
template <int R>
void begin_smoothing(const SmoothArgs& s) {
  for (int y = 0; y <= s.radius && y < s.height; ++y) filter_row<R>(s, y);
}

// Output row y (B, G, R planes into out_row), then filters source row y + radius + 1 for the
// next output row.
template <int R>
void smooth_row(const SmoothArgs& s, int y) {
  const int radius = R >= 0 ? R : s.radius;
  const int slots = 2 * radius + 1;
  const std::size_t stride = static_cast<std::size_t>(s.stride);
  vf taps[kMaxRadius + 1];
  for (int k = 0; k <= radius; ++k) taps[k] = splat(s.taps[k]);
  const float* rows[2 * kMaxRadius + 1];
  for (int c = 0; c < 3; ++c) {
    for (int k = -radius; k <= radius; ++k) {
      rows[k + radius] = s.ring + (static_cast<std::size_t>(clamp_row(y + k, s.height) % slots) * 3 + static_cast<std::size_t>(c)) * stride;
    }
    const float* centre = rows[radius];
    float* dst = s.out_row + static_cast<std::size_t>(c) * stride;
    for (int x = 0; x < s.stride; x += kLanes) {
      vf acc = taps[0] * cv::vx_load(centre + x);
      for (int k = 1; k <= radius; ++k) {
        acc = cv::v_fma(taps[k], cv::vx_load(rows[radius - k] + x) + cv::vx_load(rows[radius + k] + x), acc);
      }
      cv::v_store(dst + x, acc);
    }
  }
  if (y + radius + 1 < s.height) filter_row<R>(s, y + radius + 1);
}

// The smoothing of one pass: radii 1 … 4 (σ up to 4/3, the default σ = 1 has radius 3)
// unrolled, others through the general loop.
struct Smoother {
  void (*begin)(const SmoothArgs&);
  void (*row)(const SmoothArgs&, int);
};

template <int R>
Smoother smoother_of() {
  return Smoother{&begin_smoothing<R>, &smooth_row<R>};
}

Smoother smoother_for(int radius) {
  switch (radius) {
    case 1:
      return smoother_of<1>();
    case 2:
      return smoother_of<2>();
    case 3:
      return smoother_of<3>();
    case 4:
      return smoother_of<4>();
    default:
      return smoother_of<-1>();
  }
}

void smooth_image_dispatch(SmoothImageArgs& a) {
  const SmoothArgs& s = a.smooth;
  const Smoother smoother = smoother_for(s.radius);
  smoother.begin(s);
  const std::size_t stride = static_cast<std::size_t>(s.stride);
  for (int y = 0; y < s.height; ++y) {
    smoother.row(s, y);
    float* dst = reinterpret_cast<float*>(reinterpret_cast<std::uint8_t*>(a.out) + static_cast<std::size_t>(y) * a.out_step);
    const float* b = s.out_row;
    const float* g = b + stride;
    const float* r = g + stride;
    int x = 0;
    for (; x + kLanes <= s.width; x += kLanes) {
      cv::v_store_interleave(dst + 3 * x, cv::vx_load(b + x), cv::vx_load(g + x), cv::vx_load(r + x));
    }
    for (; x < s.width; ++x) {
      dst[3 * x] = b[x];
      dst[3 * x + 1] = g[x];
      dst[3 * x + 2] = r[x];
    }
  }
}

void ratio_pass_dispatch(RatioArgs& a) {
  const SmoothArgs& s = a.smooth;
  const std::size_t stride = static_cast<std::size_t>(s.stride);
  // Loop constants in registers (stores to the float planes could alias the arguments).
  constexpr int kMaxHand = 16;
  vf hand[kMaxHand * kHandFloats];
  const int components = a.components < kMaxHand ? a.components : kMaxHand;
  for (int i = 0; i < components * kHandFloats; ++i) hand[i] = splat(a.hand[i]);
  const vf disparity_gain = splat(-a.disparity_gain), disparity_log = splat(a.disparity_log);
  const vf floor_log = splat(-kLogClamp), floor_ratio = vexp(floor_log);
  const bool border = a.border;
  const vf hb = splat(a.border_mean[0]), hg = splat(a.border_mean[1]), hr = splat(a.border_mean[2]);
  const vf border_gain = splat(-a.border_gain), border_scale = splat(a.border_scale), border_min = splat(a.border_min_length2);
  const bool use_disparity = a.use_disparity;
  const std::uint8_t* excluded = a.excluded;
  const std::size_t P = a.plane_floats;
  const vf gain = splat(a.gain), gain_inlier = splat(a.gain_inlier), width = splat(static_cast<float>(s.width));
  const bool gain_sums = a.gain_sums;
  double gain_num = 0.0, gain_den = 0.0, gain_count = 0.0;
  const Smoother smoother = smoother_for(s.radius);
  smoother.begin(s);
  long long valid = 0, grid_valid = 0;
  const int grid_step = a.grid_step;
  for (int y = 0; y < s.height; ++y) {
    smoother.row(s, y);
    const std::size_t row = static_cast<std::size_t>(y) * stride;
    // Caller rows staged into padded scratch rows (neutral past the width).
    if (excluded != nullptr) {
      const std::uint8_t* src = excluded + static_cast<std::size_t>(y) * a.excluded_step;
      int x = 0;
#if CV_SIMD
      constexpr int n8 = cv::v_uint8::nlanes;
      const cv::v_uint8 zero8 = cv::vx_setzero_u8(), one8 = cv::vx_setall_u8(1);
      cv::v_uint16 marked = cv::vx_setzero_u16();  // per lane at most width / n8 (< 2¹⁶)
      for (; x + n8 <= s.width; x += n8) {
        const cv::v_uint8 m = (cv::vx_load(src + x) != zero8) & one8;
        cv::v_store(a.row_excluded + x, m);
        cv::v_uint16 lo, hi;
        cv::v_expand(m, lo, hi);
        marked = marked + lo + hi;
      }
      valid += x - static_cast<long long>(cv::v_reduce_sum(marked));
#endif
      for (; x < s.width; ++x) {
        a.row_excluded[x] = src[x] != 0 ? 1 : 0;
        valid += src[x] != 0 ? 0 : 1;
      }
      for (; x < s.stride; ++x) a.row_excluded[x] = 0;
    } else {
      valid += s.width;
    }
    if (use_disparity) {
      const float* src = reinterpret_cast<const float*>(reinterpret_cast<const std::uint8_t*>(a.disparity) +
                                                        static_cast<std::size_t>(y) * a.disparity_step);
      for (int x = 0; x < s.width; ++x) a.row_disparity[x] = src[x];
      for (int x = s.width; x < s.stride; ++x) a.row_disparity[x] = -1.0f;
    }
    const float* sb = s.out_row;
    const float* sg = sb + stride;
    const float* sr = sg + stride;
    const float* bg = a.background + row;
    const float* row_disparity = a.row_disparity;
    const std::uint8_t* row_excluded = a.row_excluded;
    float* out_b = a.ratio_b + row;
    float* out_h = a.ratio_h + row;
    vf num = splat(0.0f), den = splat(0.0f), count = splat(0.0f);
    vf column = iota();
    for (int x = 0; x < s.stride; x += kLanes) {
      const vf B = cv::vx_load(sb + x), G = cv::vx_load(sg + x), R = cv::vx_load(sr + x);
      // eq. (12): m = |L⁻¹ (I − g Ī)|², log ℓ_b = log-normaliser − m / 2.
      const vf Mb = cv::vx_load(bg + kMeanB * P + x), Mg = cv::vx_load(bg + kMeanG * P + x), Mr = cv::vx_load(bg + kMeanR * P + x);
      const vf d0 = B - gain * Mb;
      const vf d1 = G - gain * Mg;
      const vf d2 = R - gain * Mr;
      const vf z0 = cv::vx_load(bg + kL00 * P + x) * d0;
      const vf z1 = cv::v_fma(cv::vx_load(bg + kL10 * P + x), d0, cv::vx_load(bg + kL11 * P + x) * d1);
      const vf z2 = cv::v_fma(cv::vx_load(bg + kL20 * P + x), d0,
                              cv::v_fma(cv::vx_load(bg + kL21 * P + x), d1, cv::vx_load(bg + kL22 * P + x) * d2));
      const vf m = cv::v_fma(z0, z0, cv::v_fma(z1, z1, z2 * z2));
      if (gain_sums) {
        vf fits = (m <= gain_inlier) & (column < width);
        if (excluded != nullptr) {
          fits = fits & cv::v_reinterpret_as_f32(cv::vx_load_expand_q(row_excluded + x) == cv::vx_setzero_u32());
        }
        num = num + cv::v_select(fits, cv::v_fma(B, Mb, cv::v_fma(G, Mg, R * Mr)), splat(0.0f));
        den = den + cv::v_select(fits, cv::v_fma(Mb, Mb, cv::v_fma(Mg, Mg, Mr * Mr)), splat(0.0f));
        count = count + cv::v_select(fits, splat(1.0f), splat(0.0f));
        column = column + splat(static_cast<float>(kLanes));
      }
      vf log_b = cv::v_fma(m, splat(-0.5f), cv::vx_load(bg + kLogNorm * P + x));
      if (use_disparity) {
        // eq. (13) where both the frame and the model have a disparity (NaN fails every test).
        const vf D = cv::vx_load(row_disparity + x);
        const vf Dm = cv::vx_load(bg + kDisparityMean * P + x);
        const vf ok = (D > splat(0.0f)) & (D <= splat(1.0e6f)) & (Dm == Dm);  // BackgroundModel::max_disparity
        const vf dd = D - Dm;
        log_b = log_b + cv::v_select(ok, cv::v_fma(dd * dd, disparity_gain, disparity_log), splat(0.0f));
      }
      vf ratio_b = vexp_in_range(clamp_log(log_b));
      if (excluded != nullptr) {
        const cv::v_uint32 e = cv::vx_load_expand_q(row_excluded + x);
        ratio_b = cv::v_select(cv::v_reinterpret_as_f32(e != cv::vx_setzero_u32()), splat(-1.0f), ratio_b);
      }
      cv::v_store(out_b + x, ratio_b);
      // eq. (14), one term per component (a term clamped to the floor in every lane is the
      // floor: its exp is skipped).
      vf ratio_h = splat(0.0f);
      for (int k = 0; k < components; ++k) {
        const vf* h = hand + k * kHandFloats;
        const vf e0 = B - h[0], e1 = G - h[1], e2 = R - h[2];
        const vf w0 = h[3] * e0;
        const vf w1 = cv::v_fma(h[4], e0, h[5] * e1);
        const vf w2 = cv::v_fma(h[6], e0, cv::v_fma(h[7], e1, h[8] * e2));
        const vf mk = cv::v_fma(w0, w0, cv::v_fma(w1, w1, w2 * w2));
        const vf log_k = cv::v_fma(mk, splat(-0.5f), h[9]);
        ratio_h = ratio_h + (cv::v_check_all(log_k <= floor_log) ? floor_ratio : vexp_in_range(clamp_log(log_k)));
      }
      if (border) {
        // The hand's border over this pixel's background: the nearest point of the segment
        // Ī_u → h̄ at α = clamp((I − Ī_u)·s / s·s, 0, 1), s = h̄ − Ī_u.
        const vf s0 = hb + d0 - B, s1 = hg + d1 - G, s2 = hr + d2 - R;  // h̄ − Ī_u (d = I − Ī_u)
        const vf ss = cv::v_max(cv::v_fma(s0, s0, cv::v_fma(s1, s1, s2 * s2)), border_min);
        const vf alpha = cv::v_min(cv::v_max(cv::v_fma(d0, s0, cv::v_fma(d1, s1, d2 * s2)) / ss, splat(0.0f)), splat(1.0f));
        const vf r0 = d0 - alpha * s0, r1 = d1 - alpha * s1, r2 = d2 - alpha * s2;
        const vf arg = cv::v_fma(r0, r0, cv::v_fma(r1, r1, r2 * r2)) * border_gain;
        if (!cv::v_check_all(arg <= floor_log)) {  // a lane at or below the floor adds nothing
          ratio_h = ratio_h + cv::v_select(arg > floor_log, border_scale * cv::v_invsqrt(ss) * vexp(arg), splat(0.0f));
        }
      }
      cv::v_store(out_h + x, ratio_h);
    }
    for (int x = s.width; x < s.stride; ++x) out_b[x] = -1.0f;  // padding: left out as excluded pixels are
    if (grid_step > 1 && y % grid_step == 0) {
      const std::size_t j = static_cast<std::size_t>(y / grid_step) * static_cast<std::size_t>(a.grid_stride);
      float* gb = a.grid_b + j;
      float* gh = a.grid_h + j;
      const int n = a.grid_width;
      int kept = 0;
      for (int i = 0; i < n; ++i) {
        const float lb = out_b[i * grid_step];
        gb[i] = lb;
        gh[i] = out_h[i * grid_step];
        kept += lb >= 0.0f ? 1 : 0;
      }
      grid_valid += kept;
    }
    if (gain_sums) {
      gain_num += cv::v_reduce_sum(num);
      gain_den += cv::v_reduce_sum(den);
      gain_count += cv::v_reduce_sum(count);
    }
  }
  a.valid = valid;
  a.grid_valid = grid_valid;
  a.gain_num = gain_num;
  a.gain_den = gain_den;
  a.gain_count = gain_count;
}

// One E-step; Write and Likelihood are compile-time so the common pass (neither) keeps every
// constant in a register. Padding lanes hold ℓ_b = −1 (ratio pass), as excluded pixels do.
template <bool Write, bool Likelihood>
void em_pass_rows(EmArgs& a) {
  const std::size_t stride = static_cast<std::size_t>(a.stride);
  const float pitch = static_cast<float>(a.step);
  const vf lanes = iota() * splat(pitch), advance = splat(pitch * static_cast<float>(kLanes));
  const vf va = splat(a.a), vwo = splat(a.wo), vwb = splat(a.wb), vwh = splat(a.wh), vwt = splat(a.wt);
  const vf vlogk = splat(a.log_k), vinside = splat(a.inside_q);
  const vf zero = splat(0.0f), one = splat(1.0f), floor = splat(-kLogClamp), floor_ratio = vexp(floor);
  double s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sb = 0, sh = 0, sum_log = 0, in_mass = 0, in_count = 0;
  for (int y = 0; y < a.height; ++y) {
    const float dy = static_cast<float>(y * a.step) - a.my;
    const vf b2dy = splat(2.0f * a.b * dy), cdy2 = splat(a.c * dy * dy);
    const float* lb_row = a.ratio_b + static_cast<std::size_t>(y) * stride;
    const float* lh_row = a.ratio_h + static_cast<std::size_t>(y) * stride;
    float* prob = Write ? reinterpret_cast<float*>(reinterpret_cast<std::uint8_t*>(a.probability) +
                                                    static_cast<std::size_t>(y) * a.probability_step)
                        : nullptr;
    vf acc0 = zero, acc1 = zero, acc2 = zero, accb = zero, acch = zero, accl = zero, accin = zero, acccount = zero;
    vf dx = lanes - splat(a.mx);
    for (int x = 0; x < a.stride; x += kLanes) {
      const vf lb = cv::vx_load(lb_row + x);
      const vf lh = cv::vx_load(lh_row + x);
      const vf valid = lb >= zero;
      const vf q = cv::v_fma(cv::v_fma(va, dx, b2dy), dx, cdy2);
      const vf arg = cv::v_fma(q, splat(-0.5f), vlogk);
      // eq. (15) as a ratio (arg <= log_k, well inside vexp_in_range)
      const vf to = vwo * (cv::v_check_all(arg <= floor) ? floor_ratio : vexp_in_range(cv::v_max(arg, floor)));
      const vf den = cv::v_fma(vwb, lb, cv::v_fma(vwh, lh, to + vwt));  // eq. (16)
      const vf inv = cv::v_select(valid, one / den, zero);
      const vf ro = to * inv;  // eq. (19)
      acc0 = acc0 + ro;
      acc1 = cv::v_fma(ro, dx, acc1);
      acc2 = cv::v_fma(ro * dx, dx, acc2);
      accb = cv::v_fma(lb, inv, accb);  // Σ ℓ_b / den: Σ r_b is ω_b times the row's sum
      acch = cv::v_fma(lh, inv, acch);
      if (Likelihood) accl = accl + cv::v_select(valid, vlog(den), zero);
      if (Write) {
        const vf inside = valid & (q <= vinside);
        accin = accin + cv::v_select(inside, ro, zero);
        acccount = acccount + cv::v_select(inside, one, zero);
        if (x + kLanes <= a.width) {
          cv::v_store(prob + x, ro);
        } else if (x < a.width) {
          alignas(64) float tail[kLanes];
          cv::v_store_aligned(tail, ro);
          for (int i = 0; x + i < a.width; ++i) prob[x + i] = tail[i];
        }
      }
      dx = dx + advance;
    }
    const double r0 = cv::v_reduce_sum(acc0), r1 = cv::v_reduce_sum(acc1);
    const double ddy = dy;
    s0 += r0;
    sx += r1;
    sxx += cv::v_reduce_sum(acc2);
    sy += ddy * r0;
    sxy += ddy * r1;
    syy += ddy * ddy * r0;
    sb += static_cast<double>(a.wb) * cv::v_reduce_sum(accb);
    sh += static_cast<double>(a.wh) * cv::v_reduce_sum(acch);
    if (Likelihood) sum_log += cv::v_reduce_sum(accl);
    if (Write) {
      in_mass += cv::v_reduce_sum(accin);
      in_count += cv::v_reduce_sum(acccount);
    }
  }
  a.s0 = s0;
  a.sx = sx;
  a.sy = sy;
  a.sxx = sxx;
  a.sxy = sxy;
  a.syy = syy;
  a.sb = sb;
  a.sh = sh;
  a.sum_log = sum_log;
  a.inside_mass = in_mass;
  a.inside_count = in_count;
}

void em_pass_dispatch(EmArgs& a) {
  if (a.write) {
    a.likelihood ? em_pass_rows<true, true>(a) : em_pass_rows<true, false>(a);
  } else {
    a.likelihood ? em_pass_rows<false, true>(a) : em_pass_rows<false, false>(a);
  }
}

}  // namespace
}  // namespace sensorimotor::detail
