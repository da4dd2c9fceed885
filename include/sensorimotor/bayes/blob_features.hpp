#pragma once
/// \file
/// Saliency features of a binary blob (002 Table 1, eq. 5): moments, centroid, area, oriented
/// bounding box and aspect, neck posture, topology code.

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sensorimotor {

/// Raw moments of a binary blob up to order 2 (002 eq. 5): m_pq = Σ_y Σ_x x^p y^q B(x, y).
///
/// Pixel (x, y) is the unit square centred on integer coordinates (OpenCV's convention: x
/// right, y down, px); a run adds pixels x0 … x1 of row y in closed form. A polygon's moments
/// (blob_features() on a contour) are the integrals over its area (Green's theorem).
struct BlobMoments {
  double m00 = 0.0, m10 = 0.0, m01 = 0.0, m20 = 0.0, m11 = 0.0, m02 = 0.0;

  /// Adds the pixels x0 … x1 (inclusive, x0 <= x1) of row y.
  void add_run(int y, int x0, int x1) {
    const double n = static_cast<double>(x1) - x0 + 1.0;
    const double a = x0, b = x1;
    const double sx = (a + b) * n / 2.0;                                          // Σ x
    const double sxx = (b * (b + 1.0) * (2.0 * b + 1.0) - (a - 1.0) * a * (2.0 * a - 1.0)) / 6.0;  // Σ x²
    const double yy = y;
    m00 += n;
    m10 += sx;
    m01 += yy * n;
    m20 += sxx;
    m11 += yy * sx;
    m02 += yy * yy * n;
  }

  /// Adds the moments of another set of pixels (disjoint from this one).
  void add(const BlobMoments& o) {
    m00 += o.m00;
    m10 += o.m10;
    m01 += o.m01;
    m20 += o.m20;
    m11 += o.m11;
    m02 += o.m02;
  }

  /// (m10 / m00, m01 / m00), px; m00 must be > 0.
  [[nodiscard]] cv::Point2d centroid() const { return {m10 / m00, m01 / m00}; }
  /// Central moments μ_pq = Σ (x − x̄)^p (y − ȳ)^q B, px^(2 + p + q); m00 must be > 0. They come
  /// from the raw moments, so rounding leaves an absolute error of about 1e-16 m00 R² (R the
  /// largest pixel coordinate): 1e-8 m00 px² in a 10⁴ px frame, more for blobs far off the origin.
  [[nodiscard]] double mu20() const { return std::max(0.0, m20 - m10 * m10 / m00); }
  [[nodiscard]] double mu02() const { return std::max(0.0, m02 - m01 * m01 / m00); }
  [[nodiscard]] double mu11() const { return m11 - m10 * m01 / m00; }

  /// Principal-axis angle γ = ½ atan2(2 μ11, μ20 − μ02), rad, in [−π/2, π/2], measured from
  /// the image x axis toward the y axis (clockwise on the screen, since y points down). 002
  /// prints γ = ½ atan(2 m11 / (m20 − m02)) with raw moments: that form depends on where the
  /// image origin is and loses the quadrant; the central-moment atan2 is the standard one. A
  /// blob with μ11 = 0 and μ20 = μ02 (a disk, a square) has no principal axis: γ = 0.
  [[nodiscard]] double orientation() const { return 0.5 * std::atan2(2.0 * mu11(), mu20() - mu02()); }
};

/// A bounding box aligned with an angle: its centre, the angle of its first side and the
/// extents along that side (width) and across it (height), px.
struct OrientedBox {
  cv::Point2d centre;   ///< px
  double angle = 0.0;   ///< rad, direction of the width side from the image x axis (toward y)
  double width = 0.0;   ///< extent along (cos angle, sin angle), px (B_width of Table 1)
  double height = 0.0;  ///< extent along (−sin angle, cos angle), px (B_height of Table 1)
};

/// The bounding box of a set of pixels along a given angle, grown run by run: each pixel is a
/// unit square, so its projection on the unit axis u spans ±(|u_x| + |u_y|)/2 around its centre,
/// and on a row the extreme projections of a run are those of its end pixels.
class BoxExtents {
 public:
  /// A box along the image x axis.
  BoxExtents() : BoxExtents(0.0) {}
  /// \param angle the box's angle, rad (finite).
  explicit BoxExtents(double angle)
      : angle_(angle), c_(std::cos(angle)), s_(std::sin(angle)), half_((std::abs(c_) + std::abs(s_)) / 2.0) {}

  /// Adds the pixels x0 … x1 (inclusive) of row y.
  void add_run(int y, int x0, int x1) {
    const double yy = y;
    for (const double x : {static_cast<double>(x0), static_cast<double>(x1)}) {
      const double u = x * c_ + yy * s_, v = -x * s_ + yy * c_;
      u_lo_ = std::min(u_lo_, u);
      u_hi_ = std::max(u_hi_, u);
      v_lo_ = std::min(v_lo_, v);
      v_hi_ = std::max(v_hi_, v);
    }
  }

  /// Adds a point of a polygon (no pixel extent).
  void add_point(double x, double y) {
    const double u = x * c_ + y * s_, v = -x * s_ + y * c_;
    u_lo_ = std::min(u_lo_, u);
    u_hi_ = std::max(u_hi_, u);
    v_lo_ = std::min(v_lo_, v);
    v_hi_ = std::max(v_hi_, v);
    points_ = true;
  }

  [[nodiscard]] bool empty() const { return u_lo_ > u_hi_; }

  /// The box; empty() must be false.
  [[nodiscard]] OrientedBox box() const {
    const double h = points_ ? 0.0 : half_;
    OrientedBox b;
    b.angle = angle_;
    b.width = u_hi_ - u_lo_ + 2.0 * h;
    b.height = v_hi_ - v_lo_ + 2.0 * h;
    const double uc = (u_lo_ + u_hi_) / 2.0, vc = (v_lo_ + v_hi_) / 2.0;
    b.centre = {uc * c_ - vc * s_, uc * s_ + vc * c_};
    return b;
  }

 private:
  double angle_, c_, s_, half_;
  double u_lo_ = HUGE_VAL, u_hi_ = -HUGE_VAL, v_lo_ = HUGE_VAL, v_hi_ = -HUGE_VAL;
  bool points_ = false;
};

/// Topology bits of F5 (002 Table 1): a salient neighbour to the left, right, above, below.
enum TopologyBit : std::uint8_t { topology_left = 1, topology_right = 2, topology_up = 4, topology_down = 8 };

/// The saliency features of one blob (002 Table 1).
struct BlobFeatures {
  BlobMoments moments;                               ///< eq. (5), px units
  cv::Point2d centroid;                              ///< F1 = (m10/m00, m01/m00), px
  double area = 0.0;                                 ///< F2 = m00, px² (pixels of a mask)
  OrientedBox box;                                   ///< the bounding box aligned with γ
  double aspect = 0.0;                               ///< F3 = B_height / B_width (across / along γ)
  Eigen::Vector2d neck = Eigen::Vector2d::Zero();    ///< F4 = (α, β), neck pitch and yaw, rad
  std::uint8_t topology = 0;                         ///< F5, TopologyBit flags (assign_topology())
};

/// Which neighbours count for F5: a blob t is a neighbour of s when their centroids are at
/// most radius_factor · max(B_width, B_height) of s apart; its direction is the dominant axis of
/// c_t − c_s (left/right when |Δx| >= |Δy|, else up/down; image y points down).
struct TopologyParams {
  double radius_factor = 1.5;  ///< in (0, 1e6]
  void validate() const {
    check::in_range(radius_factor, 1e-300, 1e6, "TopologyParams::validate", "radius_factor");
  }
};

namespace detail {

constexpr double kMaxBlobCoordinate = 1e7;  // |pixel coordinate| bound: sums stay exact in double

// Per-row sums of a CV_8UC1 row (nonzero = blob): s0 = Σ b, s1 = Σ b x, s2 = Σ b x², first/last
// blob column (first > last when the row is empty). Columns go in chunks of 1024 whose sums fit
// int32 (x' < 2^10, Σ x'² < 2^30); the inner loop has no branch and vectorises.
struct RowSums {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  int first = INT_MAX, last = -1;
};

inline RowSums row_sums(const std::uint8_t* row, int n) {
  RowSums r;
  for (int base = 0; base < n; base += 1024) {
    const int len = std::min(1024, n - base);
    std::int32_t c0 = 0, c1 = 0, c2 = 0, lo = INT_MAX, hi = -1;
    for (std::int32_t i = 0; i < len; ++i) {
      const std::int32_t m = -static_cast<std::int32_t>(row[base + i] != 0);  // 0 or all ones
      c0 -= m;
      c1 += i & m;
      c2 += (i * i) & m;
      lo = std::min(lo, (i & m) | (INT_MAX & ~m));
      hi = std::max(hi, (i & m) | ~m);
    }
    if (c0 == 0) continue;
    const double b = base;
    r.s0 += c0;
    r.s1 += c1 + b * c0;                             // Σ (x' + b)
    r.s2 += c2 + 2.0 * b * c1 + b * b * c0;          // Σ (x' + b)²
    r.first = std::min(r.first, base + lo);
    r.last = std::max(r.last, base + hi);
  }
  return r;
}

inline void check_neck(const Eigen::Vector2d& neck, const char* function) {
  check::finite(neck, function, "neck");
}

inline BlobFeatures finish_features(const BlobMoments& m, const OrientedBox& box, const Eigen::Vector2d& neck) {
  BlobFeatures f;
  f.moments = m;
  f.centroid = m.centroid();
  f.area = m.m00;
  f.box = box;
  f.aspect = box.width > 0.0 ? box.height / box.width : 0.0;
  f.neck = neck;
  return f;
}

template <typename Point>
BlobFeatures contour_features(const std::vector<Point>& contour, const Eigen::Vector2d& neck) {
  constexpr const char* fn = "blob_features";
  if (contour.size() < 3) {
    check::fail(fn, "contour", "must have at least 3 vertices", std::to_string(contour.size()) + " vertices");
  }
  check_neck(neck, fn);
  for (std::size_t i = 0; i < contour.size(); ++i) {
    const double x = contour[i].x, y = contour[i].y;
    if (!(std::abs(x) <= kMaxBlobCoordinate && std::abs(y) <= kMaxBlobCoordinate)) {
      check::fail(fn, "contour", "must have finite vertices within 1e7 px",
                  "(" + check::to_text(x) + ", " + check::to_text(y) + ") at index " + std::to_string(i));
    }
  }
  // Green's theorem over the closed polygon; a clockwise polygon gives negative sums.
  BlobMoments m;
  const double ox = contour[0].x, oy = contour[0].y;  // relative to the first vertex, then shifted back
  for (std::size_t i = 0; i < contour.size(); ++i) {
    const std::size_t j = i + 1 == contour.size() ? 0 : i + 1;
    const double xi = contour[i].x - ox, yi = contour[i].y - oy, xj = contour[j].x - ox, yj = contour[j].y - oy;
    const double a = xi * yj - xj * yi;
    m.m00 += a / 2.0;
    m.m10 += (xi + xj) * a / 6.0;
    m.m01 += (yi + yj) * a / 6.0;
    m.m20 += (xi * xi + xi * xj + xj * xj) * a / 12.0;
    m.m02 += (yi * yi + yi * yj + yj * yj) * a / 12.0;
    m.m11 += (xi * yj + 2.0 * xi * yi + 2.0 * xj * yj + xj * yi) * a / 24.0;
  }
  if (m.m00 < 0.0) {
    m.m00 = -m.m00, m.m10 = -m.m10, m.m01 = -m.m01, m.m20 = -m.m20, m.m11 = -m.m11, m.m02 = -m.m02;
  }
  // A polygon with no area has no centroid; 1e-9 px² guards rounding of collinear vertices.
  if (!(m.m00 > 1e-9)) check::fail(fn, "contour", "must enclose a positive area", check::to_text(m.m00) + " px²");
  // Shift the origin back: m_pq about (0, 0) from the moments about (ox, oy).
  BlobMoments s;
  s.m00 = m.m00;
  s.m10 = m.m10 + ox * m.m00;
  s.m01 = m.m01 + oy * m.m00;
  s.m20 = m.m20 + 2.0 * ox * m.m10 + ox * ox * m.m00;
  s.m02 = m.m02 + 2.0 * oy * m.m01 + oy * oy * m.m00;
  s.m11 = m.m11 + ox * m.m01 + oy * m.m10 + ox * oy * m.m00;
  BoxExtents extents(s.orientation());
  for (const Point& p : contour) extents.add_point(p.x, p.y);
  return finish_features(s, extents.box(), neck);
}

}  // namespace detail

/// Features F1–F4 of the blob in `mask` (CV_8UC1, nonzero = blob; any stride, e.g. a view into
/// a larger image), with `offset` the mask's top-left pixel in the frame (coordinates are frame
/// pixels) and `neck` the posture (α, β) at the frame's time (F4). F5 is left 0 (see
/// assign_topology()). The box is aligned with the principal axis γ (Table 1's "oriented
/// minimum bounding box" read as the box along γ, which the text defines; it is the minimum-area
/// box of a rectangle or an ellipse) and bounds the pixel squares. One vectorised pass over
/// the mask for eq. (5) and the blob's column range, a second over its bounding rows for the
/// box; allocates nothing.
/// \throws InvalidArgument when the mask is empty, not CV_8UC1 or holds no blob pixel, when
/// |offset| or a frame coordinate exceeds 1e7 px, or when neck is not finite.
inline BlobFeatures blob_features(const cv::Mat& mask, const Eigen::Vector2d& neck = Eigen::Vector2d::Zero(),
                                  cv::Point offset = {0, 0}) {
  constexpr const char* fn = "blob_features";
  check::image_type(mask, CV_8UC1, fn, "mask");
  detail::check_neck(neck, fn);
  const double reach_x = std::abs(static_cast<double>(offset.x)) + mask.cols, reach_y = std::abs(static_cast<double>(offset.y)) + mask.rows;
  if (reach_x > detail::kMaxBlobCoordinate || reach_y > detail::kMaxBlobCoordinate) {
    check::fail(fn, "offset", "must keep frame coordinates within 1e7 px",
                "(" + std::to_string(offset.x) + ", " + std::to_string(offset.y) + ") for a " + check::to_text(mask.size()) + " mask");
  }
  BlobMoments m;
  int y_lo = INT_MAX, y_hi = -1, x_lo = INT_MAX, x_hi = -1;
  for (int y = 0; y < mask.rows; ++y) {
    const detail::RowSums r = detail::row_sums(mask.ptr<std::uint8_t>(y), mask.cols);
    if (r.s0 == 0.0) continue;
    const double yy = static_cast<double>(y) + offset.y, ox = offset.x;
    const double s1 = r.s1 + ox * r.s0;                             // Σ (x + ox)
    const double s2 = r.s2 + 2.0 * ox * r.s1 + ox * ox * r.s0;      // Σ (x + ox)²
    m.m00 += r.s0;
    m.m10 += s1;
    m.m01 += yy * r.s0;
    m.m20 += s2;
    m.m11 += yy * s1;
    m.m02 += yy * yy * r.s0;
    y_lo = std::min(y_lo, y);
    y_hi = y;
    x_lo = std::min(x_lo, r.first);
    x_hi = std::max(x_hi, r.last);
  }
  if (m.m00 == 0.0) check::fail(fn, "mask", "must hold at least one blob pixel", "none");
  BoxExtents extents(m.orientation());
  for (int y = y_lo; y <= y_hi; ++y) {  // the extreme pixels of each row, within the blob's columns
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    int first = x_lo;
    while (first <= x_hi && row[first] == 0) ++first;
    if (first > x_hi) continue;
    int last = x_hi;
    while (row[last] == 0) --last;
    extents.add_run(y + offset.y, first + offset.x, last + offset.x);
  }
  return detail::finish_features(m, extents.box(), neck);
}

/// Features F1–F4 of the blob bounded by a closed polygon (e.g. from cv::findContours), in frame
/// pixels: moments by Green's theorem (the polygon's area, not a pixel count: the polygon
/// through the centres of the boundary pixels of a w × h rectangle has area (w − 1)(h − 1)), the
/// box along γ through the extreme vertices. Either orientation.
/// \throws InvalidArgument when the contour has fewer than 3 vertices, a vertex is not finite
/// or beyond 1e7 px, the polygon encloses no area, or neck is not finite.
inline BlobFeatures blob_features(const std::vector<cv::Point>& contour, const Eigen::Vector2d& neck = Eigen::Vector2d::Zero()) {
  return detail::contour_features(contour, neck);
}
/// The same for a polygon with sub-pixel vertices.
inline BlobFeatures blob_features(const std::vector<cv::Point2d>& contour, const Eigen::Vector2d& neck = Eigen::Vector2d::Zero()) {
  return detail::contour_features(contour, neck);
}

/// Features F1–F4 from moments and a box accumulated by the caller (e.g. run by run from a
/// connected-component labelling, with BlobMoments::add_run and BoxExtents(m.orientation())).
/// \throws InvalidArgument when m00 <= 0 or a moment, the box or neck is not finite.
inline BlobFeatures blob_features(const BlobMoments& moments, const OrientedBox& box,
                                  const Eigen::Vector2d& neck = Eigen::Vector2d::Zero()) {
  constexpr const char* fn = "blob_features";
  for (const double v : {moments.m00, moments.m10, moments.m01, moments.m20, moments.m11, moments.m02}) {
    check::finite(v, fn, "moments");
  }
  if (!(moments.m00 > 0.0)) check::fail(fn, "moments.m00", "must be > 0", check::to_text(moments.m00));
  for (const double v : {box.centre.x, box.centre.y, box.angle, box.width, box.height}) check::finite(v, fn, "box");
  if (box.width < 0.0 || box.height < 0.0) {
    check::fail(fn, "box", "must have non-negative extents", check::to_text(box.width) + " x " + check::to_text(box.height));
  }
  detail::check_neck(neck, fn);
  return detail::finish_features(moments, box, neck);
}

/// F5 of blob `self` among `count` blobs (002 Table 1: the 4-bit code of salient neighbours).
/// \throws InvalidArgument when blobs is null with count > 0, self >= count, or params are invalid.
inline std::uint8_t vicinity_code(const BlobFeatures* blobs, std::size_t count, std::size_t self,
                                  const TopologyParams& params = {}) {
  constexpr const char* fn = "vicinity_code";
  params.validate();
  if (blobs == nullptr && count > 0) check::fail(fn, "blobs", "must not be null when count > 0", "null");
  if (self >= count) check::fail(fn, "self", "must be < count = " + std::to_string(count), std::to_string(self));
  const BlobFeatures& s = blobs[self];
  const double radius = params.radius_factor * std::max(s.box.width, s.box.height);
  std::uint8_t code = 0;
  for (std::size_t t = 0; t < count; ++t) {
    if (t == self) continue;
    const double dx = blobs[t].centroid.x - s.centroid.x, dy = blobs[t].centroid.y - s.centroid.y;
    if (!(dx * dx + dy * dy <= radius * radius) || (dx == 0.0 && dy == 0.0)) continue;
    if (std::abs(dx) >= std::abs(dy)) {
      code |= dx < 0.0 ? topology_left : topology_right;
    } else {
      code |= dy < 0.0 ? topology_up : topology_down;
    }
  }
  return code;
}

/// Sets F5 of every blob of the set (the saliency set S of Table 1). O(count²), no allocation.
inline void assign_topology(BlobFeatures* blobs, std::size_t count, const TopologyParams& params = {}) {
  params.validate();
  if (blobs == nullptr && count > 0) check::fail("assign_topology", "blobs", "must not be null when count > 0", "null");
  for (std::size_t i = 0; i < count; ++i) blobs[i].topology = vicinity_code(blobs, count, i, params);
}

inline void assign_topology(std::vector<BlobFeatures>& blobs, const TopologyParams& params = {}) {
  assign_topology(blobs.data(), blobs.size(), params);
}

}  // namespace sensorimotor
