// The row-parallel split, written once with OpenCV's universal intrinsics at the widest
// register width of the including translation unit (internal linkage, no standard-library
// templates). Two independent chains of one register each: 2 · nlanes rows per block.
//
// Requires <opencv2/core/hal/intrin.hpp>, <cstdint> and split_kernel_args.hpp.

namespace sensorimotor::detail {
namespace {

#if CV_SIMD
constexpr int kLanes = cv::v_float32::nlanes;
#else
constexpr int kLanes = 1;
#endif

void moments(const RowSplitArgs& a) {
  const float inv_n = 1.0f / static_cast<float>(a.n);
  for (int j0 = 0; j0 < a.rows; j0 += 2 * kLanes) {
#if CV_SIMD
    const float* col = a.v + j0;
    cv::v_float32 s0 = cv::vx_setzero_f32(), s1 = s0, q0 = s0, q1 = s0;
    for (int i = 0; i < a.n; ++i, col += a.stride) {
      const cv::v_float32 x0 = cv::vx_load(col), x1 = cv::vx_load(col + kLanes);
      s0 += x0;
      s1 += x1;
      q0 += x0 * x0;
      q1 += x1 * x1;
    }
    const cv::v_float32 m0 = s0 * cv::vx_setall_f32(inv_n), m1 = s1 * cv::vx_setall_f32(inv_n);
    cv::v_store(a.mean_out + j0, m0);
    cv::v_store(a.mean_out + j0 + kLanes, m1);
    cv::v_store(a.total + j0, q0 - s0 * m0);  // Σ (v − m)² = Σ v² − m Σ v
    cv::v_store(a.total + j0 + kLanes, q1 - s1 * m1);
#else
    for (int j = j0; j < j0 + 2; ++j) {
      float s = 0.0f, q = 0.0f;
      for (int i = 0; i < a.n; ++i) {
        const float x = a.v[i * a.stride + j];
        s += x;
        q += x * x;
      }
      a.mean_out[j] = s * inv_n;
      a.total[j] = q - s * a.mean_out[j];
    }
#endif
  }
}

void best_splits(const RowSplitArgs& a) {
  for (int j0 = 0; j0 < a.rows; j0 += 2 * kLanes) {
#if CV_SIMD
    const float* col = a.v + j0;
    const cv::v_float32 m0 = cv::vx_load(a.mean + j0), m1 = cv::vx_load(a.mean + j0 + kLanes);
    cv::v_float32 c0 = cv::vx_setzero_f32(), c1 = c0;
    cv::v_float32 g0 = cv::vx_setall_f32(-1.0f), g1 = g0;
    cv::v_int32 k0 = cv::vx_setzero_s32(), k1 = k0;
    for (int k = 0; k + 1 < a.n; ++k, col += a.stride) {
      const cv::v_float32 w = cv::vx_setall_f32(a.weights[k]);
      const cv::v_float32 count = cv::vx_setall_f32(static_cast<float>(k + 1));
      const cv::v_int32 kk = cv::vx_setall_s32(k);
      c0 += cv::vx_load(col);
      c1 += cv::vx_load(col + kLanes);
      const cv::v_float32 p0 = c0 - count * m0, p1 = c1 - count * m1;
      const cv::v_float32 e0 = p0 * p0 * w, e1 = p1 * p1 * w;
      const cv::v_float32 b0 = e0 > g0, b1 = e1 > g1;
      g0 = cv::v_max(e0, g0);
      g1 = cv::v_max(e1, g1);
      k0 = cv::v_select(cv::v_reinterpret_as_s32(b0), kk, k0);
      k1 = cv::v_select(cv::v_reinterpret_as_s32(b1), kk, k1);
    }
    cv::v_store(a.gain + j0, g0);
    cv::v_store(a.gain + j0 + kLanes, g1);
    cv::v_store(a.best_k + j0, k0);
    cv::v_store(a.best_k + j0 + kLanes, k1);
#else
    for (int j = j0; j < j0 + 2; ++j) {
      float c = 0.0f, g = -1.0f;
      int best = 0;
      for (int k = 0; k + 1 < a.n; ++k) {
        c += a.v[k * a.stride + j];
        const float p = c - static_cast<float>(k + 1) * a.mean[j];
        const float e = p * p * a.weights[k];
        if (e > g) {
          g = e;
          best = k;
        }
      }
      a.gain[j] = g;
      a.best_k[j] = best;
    }
#endif
  }
}

}  // namespace
}  // namespace sensorimotor::detail
