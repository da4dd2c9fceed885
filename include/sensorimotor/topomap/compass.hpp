#pragma once
/// \file
/// A visual compass for omnidirectional images: the rotation about the mirror's axis between two
/// images of nearby places, from the circular shift that best aligns their panoramic strips.

#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace sensorimotor::topomap {

/// The result of PanoramicCompass::rotation().
struct CompassReading {
  double angle = 0.0;      ///< α, rad, in [−max_angle, max_angle]
  double ssd = 0.0;        ///< the aligned strips' mean-removed normalised SSD, in [0, 1]
  double unshifted_ssd = 0.0;  ///< the same at α = 0
};

/// The result of PanoramicCompass::displacement(): where the live image was taken relative to
/// the reference's place, in the reference image's own axes (x right, y down as displayed),
/// over the distance of the scene (dimensionless: metres of offset per metre of depth).
struct DisplacementReading {
  double x = 0.0;         ///< p_x / D
  double y = 0.0;         ///< p_y / D
  double rotation = 0.0;  ///< the rotation the fit leaves beyond the angle it was given, rad
  int sectors = 0;        ///< sector shifts the fit used (over every band)
};

/// The rotation α (rad) of one omnidirectional image relative to another about the centre c of
/// the mirror ring (not in 003, whose robot runs a link's word open-loop; an addition so that the
/// navigation loop can hold a link's heading, as visual teach-and-repeat systems do).
///
/// Each image is unwrapped into a panoramic strip S(r_i, φ_j) = I(c + r_i (cos φ_j, sin φ_j)),
/// bilinear, for `rings` radii r_i evenly in [r_min, r_max] and `bins` angles φ_j = 2π j / bins
/// (image frame: x right, y down, so φ grows clockwise as displayed). A rotation of the scene
/// about the camera axis is a circular shift of the strip: if live(φ) = ref(φ − α), then
///   α̂ = argmin_s Σ_ij ((L_{i,j} − R_{i,j−s}) − m_s)²,  s ∈ [−max_shift, max_shift],
/// m_s the mean difference at shift s (mean removed, as ssd() with remove_mean, for lighting),
/// refined to sub-bin by the parabola through the least cost and its two neighbours;
/// α = 2π α̂ / bins. For a camera looking up at a mirror (or down, through one) a robot that
/// turns counter-clockwise seen from above turns the image one way; which way is the camera's
/// handedness, so the caller maps α to a heading with its own sign.
///
/// displacement() is a warping method of visual homing (after Franz et al., "Where did I take
/// that snapshot?", 1998; not in 003): a translation p of the viewpoint moves a scene point of
/// bearing φ (in the reference strip) and horizontal distance D to the bearing φ + δ(φ),
///   δ(φ) = (p_x sin φ − p_y cos φ) / D  (first order in |p| / D),
/// the same for every ring, as a ring is an elevation and the bearing is the ray's azimuth in
/// a central camera with a vertical axis. In each band of rings and each of `sectors` equal
/// sectors of the strip the shift δ_k that aligns the live sector with the reference is found as
/// rotation()'s (mean-removed SSD, searched over ±max_sector_shift about the given angle,
/// parabola refined), and δ(φ) = a + b sin φ + c cos φ is fitted to the sectors by least
/// squares weighted by each cost's curvature, at φ_k the sector's reference bearing; a band's
/// offset is (p_x, p_y) / D = (b, −c), and the reading the mean over the bands that have one.
/// D is taken equal in every direction (the warping method's assumption): the reading's
/// direction is the offset's, biased toward the nearer surfaces, and its size a fraction of it.
class PanoramicCompass {
 public:
  struct Params {
    cv::Size image_size{166, 166};  ///< CV_8UC1 images it reads
    cv::Point2d centre{83.0, 83.0};  ///< c, px
    double r_min = 20.0;             ///< px, > 0
    double r_max = 80.0;             ///< px, > r_min
    int rings = 16;                  ///< radii, in [1, 256]
    int bins = 360;                  ///< angles, in [8, 4096]
    double max_angle = 0.6;          ///< rad, searched each way, in (0, π]
    int sectors = 24;                ///< displacement(): sectors of the strip, in [6, 1024] (at most bins / 4 are used)
    int bands = 4;                   ///< displacement(): bands of rings, in [1, 256] (at most `rings` are used)
    double max_sector_shift = 0.2;   ///< displacement(): rad searched each way in a sector, in (0, π / 4]
    void validate() const {
      constexpr const char* fn = "PanoramicCompass::Params::validate";
      if (image_size.width < 1 || image_size.height < 1 || image_size.width > 4096 || image_size.height > 4096) {
        check::fail(fn, "image_size", "must be 1 to 4096 px a side", check::to_text(image_size));
      }
      check::finite(centre.x, fn, "centre.x");
      check::finite(centre.y, fn, "centre.y");
      check::positive(r_min, fn, "r_min");
      check::finite(r_max, fn, "r_max");
      if (!(r_max > r_min) || r_max > 8192.0) check::fail(fn, "r_max", "must exceed r_min and be at most 8192 px", check::to_text(r_max));
      check::in_range(rings, 1, 256, fn, "rings");
      check::in_range(bins, 8, 4096, fn, "bins");
      check::finite(max_angle, fn, "max_angle");
      if (!(max_angle > 0.0 && max_angle <= kPi)) check::fail(fn, "max_angle", "must be in (0, pi]", check::to_text(max_angle));
      check::in_range(sectors, 6, 1024, fn, "sectors");
      check::in_range(bands, 1, 256, fn, "bands");
      check::finite(max_sector_shift, fn, "max_sector_shift");
      if (!(max_sector_shift > 0.0 && max_sector_shift <= 0.25 * kPi)) {
        check::fail(fn, "max_sector_shift", "must be in (0, pi/4]", check::to_text(max_sector_shift));
      }
    }
  };

  explicit PanoramicCompass(const Params& params) : p_(params) {
    p_.validate();
    taps_.reserve(static_cast<std::size_t>(p_.rings) * static_cast<std::size_t>(p_.bins));
    for (int i = 0; i < p_.rings; ++i) {
      const double r = p_.rings == 1 ? 0.5 * (p_.r_min + p_.r_max) : p_.r_min + (p_.r_max - p_.r_min) * i / (p_.rings - 1);
      for (int j = 0; j < p_.bins; ++j) {
        const double phi = 2.0 * kPi * j / p_.bins;
        taps_.push_back(bilinear_taps(p_.image_size, p_.centre.x + r * std::cos(phi), p_.centre.y + r * std::sin(phi)));
      }
    }
    max_shift_ = std::max(1, std::min(p_.bins / 2, static_cast<int>(std::floor(p_.max_angle * p_.bins / (2.0 * kPi)))));
    sector_shift_ = std::max(1, static_cast<int>(std::floor(p_.max_sector_shift * p_.bins / (2.0 * kPi))));
    cost_.reserve(static_cast<std::size_t>(2 * std::max(max_shift_, sector_shift_) + 1));
  }

  [[nodiscard]] const Params& params() const { return p_; }

  /// The panoramic strip of `image` (CV_8UC1 of image_size) into `strip` (CV_32FC1, rings ×
  /// bins, reused when it has that size): bilinear in float (core/image.hpp's bilinear_taps),
  /// pixels outside the image reading 0. Allocates nothing when `strip` has its size.
  /// \throws InvalidArgument on another type or size.
  void unwrap(const cv::Mat& image, cv::Mat& strip) {
    check::image_type_size(image, CV_8UC1, p_.image_size, "PanoramicCompass::unwrap", "image");
    strip.create(p_.rings, p_.bins, CV_32FC1);
    const BilinearTaps* t = taps_.data();
    for (int i = 0; i < p_.rings; ++i) {
      float* row = strip.ptr<float>(i);
      for (int j = 0; j < p_.bins; ++j) row[j] = bilinear_sample(image, *t++);
    }
  }
  [[nodiscard]] cv::Mat unwrap(const cv::Mat& image) {
    cv::Mat strip;
    unwrap(image, strip);
    return strip;
  }

  /// α of `live` relative to `reference`, both strips from unwrap(); nothing when the least cost
  /// lies at the end of the search range (the rotation is larger than max_angle). Allocates
  /// nothing.
  /// \throws InvalidArgument when a strip is not CV_32FC1 rings × bins or holds a value outside
  ///         [0, 255] (NaN included), which no strip from unwrap() does.
  [[nodiscard]] std::optional<CompassReading> rotation(const cv::Mat& live, const cv::Mat& reference) {
    constexpr const char* fn = "PanoramicCompass::rotation";
    const cv::Size strip(p_.bins, p_.rings);
    check::image_type_size(live, CV_32FC1, strip, fn, "live");
    check::image_type_size(reference, CV_32FC1, strip, fn, "reference");
    check_grey(live, fn, "live");
    check_grey(reference, fn, "reference");
    const int n = 2 * max_shift_ + 1;
    cost_.assign(static_cast<std::size_t>(n), 0.0);
    for (int k = 0; k < n; ++k) {
      cost_[static_cast<std::size_t>(k)] = window_cost(live, reference, 0, p_.rings, 0, p_.bins, k - max_shift_);
    }
    const std::optional<Minimum> least = interior_minimum();
    if (!least) return std::nullopt;
    const int best = least->index;
    const double offset = least->offset, c1 = cost_[static_cast<std::size_t>(best)];
    CompassReading out;
    out.angle = 2.0 * kPi * (best - max_shift_ + offset) / p_.bins;
    out.ssd = c1;
    out.unshifted_ssd = cost_[static_cast<std::size_t>(max_shift_)];
    return out;
  }

  /// The live place's offset from the reference's (see the class comment) with the live strip
  /// turned back by `angle` (rad, e.g. rotation()'s); nothing when no band has sector shifts
  /// at six bearings or more to fit (textureless strips, shifts beyond max_sector_shift, or
  /// bins / 4 below 6). Allocates nothing.
  /// \throws InvalidArgument as rotation() on the strips, or on an angle that is not finite.
  [[nodiscard]] std::optional<DisplacementReading> displacement(const cv::Mat& live, const cv::Mat& reference, double angle) {
    constexpr const char* fn = "PanoramicCompass::displacement";
    const cv::Size strip(p_.bins, p_.rings);
    check::image_type_size(live, CV_32FC1, strip, fn, "live");
    check::image_type_size(reference, CV_32FC1, strip, fn, "reference");
    check::finite(angle, fn, "angle");
    check_grey(live, fn, "live");
    check_grey(reference, fn, "reference");
    const double bin = 2.0 * kPi / p_.bins;
    const double centre_shift = std::round(std::remainder(angle, 2.0 * kPi) / bin);
    const int s0 = static_cast<int>(centre_shift);
    const int n = 2 * sector_shift_ + 1;
    cost_.assign(static_cast<std::size_t>(n), 0.0);
    DisplacementReading out;
    int bands_fitted = 0;
    const int bands = std::min(p_.bands, p_.rings), sectors = std::min(p_.sectors, p_.bins / 4);
    for (int b = 0; b < bands; ++b) {
      const int r0 = b * p_.rings / bands, r1 = (b + 1) * p_.rings / bands;
      // Normal equations of δ = a + b sin φ + c cos φ, weighted.
      double m[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, v[3] = {0, 0, 0};
      int used = 0;
      for (int k = 0; k < sectors; ++k) {
        const int j0 = k * p_.bins / sectors, j1 = (k + 1) * p_.bins / sectors;
        for (int t = 0; t < n; ++t) {
          cost_[static_cast<std::size_t>(t)] = window_cost(live, reference, r0, r1, j0, j1, s0 + t - sector_shift_);
        }
        const std::optional<Minimum> least = interior_minimum();
        if (!least || !(least->curvature > 1e-12)) continue;
        const int best = least->index;
        const double offset = least->offset, curvature = least->curvature;
        const double delta = (best - sector_shift_ + s0 + offset) * bin - angle;  // beyond `angle`
        // The sector's centre in the live strip, turned back by its shift: the reference bearing.
        const double phi = 0.5 * (j0 + j1) * bin - angle - delta;
        const double basis[3] = {1.0, std::sin(phi), std::cos(phi)};
        for (int i = 0; i < 3; ++i) {
          v[i] += curvature * basis[i] * delta;
          for (int j = 0; j < 3; ++j) m[i][j] += curvature * basis[i] * basis[j];
        }
        ++used;
      }
      if (used < 6) continue;
      double sol[3];
      if (!solve3(m, v, sol)) continue;
      out.rotation += sol[0];
      out.x += sol[1];
      out.y -= sol[2];
      out.sectors += used;
      ++bands_fitted;
    }
    if (bands_fitted == 0) return std::nullopt;
    out.rotation /= bands_fitted;
    out.x /= bands_fitted;
    out.y /= bands_fitted;
    return out;
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;

  // Every value of a strip in [0, 255], as unwrap() writes them: outside, the costs leave [0, 1]
  // (one value of 3e4: ssd 412), cancel to 0 (1e30) or turn NaN.
  static void check_grey(const cv::Mat& strip, const char* fn, const char* argument) {
    for (int i = 0; i < strip.rows; ++i) {
      const float* row = strip.ptr<float>(i);
      for (int j = 0; j < strip.cols; ++j) {
        if (!(row[j] >= 0.0f && row[j] <= 255.0f)) {
          check::fail(fn, argument, "must hold grey levels in [0, 255] (a strip from unwrap())",
                      check::to_text(static_cast<double>(row[j])) + " at (" + std::to_string(i) + ", " + std::to_string(j) + ")");
        }
      }
    }
  }

  // The mean-removed normalised SSD of live(φ_j) against reference(φ_{j−s}) over rings
  // [r0, r1) and bins [j0, j1) of the live strip; summed row by row in the two runs where
  // j − s does not wrap.
  [[nodiscard]] double window_cost(const cv::Mat& live, const cv::Mat& reference, int r0, int r1, int j0, int j1, int s) const {
    const int bins = p_.bins;
    const int start = (((j0 - s) % bins) + bins) % bins;  // the reference bin of j0
    const int wrap = j0 + std::min(j1 - j0, bins - start);  // the first j whose source wraps to 0
    double sum = 0.0, sum_sq = 0.0;
    for (int i = r0; i < r1; ++i) {
      const float* l = live.ptr<float>(i);
      const float* r = reference.ptr<float>(i);
      double row_sum = 0.0, row_sq = 0.0;
      for (int j = j0; j < wrap; ++j) {
        const double d = static_cast<double>(l[j]) - r[start + (j - j0)];
        row_sum += d;
        row_sq += d * d;
      }
      for (int j = wrap; j < j1; ++j) {
        const double d = static_cast<double>(l[j]) - r[j - wrap];
        row_sum += d;
        row_sq += d * d;
      }
      sum += row_sum;
      sum_sq += row_sq;
    }
    const double count = static_cast<double>(r1 - r0) * (j1 - j0);
    return std::max(0.0, sum_sq - sum * sum / count) / (count * 255.0 * 255.0);
  }

  // The least of cost_ when it is not at either end, with the vertex of the parabola through it
  // and its two neighbours (offset in [−½, ½] bins, 0 when the curvature is not positive).
  struct Minimum {
    int index = 0;
    double offset = 0.0;
    double curvature = 0.0;
  };
  [[nodiscard]] std::optional<Minimum> interior_minimum() const {
    const int n = static_cast<int>(cost_.size());
    int best = 0;
    for (int k = 1; k < n; ++k) {
      if (cost_[static_cast<std::size_t>(k)] < cost_[static_cast<std::size_t>(best)]) best = k;
    }
    if (best == 0 || best == n - 1) return std::nullopt;
    const double c0 = cost_[static_cast<std::size_t>(best - 1)], c1 = cost_[static_cast<std::size_t>(best)],
                 c2 = cost_[static_cast<std::size_t>(best + 1)];
    Minimum out;
    out.index = best;
    out.curvature = c0 - 2.0 * c1 + c2;
    out.offset = out.curvature > 0.0 ? std::clamp(0.5 * (c0 - c2) / out.curvature, -0.5, 0.5) : 0.0;
    return out;
  }

  // Solves the symmetric 3 × 3 system m x = v by Cramer's rule; false when it is near singular
  // (the sectors do not span enough bearings).
  static bool solve3(const double m[3][3], const double v[3], double x[3]) {
    const auto det3 = [](double a00, double a01, double a02, double a10, double a11, double a12, double a20, double a21, double a22) {
      return a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20) + a02 * (a10 * a21 - a11 * a20);
    };
    const double d = det3(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    const double scale = m[0][0] * m[1][1] * m[2][2];
    if (!(scale > 0.0) || !(d > 1e-6 * scale)) return false;
    x[0] = det3(v[0], m[0][1], m[0][2], v[1], m[1][1], m[1][2], v[2], m[2][1], m[2][2]) / d;
    x[1] = det3(m[0][0], v[0], m[0][2], m[1][0], v[1], m[1][2], m[2][0], v[2], m[2][2]) / d;
    x[2] = det3(m[0][0], m[0][1], v[0], m[1][0], m[1][1], v[1], m[2][0], m[2][1], v[2]) / d;
    return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
  }

  Params p_;
  std::vector<BilinearTaps> taps_;  // of each strip sample, ring by ring
  int max_shift_ = 1;
  int sector_shift_ = 1;
  std::vector<double> cost_;  // scratch of rotation() and displacement(), reserved at construction
};

}  // namespace sensorimotor::topomap
