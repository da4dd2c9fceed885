#pragma once
/// \file
/// Ego-cylinder localisation ζ of a box-shaped object from the salient trapezoid of its tracked
/// face (002 §3, Fig. 2).

#include <sensorimotor/approach/ego.hpp>
#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <optional>
#include <vector>

namespace sensorimotor {

/// The rough geometric model of the tracked face: a vertical rectangle of `width` × `height`
/// (m) whose centre is `centre_height` above the ground (ι, constant: 002 §3).
struct FaceModel {
  double width = 0.06;
  double height = 0.10;
  double centre_height = 0.30;
  void validate() const {
    constexpr const char* fn = "FaceModel::validate";
    check::in_range(width, 1e-6, 1e3, fn, "width");
    check::in_range(height, 1e-6, 1e3, fn, "height");
    check::in_range(centre_height, -1e3, 1e3, fn, "centre_height");
  }
};

/// The image corners of the face, px (left/right as seen in the image).
struct FaceTrapezoid {
  cv::Point2d top_left, top_right, bottom_left, bottom_right;
};

/// Localises a face from its blob (002 §3: "fitting the salient trapezoid to a rough geometric
/// model of the object").
///
/// Trapezoid: the blob's four boundaries are fitted by least-squares lines — the top and bottom
/// ones (the pixel edges above the topmost and below the bottommost pixel of each column) as
/// v(u), the left and right ones (the pixel edges beside the leftmost and rightmost pixel of
/// each row) as u(v) — each refitted once without residuals beyond max(1 px, 2.5 rms). A side's
/// ends belong to its neighbours (the first columns of a face whose left edge slants have that
/// edge as their bottom boundary), so the left and right lines are fitted over the rows between
/// the top and bottom lines and those over the columns between the left and right lines, one
/// pixel in, alternately (twice, starting from the rows with an eighth trimmed at each end). The
/// corners are the intersections of these lines, so a face seen off-centre by a pitched
/// camera (whose vertical edges slant in the image) is a general quadrilateral; every column
/// and row contributes, so the corners are sub-pixel even when the face is a few pixels wide.
///
/// 3-D: each corner's ray (NeckCamera) meets the horizontal plane of its edge, z = ι ± height/2;
/// the left and right vertical edges are the averages of their top and bottom points weighted by
/// the squared vertical component of the ray (an intersection is as precise as the ray is steep;
/// a ray that does not reach its plane in front of the camera has weight 0). The face centre is
/// the mid-point of the two edges: ρ and θ in G; φ is the yaw of the inward normal J (R − L)
/// (J the +90° rotation); ι is the model's. No answer (std::nullopt) when the blob has fewer than
/// two usable columns or rows, the lines are near parallel, an edge has no usable corner, or the
/// measured width is outside [0.4, 2.5] × the model's (two merged blobs, a blob cut by the image
/// border).
class FaceLocaliser {
 public:
  /// \throws InvalidArgument when the camera or the model is invalid.
  FaceLocaliser(const NeckCamera& camera, const FaceModel& model)
      : camera_((camera.validate(), camera)), model_((model.validate(), model)) {}

  /// The trapezoid from the blob's extents: for column u0 + j (j < n_cols), top[j] and bottom[j]
  /// are the rows of its topmost and bottommost pixels; for row v0 + i (i < n_rows), left[i] and
  /// right[i] the columns of its leftmost and rightmost pixels (first > last: no pixel). No
  /// allocation.
  /// \throws InvalidArgument when a count is negative or an array is null with a positive count.
  [[nodiscard]] static std::optional<FaceTrapezoid> fit_extents(const int* top, const int* bottom, int u0, int n_cols,
                                                                 const int* left, const int* right, int v0, int n_rows) {
    constexpr const char* fn = "FaceLocaliser::fit_extents";
    if (n_cols < 0) check::fail(fn, "n_cols", "must be >= 0", std::to_string(n_cols));
    if (n_rows < 0) check::fail(fn, "n_rows", "must be >= 0", std::to_string(n_rows));
    if (n_cols > 0 && (top == nullptr || bottom == nullptr)) check::fail(fn, "top, bottom", "must not be null when n_cols > 0", "null");
    if (n_rows > 0 && (left == nullptr || right == nullptr)) check::fail(fn, "left, right", "must not be null when n_rows > 0", "null");
    // Where each side can be fitted: a side's ends belong to the neighbouring sides (a slanted
    // left edge is the bottom boundary of the first columns), so the top and bottom lines are fitted
    // over the columns between the left and right lines, and those over the rows between the top
    // and bottom lines, alternately, twice.
    int c_first, c_last, r_first, r_last;
    if (!extent(top, bottom, n_cols, c_first, c_last) || !extent(left, right, n_rows, r_first, r_last)) return std::nullopt;
    Line top_line, bottom_line, left_line, right_line;
    double r_lo = v0 + r_first, r_hi = v0 + r_last;
    for (int round = 0; round < 2; ++round) {
      const double trim_rows = round == 0 ? (r_hi - r_lo) / 8.0 : 1.0;
      if (!fit_side(left, right, v0, n_rows, true, r_lo + trim_rows, r_hi - trim_rows, left_line) ||
          !fit_side(left, right, v0, n_rows, false, r_lo + trim_rows, r_hi - trim_rows, right_line)) {
        return std::nullopt;
      }
      const double v_top = v0 + r_first, v_bottom = v0 + r_last;
      const double c_lo = std::max(left_line.at(v_top), left_line.at(v_bottom)) + 1.0;
      const double c_hi = std::min(right_line.at(v_top), right_line.at(v_bottom)) - 1.0;
      if (!fit_side(top, bottom, u0, n_cols, true, c_lo, c_hi, top_line) ||
          !fit_side(top, bottom, u0, n_cols, false, c_lo, c_hi, bottom_line)) {
        return std::nullopt;
      }
      const double u_left = u0 + c_first, u_right = u0 + c_last;
      r_lo = std::max(top_line.at(u_left), top_line.at(u_right)) + 1.0;
      r_hi = std::min(bottom_line.at(u_left), bottom_line.at(u_right)) - 1.0;
    }
    FaceTrapezoid t;
    if (!meet(top_line, left_line, t.top_left) || !meet(top_line, right_line, t.top_right) ||
        !meet(bottom_line, left_line, t.bottom_left) || !meet(bottom_line, right_line, t.bottom_right)) {
      return std::nullopt;
    }
    return t;
  }

  /// The trapezoid of the blob in `mask` (CV_8UC1, nonzero = blob) whose top-left pixel is
  /// `offset` in the frame. Allocates only when the mask is wider than any before.
  /// \throws InvalidArgument when the mask is empty or not CV_8UC1, or |offset| exceeds 1e7 px.
  [[nodiscard]] std::optional<FaceTrapezoid> fit(const cv::Mat& mask, cv::Point offset = {0, 0}) {
    constexpr const char* fn = "FaceLocaliser::fit";
    check::image_type(mask, CV_8UC1, fn, "mask");
    if (std::abs(static_cast<double>(offset.x)) + mask.cols > 1e7 || std::abs(static_cast<double>(offset.y)) + mask.rows > 1e7) {
      check::fail(fn, "offset", "must keep frame coordinates within 1e7 px", "(" + std::to_string(offset.x) + ", " + std::to_string(offset.y) + ")");
    }
    if (top_.size() < static_cast<std::size_t>(mask.cols)) {
      top_.resize(static_cast<std::size_t>(mask.cols));
      bottom_.resize(static_cast<std::size_t>(mask.cols));
    }
    if (left_.size() < static_cast<std::size_t>(mask.rows)) {
      left_.resize(static_cast<std::size_t>(mask.rows));
      right_.resize(static_cast<std::size_t>(mask.rows));
    }
    std::fill(top_.begin(), top_.begin() + mask.cols, INT_MAX);
    std::fill(bottom_.begin(), bottom_.begin() + mask.cols, INT_MIN);
    for (int y = 0; y < mask.rows; ++y) {
      const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
      const int yy = y + offset.y;
      int first = INT_MAX, last = INT_MIN;
      for (int x = 0; x < mask.cols; ++x) {
        if (row[x] == 0) continue;
        top_[static_cast<std::size_t>(x)] = std::min(top_[static_cast<std::size_t>(x)], yy);
        bottom_[static_cast<std::size_t>(x)] = std::max(bottom_[static_cast<std::size_t>(x)], yy);
        first = std::min(first, x + offset.x);
        last = x + offset.x;
      }
      left_[static_cast<std::size_t>(y)] = first;
      right_[static_cast<std::size_t>(y)] = last;
    }
    return fit_extents(top_.data(), bottom_.data(), offset.x, mask.cols, left_.data(), right_.data(), offset.y, mask.rows);
  }

  /// ζ of the face whose image trapezoid is `t`, seen with the neck at `neck` = (α, β), rad.
  /// \throws InvalidArgument on a non-finite corner or neck.
  [[nodiscard]] std::optional<EgoLocation> localise(const FaceTrapezoid& t, const Eigen::Vector2d& neck) const {
    constexpr const char* fn = "FaceLocaliser::localise";
    for (const cv::Point2d& p : {t.top_left, t.top_right, t.bottom_left, t.bottom_right}) {
      check::finite(p.x, fn, "trapezoid");
      check::finite(p.y, fn, "trapezoid");
    }
    check::finite(neck, fn, "neck");
    const Eigen::Vector3d c = camera_.centre(neck);
    const double z_top = model_.centre_height + model_.height / 2.0, z_bottom = model_.centre_height - model_.height / 2.0;
    Eigen::Vector2d left, right;
    if (!edge(c, t.top_left, t.bottom_left, z_top, z_bottom, neck, left) ||
        !edge(c, t.top_right, t.bottom_right, z_top, z_bottom, neck, right)) {
      return std::nullopt;
    }
    const Eigen::Vector2d across = right - left;
    const double width = across.norm();
    if (!(width >= 0.4 * model_.width && width <= 2.5 * model_.width)) return std::nullopt;
    const Eigen::Vector2d centre = (left + right) / 2.0;
    EgoLocation z;
    z.rho = centre.norm();
    z.theta = std::atan2(centre.y(), centre.x());
    z.iota = model_.centre_height;
    z.phi = std::atan2(across.x(), -across.y());  // J (R − L) = (−Δy, Δx)
    return z;
  }

  /// fit() then localise().
  [[nodiscard]] std::optional<EgoLocation> localise(const cv::Mat& mask, cv::Point offset, const Eigen::Vector2d& neck) {
    const std::optional<FaceTrapezoid> t = fit(mask, offset);
    if (!t) return std::nullopt;
    return localise(*t, neck);
  }

  [[nodiscard]] const NeckCamera& camera() const { return camera_; }
  [[nodiscard]] const FaceModel& model() const { return model_; }

 private:
  struct Line {
    double a = 0.0, b = 0.0, mean = 0.0;  // y = a + b (x − mean): v(u) for top/bottom, u(v) for left/right
    bool horizontal = true;                // v(u) when true
    [[nodiscard]] double at(double x) const { return a + b * (x - mean); }
  };

  // The first and last index with an extent (lo <= hi); false when fewer than two.
  static bool extent(const int* lo, const int* hi, int n, int& first, int& last) {
    first = -1, last = -1;
    for (int j = 0; j < n; ++j) {
      if (lo[j] <= hi[j]) {
        if (first < 0) first = j;
        last = j;
      }
    }
    return first >= 0 && last > first;
  }

  // One side of the blob from per-index extents lo[j] <= hi[j] at coordinate c0 + j, over the
  // coordinates in [from, to]: the side before the extents (lo − ½) when `low`, else the one after
  // them (hi + ½); then refitted once without outliers.
  static bool fit_side(const int* lo, const int* hi, int c0, int n, bool low, double from, double to, Line& out) {
    const int j0 = std::max(0, static_cast<int>(std::ceil(std::max(from - c0, -1.0)))), j1 = std::min(n - 1, static_cast<int>(std::floor(std::min(to - c0, 1e9))));
    if (j1 - j0 < 1) return false;
    const auto value = [&](int j) { return low ? lo[j] - 0.5 : hi[j] + 0.5; };
    double threshold = HUGE_VAL;
    Line line;
    for (int pass = 0; pass < 2; ++pass) {
      double n_used = 0.0, sx = 0.0, sy = 0.0;
      for (int j = j0; j <= j1; ++j) {
        if (lo[j] > hi[j]) continue;
        const double x = c0 + j, y = value(j);
        if (pass == 1 && std::abs(y - line.at(x)) > threshold) continue;
        n_used += 1.0, sx += x, sy += y;
      }
      if (n_used < 2.0) {
        if (pass == 0) return false;
        break;  // a refit that drops too much keeps the first fit
      }
      const double xm = sx / n_used, ym = sy / n_used;
      double sxx = 0.0, sxy = 0.0;
      for (int j = j0; j <= j1; ++j) {
        if (lo[j] > hi[j]) continue;
        const double x = c0 + j, y = value(j);
        if (pass == 1 && std::abs(y - line.at(x)) > threshold) continue;
        sxx += (x - xm) * (x - xm);
        sxy += (x - xm) * (y - ym);
      }
      Line fitted;
      fitted.mean = xm;
      fitted.a = ym;
      fitted.b = sxx > 0.0 ? sxy / sxx : 0.0;
      if (pass == 0) {
        double rss = 0.0;
        for (int j = j0; j <= j1; ++j) {
          if (lo[j] > hi[j]) continue;
          const double r = value(j) - fitted.at(c0 + j);
          rss += r * r;
        }
        threshold = std::max(1.0, 2.5 * std::sqrt(rss / n_used));
      }
      line = fitted;
    }
    out = line;
    return true;
  }

  // The intersection of v = a_h + b_h (u − m_h) (top/bottom) and u = a_v + b_v (v − m_v) (left/right).
  static bool meet(const Line& h, const Line& v, cv::Point2d& out) {
    const double den = 1.0 - v.b * h.b;
    if (!(std::abs(den) > 0.1)) return false;  // near-parallel sides: no quadrilateral
    const double u = (v.a + v.b * (h.a - h.b * h.mean - v.mean)) / den;
    out = {u, h.at(u)};
    return std::isfinite(u) && std::isfinite(out.y);
  }

  // A vertical edge's ground position from its top and bottom corners.
  bool edge(const Eigen::Vector3d& c, const cv::Point2d& top, const cv::Point2d& bottom, double z_top, double z_bottom,
            const Eigen::Vector2d& neck, Eigen::Vector2d& out) const {
    double w_sum = 0.0;
    Eigen::Vector2d p_sum = Eigen::Vector2d::Zero();
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d d = camera_.ray(k == 0 ? top : bottom, neck);
      const double z = k == 0 ? z_top : z_bottom;
      if (std::abs(d.z()) < 1e-6) continue;
      const double t = (z - c.z()) / d.z();
      if (!(t > 0.0) || !(t < 1e3)) continue;
      const double w = d.z() * d.z();
      p_sum += w * (c + t * d).head<2>();
      w_sum += w;
    }
    if (!(w_sum > 0.0)) return false;
    out = p_sum / w_sum;
    return true;
  }

  NeckCamera camera_;
  FaceModel model_;
  std::vector<int> top_, bottom_, left_, right_;
};

}  // namespace sensorimotor
