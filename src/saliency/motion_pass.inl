// The fused pass of MotionSaliency, written once with OpenCV's universal intrinsics and
// compiled by each including translation unit for its own register width. Everything here
// has internal linkage, so the copies never meet at link time.
//
// Per row: I_g = round((b + g + r) / 3), I_f = |I_g − I_g,prev| (000 eq. 1, zeroed at or below
// the noise floor), and per column the running sums of a band of 8 rows:
//   S = Σ_k I_f(k)   and   T = Σ_{j<n} S_j = Σ_k (n − k) I_f(k),
// so that a band's cell moments follow without a multiply per pixel:
//   mass = Σ_cols S,   Σ (x − x0) I_f = Σ_cols (x − x0) S,   Σ (y − y0) I_f = n · mass − Σ_cols T.
// Bounds for a band of n ≤ 8 rows: S ≤ 2040 and T ≤ 9180 per column, a 4-column quad of
// n · S ≤ 65280 and of T ≤ 36720: every intermediate fits 16 bits.
//
// Requires <opencv2/core/hal/intrin.hpp>, <cstdint> and motion_pass_args.hpp. It uses no
// standard-library template, so nothing outside cv::hal_<ISA> is instantiated for a wide ISA.

namespace sensorimotor::detail {
namespace {

// round(s / 3) = ((s + 1) * 21846) >> 16 for s in [0, 765] (as sensorimotor::mean_gray).
constexpr unsigned kThirdQ16 = 21846;

// Loads and constants for one register width; everything else is overloaded on the type.
template <int kBits>
struct Lanes;
template <>
struct Lanes<128> {
  using u8 = cv::v_uint8x16;
  using u16 = cv::v_uint16x8;
  static u8 load8(const std::uint8_t* p) { return cv::v_load(p); }
  static u16 load16(const std::uint16_t* p) { return cv::v_load(p); }
  static u8 all8(std::uint8_t v) { return cv::v_setall_u8(v); }
  static u16 all16(std::uint16_t v) { return cv::v_setall_u16(v); }
};
#if CV_SIMD256
template <>
struct Lanes<256> {
  using u8 = cv::v_uint8x32;
  using u16 = cv::v_uint16x16;
  static u8 load8(const std::uint8_t* p) { return cv::v256_load(p); }
  static u16 load16(const std::uint16_t* p) { return cv::v256_load(p); }
  static u8 all8(std::uint8_t v) { return cv::v256_setall_u8(v); }
  static u16 all16(std::uint16_t v) { return cv::v256_setall_u16(v); }
};
#endif
#if CV_SIMD512
template <>
struct Lanes<512> {
  using u8 = cv::v_uint8x64;
  using u16 = cv::v_uint16x32;
  static u8 load8(const std::uint8_t* p) { return cv::v512_load(p); }
  static u16 load16(const std::uint16_t* p) { return cv::v512_load(p); }
  static u8 all8(std::uint8_t v) { return cv::v512_setall_u8(v); }
  static u16 all16(std::uint16_t v) { return cv::v512_setall_u16(v); }
};
#endif

#if CV_SIMD512
constexpr int kWidest = 512;
#elif CV_SIMD256
constexpr int kWidest = 256;
#else
constexpr int kWidest = 128;
#endif

// Pixels [x, end) of a row, in steps of one kBits register; returns where it stopped.
template <int kBits, bool kFirstRow, bool kFloor>
int pass_span(const std::uint8_t* bgr, const std::uint8_t* prev, std::uint8_t* gray, std::uint8_t* diff,
              std::uint16_t* sum, std::uint16_t* cum, int x, int end, std::uint8_t floor) {
  using L = Lanes<kBits>;
  constexpr int step = kBits / 8;
  constexpr int half = kBits / 16;
  const typename L::u16 one = L::all16(1);
  const typename L::u16 third = L::all16(static_cast<std::uint16_t>(kThirdQ16));
  const typename L::u8 vfloor = L::all8(floor);
  for (; x + step <= end; x += step) {
    typename L::u8 b, g, r;
    cv::v_load_deinterleave(bgr + 3 * x, b, g, r);
    typename L::u16 b0, b1, g0, g1, r0, r1;
    cv::v_expand(b, b0, b1);
    cv::v_expand(g, g0, g1);
    cv::v_expand(r, r0, r1);
    const typename L::u8 level =
        cv::v_pack(cv::v_mul_hi(b0 + g0 + r0 + one, third), cv::v_mul_hi(b1 + g1 + r1 + one, third));
    cv::v_store(gray + x, level);
    typename L::u8 d = cv::v_absdiff(level, L::load8(prev + x));
    if constexpr (kFloor) d = d & (d > vfloor);
    cv::v_store(diff + x, d);
    typename L::u16 d0, d1;
    cv::v_expand(d, d0, d1);
    if constexpr (kFirstRow) {
      cv::v_store(sum + x, d0);
      cv::v_store(sum + x + half, d1);
      cv::v_store(cum + x, d0);
      cv::v_store(cum + x + half, d1);
    } else {
      const typename L::u16 s0 = L::load16(sum + x) + d0;
      const typename L::u16 s1 = L::load16(sum + x + half) + d1;
      cv::v_store(sum + x, s0);
      cv::v_store(sum + x + half, s1);
      cv::v_store(cum + x, L::load16(cum + x) + s0);
      cv::v_store(cum + x + half, L::load16(cum + x + half) + s1);
    }
  }
  return x;
}

template <bool kFirstRow, bool kFloor>
void pass_row(const std::uint8_t* bgr, const std::uint8_t* prev, std::uint8_t* gray, std::uint8_t* diff,
              std::uint16_t* sum, std::uint16_t* cum, int width, std::uint8_t floor) {
  int x = 0;
#if CV_SIMD
  x = pass_span<kWidest, kFirstRow, kFloor>(bgr, prev, gray, diff, sum, cum, x, width, floor);
  if constexpr (kWidest > 128) {
    x = pass_span<128, kFirstRow, kFloor>(bgr, prev, gray, diff, sum, cum, x, width, floor);
  }
#endif
  for (; x < width; ++x) {
    const unsigned s = static_cast<unsigned>(bgr[3 * x]) + bgr[3 * x + 1] + bgr[3 * x + 2];
    const auto level = static_cast<std::uint8_t>(((s + 1U) * kThirdQ16) >> 16);
    gray[x] = level;
    int d = level > prev[x] ? level - prev[x] : prev[x] - level;
    if (kFloor && d <= floor) d = 0;
    diff[x] = static_cast<std::uint8_t>(d);
    if constexpr (kFirstRow) {
      sum[x] = static_cast<std::uint16_t>(d);
      cum[x] = static_cast<std::uint16_t>(d);
    } else {
      sum[x] = static_cast<std::uint16_t>(sum[x] + d);
      cum[x] = static_cast<std::uint16_t>(cum[x] + sum[x]);
    }
  }
}

// Cells of one band of n rows from its column sums (padded_cols, a multiple of kPassBlock).
void reduce_band(const std::uint16_t* sum, const std::uint16_t* cum, int padded_cols, int n, std::uint32_t* mass,
                 std::uint32_t* mx, std::uint32_t* my) {
  int c = 0;
#if CV_SIMD
  const int lanes = cv::v_uint16::nlanes;
  const cv::v_uint16 vn = cv::vx_setall_u16(static_cast<std::uint16_t>(n));
  const cv::v_uint32 low = cv::vx_setall_u32(0xFFFFU);
  for (; c + 4 * lanes <= padded_cols; c += 4 * lanes) {
    // Lane j of s0..s3 holds columns c + 4j .. c + 4j + 3.
    cv::v_uint16 s0, s1, s2, s3, t0, t1, t2, t3;
    cv::v_load_deinterleave(sum + c, s0, s1, s2, s3);
    cv::v_load_deinterleave(cum + c, t0, t1, t2, t3);
    const cv::v_uint16 quad = s0 + s1 + s2 + s3;
    const cv::v_uint16 quad_x = s1 + s2 + s2 + s3 + s3 + s3;
    const cv::v_uint16 quad_y = cv::v_mul_wrap(quad, vn) - (t0 + t1 + t2 + t3);
    // Two adjacent quads form a cell: as 32-bit lanes, the low half is the left quad.
    const cv::v_uint32 q = cv::v_reinterpret_as_u32(quad);
    const cv::v_uint32 qx = cv::v_reinterpret_as_u32(quad_x);
    const cv::v_uint32 qy = cv::v_reinterpret_as_u32(quad_y);
    const cv::v_uint32 right = q >> 16;
    cv::v_store(mass + c / 8, (q & low) + right);
    cv::v_store(mx + c / 8, (qx & low) + (qx >> 16) + (right << 2));
    cv::v_store(my + c / 8, (qy & low) + (qy >> 16));
  }
#endif
  for (; c < padded_cols; c += 8) {
    std::uint32_t m = 0, x = 0, t = 0;
    for (int k = 0; k < 8; ++k) {
      m += sum[c + k];
      x += static_cast<std::uint32_t>(k) * sum[c + k];
      t += cum[c + k];
    }
    mass[c / 8] = m;
    mx[c / 8] = x;
    my[c / 8] = static_cast<std::uint32_t>(n) * m - t;
  }
}

template <bool kFloor>
void run_motion_pass(MotionPassArgs& a) {
  const auto floor = static_cast<std::uint8_t>(a.noise_floor);
  std::int64_t total_mass = 0, total_x = 0, total_y = 0;
  for (int r = 0, y0 = 0; y0 < a.height; ++r, y0 += 8) {
    const int n = a.height - y0 < 8 ? a.height - y0 : 8;
    for (int k = 0; k < n; ++k) {
      const int y = y0 + k;
      const std::uint8_t* bgr = a.bgr + static_cast<std::size_t>(y) * a.bgr_step;
      const std::uint8_t* prev = a.prev + static_cast<std::size_t>(y) * a.prev_step;
      std::uint8_t* gray = a.gray + static_cast<std::size_t>(y) * a.gray_step;
      std::uint8_t* diff = a.diff + static_cast<std::size_t>(y) * a.diff_step;
      if (k == 0) {
        pass_row<true, kFloor>(bgr, prev, gray, diff, a.sum, a.cum, a.width, floor);
      } else {
        pass_row<false, kFloor>(bgr, prev, gray, diff, a.sum, a.cum, a.width, floor);
      }
    }
    std::uint32_t* mass = a.mass + static_cast<std::size_t>(r) * a.cell_stride;
    std::uint32_t* mx = a.mx + static_cast<std::size_t>(r) * a.cell_stride;
    std::uint32_t* my = a.my + static_cast<std::size_t>(r) * a.cell_stride;
    reduce_band(a.sum, a.cum, a.padded_cols, n, mass, mx, my);
    std::int64_t band_mass = 0, band_x = 0, band_y = 0;
    for (int c = 0; c < a.cell_cols; ++c) {
      band_mass += mass[c];
      band_x += static_cast<std::int64_t>(8 * c) * mass[c] + mx[c];
      band_y += my[c];
    }
    total_mass += band_mass;
    total_x += band_x;
    total_y += band_y + static_cast<std::int64_t>(y0) * band_mass;
  }
  a.total_mass = total_mass;
  a.total_x = total_x;
  a.total_y = total_y;
}

void motion_pass_dispatch(MotionPassArgs& a) {
  if (a.noise_floor > 0) {
    run_motion_pass<true>(a);
  } else {
    run_motion_pass<false>(a);
  }
}

}  // namespace
}  // namespace sensorimotor::detail
