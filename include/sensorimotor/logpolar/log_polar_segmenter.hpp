#pragma once
/// \file
/// Log-polar blob segmentation around a point (000 §III-A, eq. 4–7, Fig. 4–5).

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/logpolar/opponent.hpp>
#include <sensorimotor/logpolar/split_kernel.hpp>

#include <opencv2/core.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sensorimotor {

/// The blob LogPolarSegmenter::segment() found. Copies are deep (DeepMat images, vectors).
struct LogPolarBlob {
  cv::Point centre;              ///< log-polar origin: the requested centre rounded to a pixel
  DeepMat mask;                  ///< CV_8UC1 of the frame's size, 255 inside the blob
  cv::Rect bbox;                 ///< bounding box of the mask, px (empty when the mask is)
  int area = 0;                  ///< pixels in the mask
  DeepMat image;                 ///< I_b: the frame inside bbox, BGR, black outside the mask
  OpponentChannel channel = OpponentChannel::I;  ///< the channel with the least error
  double error = 1.0;            ///< its normalised error Σ_θ E(ξ_s(θ)) / Σ_θ total(θ), in [0, 1]
  std::array<double, kOpponentChannels> channel_errors{};  ///< the same for every channel
  std::vector<double> border_radius;  ///< smoothed border r_s(θ_j) = exp(ξ_s(θ_j)), px, per θ row
  std::vector<int> border_bins;       ///< unsmoothed inner bins per θ row (k + 1 of the split)
  std::vector<int> valid_bins;        ///< ρ bins inside the frame per θ row
  DeepMat logpolar;              ///< the sampled window, CV_8UC3, θ rows × ρ columns (black outside the frame)
  DeepMat channel_logpolar;      ///< the chosen channel on the grid, CV_32FC1, θ rows × ρ columns
};

/// Segments the blob around a point on a log-polar grid (000 §III-A).
///
/// A window of the colour image is sampled (bilinear) around the centre c, rounded to a pixel,
/// on a grid of ρ × θ bins (eq. 4–5):
///   ξ_i = i ln(R) / n_ρ  (r_i = e^{ξ_i} from 1 px to R),  θ_j = 2π j / n_θ,
///   sample (i, j) = I(c + r_i (cos θ_j, sin θ_j))     (x right, y down; θ from +x toward +y),
/// the grid of cv::warpPolar with WARP_POLAR_LOG. Each θ row of each opponent channel
/// (R, G, B, Y, I; see opponent()) is split into an inner and an outer level at the ξ_s(θ)
/// minimising the squared error E of eq. (6)–(7), in O(n_ρ) per row (two_level_split()).
/// Rows stop at the frame border (a ray leaving the frame never re-enters it). The channel
/// with the least total error wins; because the channels have different ranges, the error
/// compared is the unexplained fraction Σ_θ E / Σ_θ Σ (v − mean)² (a channel whose variance
/// is below 0.25 grey level² is structureless: error 1). A colour channel (R, G, B, Y) takes
/// part only when its mean over the inner bins exceeds its mean over the outer bins — "if the
/// object has a particular color … it is segmented by this color channel. Otherwise, the
/// intensity channel is applied" (§III-A); a neutral object beside a coloured patch of the
/// background is cut on I, not along the patch (error 1 otherwise). Its border ξ_s(θ), at the middle
/// between the last inner and the first outer bin, is smoothed by a circular moving average
/// over 2 · smoothing + 1 rows; the blob is the star-shaped polygon of the smoothed border.
///
/// The per-row splits run across rows in SIMD registers (baseline, AVX2 or AVX-512, chosen at
/// run time). segment() allocates nothing after the first call with a given frame size.
class LogPolarSegmenter {
 public:
  struct Params {
    double radius = 64.0;  ///< R, px (> 1): outermost sample radius
    int rho_bins = 64;     ///< n_ρ ≥ 4 (n_ρ · n_θ ≤ 2^20)
    int theta_bins = 128;  ///< n_θ ≥ 8
    int smoothing = 3;     ///< half-width of the circular average of ξ_s, θ rows, 0 ≤ s < n_θ / 2
    bool rectify = true;   ///< rectified colour channels (see opponent())

    /// \throws InvalidArgument naming the offending field.
    void validate() const;
  };

  LogPolarSegmenter();
  explicit LogPolarSegmenter(const Params& params);
  /// With the kernels of `path` (see detail::RowSplitPath): baseline runs the build's 128-bit
  /// SIMD, avx2 and avx512 add the AVX2 sampler. Every path samples the same grid and
  /// channels, bit for bit; the wide split kernels round their float sums differently (FMA),
  /// so a near-tie of two splits or channels may go the other way. The other constructors
  /// take detail::fastest_row_split().
  /// \throws InvalidArgument on invalid `params` or a path this build or CPU lacks.
  LogPolarSegmenter(const Params& params, detail::RowSplitPath path);
  // Movable, not copyable: the mask and I_b buffers would be shared (cv::Mat copies are shallow).
  LogPolarSegmenter(const LogPolarSegmenter&) = delete;
  LogPolarSegmenter& operator=(const LogPolarSegmenter&) = delete;
  LogPolarSegmenter(LogPolarSegmenter&&) = default;
  LogPolarSegmenter& operator=(LogPolarSegmenter&&) = default;
  ~LogPolarSegmenter() = default;

  /// Segments the blob of `frame` around `centre`.
  /// \param frame BGR CV_8UC3.
  /// \param centre px, finite, inside the frame.
  /// \returns the blob, valid until the next segment() call (copy it to keep it: copies are
  /// deep, or use the overload below).
  /// \throws InvalidArgument on an empty or non-CV_8UC3 frame or a centre outside it.
  const LogPolarBlob& segment(const cv::Mat& frame, cv::Point2d centre);

  /// The same, written into the caller-owned `out`, which the next call does not touch. Its
  /// buffers are reused (see DeepMat): nothing is allocated once they have held blobs of the
  /// frame's size.
  /// \throws InvalidArgument as segment(); `out` is then unchanged.
  void segment(const cv::Mat& frame, cv::Point2d centre, LogPolarBlob& out) { out = segment(frame, centre); }

  [[nodiscard]] const LogPolarBlob& blob() const { return blob_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// ξ step between ρ bins, ln(R) / n_ρ.
  [[nodiscard]] double xi_step() const { return xi_step_; }

 private:
  // One grid sample: the 2×2 pixels it blends and their 5-bit weights per axis.
  struct alignas(16) Tap {
    std::int16_t hx[8];   // 32 − fx three times (b, g, r of the left pixel), fx three times, 0, 0
    std::int32_t offset;  // to the top-left pixel from the centre pixel, bytes (dy · step + 3 dx)
    std::int32_t below;   // to the lower pixels, bytes (step, or 0 when their weight is 0)
    std::int32_t wy;      // (32 − fy) | fy << 16
    std::int32_t right;   // to the right pixels, bytes (3, or 0 when their weight is 0)
  };
  // Where a sample reads, relative to the centre: x in [dx, x_need], y in [dy, y_need], px.
  struct Reach {
    std::int16_t dx, dy, x_need, y_need;
  };
  struct Edge {
    double x0, y0, x1, y1;
    int y_first, y_end;  // scanlines y_first ≤ y < y_end
  };

  void sample(const cv::Mat& frame);
  void split_channels();
  [[nodiscard]] bool inner_carries_colour(const float* v, int channel);  // (uses the per-row buffers)
  void rasterise(const cv::Mat& frame);

  Params params_;
  detail::RowSplitPath path_;
  bool avx2_sampler_ = false;  // the AVX2 sampler runs (path_ is not baseline)
  // Its taps, cell i · stride + j (see src/logpolar/sample_kernel.hpp), and valid bins per row.
  std::vector<std::int32_t> avx2_offset_, avx2_bottom_, avx2_right_, avx2_w_top_, avx2_w_bottom_, avx2_valid_;
  double xi_step_ = 0.0;
  int stride_ = 0;                   // n_θ rounded up to a multiple of detail::kRowSplitBlock
  std::vector<Tap> taps_;            // n_θ × n_ρ, row θ_j then bin ρ_i
  std::vector<Reach> reach_;         // the same order
  std::vector<double> cos_, sin_;    // per θ row
  // Bin-major planes (index i · stride + j), so that the per-row sums of the split run across
  // rows: b, g, r (grey levels × 32), then the five channels.
  std::vector<std::uint16_t> colour_;  // 3 × n_ρ × stride (the baseline sampler only)
  std::vector<float> planes_;          // 5 × n_ρ × stride
  std::vector<float> weights_;         // w_k of the split for full rows
  std::vector<float> mean_, total_, gain_;  // per row (stride)
  std::vector<std::int32_t> best_k_;                 // per row (stride)
  std::vector<double> row_;            // one truncated row
  std::size_t step_ = 0;             // frame step the offsets were computed for
  std::vector<double> errors_, totals_;  // per channel × row
  std::vector<int> splits_;              // per channel × row: inner bins
  std::vector<double> u_, u_smooth_;     // border in bin units, per row
  int radius_steps_ = 0;                 // u is a multiple of 1 / radius_steps_ (after the shift by 0.5)
  std::vector<double> radius_table_;     // e^{u ξ-step} on that grid
  std::vector<Edge> edges_;
  std::vector<int> order_;           // edges by y_first
  std::vector<int> active_;
  std::vector<double> crossings_;
  cv::Mat crop_;                     // frame-size buffer behind blob_.image (I_b at frame coordinates)
  struct Span {
    int y, xa, xb;  // pixels xa ≤ x < xb of row y
  };
  std::vector<Span> spans_, new_spans_;  // the last blob's mask rows (the only 255s), the new one's
  void clear_span(int y, int xa, int xb);
  LogPolarBlob blob_;
};

}  // namespace sensorimotor
