#pragma once
/// \file
/// The unified single-viewpoint omnidirectional camera of Geyer and Daniilidis (003 §2, eq. 1–3).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cmath>
#include <optional>
#include <string>

namespace sensorimotor::egomotion {

/// Image → sphere Jacobian of a pixel: ∂P̂/∂(u, v), 3×2, in 1/px (003 eq. 3).
using SphereImageJacobian = Eigen::Matrix<double, 3, 2>;

/// The ξ/γ form of the same camera: Mei's unified model and OpenCV's `cv::omnidir`
/// (K = [γ₁ 0 u₀; 0 γ₂ v₀; 0 0 1], ξ, distortion D = 0), applied to P_mei = (X, Y, −Z).
struct MeiIntrinsics {
  double xi = 1.0;
  double gamma1 = 1.0;
  double gamma2 = 1.0;
  double u0 = 0.0;
  double v0 = 0.0;
};

/// A single-viewpoint omnidirectional camera: the Geyer–Daniilidis projection of a point to
/// the unit sphere and from the sphere to the image plane (003 eq. 1), plus pixel intrinsics.
///
/// Frame (the robot frame of 003 Fig. 4): origin at the single viewpoint C (the sphere centre),
/// Z along the mirror axis, pointing up, away from the floor; X right, Y forward. Units: a
/// point P in any length unit, pixels (u, v) with u right, v down.
///
///   normalised:  (x, y) = (l + m) / (l R − Z) · (X, Y),  R = |P|                     (eq. 1)
///   pixel:       u = c_x + f_x x,  v = c_y + f_y y
///   back-projection (eq. 2), A = l + m, ρ² = x² + y²:
///     k = (l A + sign(A) √(ρ² (1 − l²) + A²)) / (ρ² + A²),  P̂ = (k x, k y, l − A k).
///
/// Reading of eq. (2): the paper's Ẑ = ±√(1 − X̂² − Ŷ²) with "Ẑ < 0 iff |l + m| / l > ρ"
/// is the same point as Ẑ = l − A k (from x = A X̂ / (l − Ẑ)), which is used because it is
/// smooth across the horizon; the sign rule holds (Ẑ < 0 exactly inside the horizon circle
/// ρ = |A| / l), and project(back_project(x)) = x and back_project(project(P)) = P/|P| are
/// both tested to 1e-10.
///
/// The model's range: 0 ≤ l ≤ 1 (l = 0 a pinhole, l = 1 a parabolic mirror, between them
/// hyperbolic/elliptic mirrors and the usual fit of a spherical one), A = l + m ≠ 0 (a
/// negative A flips the image). A point is imaged when l R − Z > 0: for l < 1 the cone
/// Z/R ≥ l above the mirror is not.
///
/// ξ/γ form (MeiIntrinsics): ξ = l, γ₁ = f_x A, γ₂ = f_y A, (u₀, v₀) = (c_x, c_y), applied to
/// (X, Y, −Z): the paper's Z points from the mirror towards the scene's top, Mei's z towards
/// the mirror from the image, so the two frames differ by a reflection. from_mei() picks
/// A = 1 (m = 1 − ξ, f = γ), one of the equivalent (f, A) pairs: the pixels are the same.
///
/// The valid image is the mirror's ring ring_inner ≤ |(u, v) − (c_x, c_y)| ≤ ring_outer
/// (px): inside it the camera sees itself, outside it the mirror's rim.
class UnifiedCamera {
 public:
  struct Params {
    double l = 0.8;  ///< sphere centre to projection centre (eq. 1); the paper gives no value
    double m = 0.2;  ///< sphere centre to projection plane (eq. 1)
    double fx = 73.0, fy = 73.0;   ///< px per unit of normalised (x, y)
    double cx = 159.5, cy = 159.5;  ///< image centre, px
    double ring_inner = 20.0;   ///< px, the camera's own reflection inside it
    double ring_outer = 150.0;  ///< px, the mirror's rim
    /// \throws InvalidArgument when a value is not finite, l ∉ [0, 1], |l + m| < 1e-9,
    ///         f_x or f_y ≤ 0, ring_inner < 0 or ring_outer ≤ ring_inner.
    void validate() const;
  };

  UnifiedCamera() : UnifiedCamera(Params{}) {}
  explicit UnifiedCamera(const Params& params) : p_(params) { p_.validate(); }

  [[nodiscard]] const Params& params() const { return p_; }

  /// Pixel of P (eq. 1), or nothing when P is not imaged (l |P| − Z ≤ 1e-12 |P|).
  /// \throws InvalidArgument when P is not finite or is the viewpoint itself.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& P) const;

  /// The unit ray P̂ of a pixel (eq. 2); defined for every finite pixel.
  /// \throws InvalidArgument when the pixel is not finite.
  [[nodiscard]] Eigen::Vector3d back_project(const Eigen::Vector2d& pixel) const;

  /// J_sphere_image = ∂P̂/∂(u, v) at a pixel, the analytic 3×2 Jacobian of eq. (3) in 1/px:
  /// with k' = dk/d(ρ²) = (sign(A)(1 − l²)/(2√D) − k)/(ρ² + A²), D = ρ²(1 − l²) + A²,
  /// ∂P̂/∂x = (k + 2x²k', 2xy k', −2A x k'), ∂P̂/∂y = (2xy k', k + 2y²k', −2A y k'),
  /// divided by f_x and f_y. Sphere velocity = J_sphere_image · image velocity.
  /// \throws InvalidArgument when the pixel is not finite.
  [[nodiscard]] SphereImageJacobian flow_jacobian(const Eigen::Vector2d& pixel) const;

  /// True when the pixel lies in the mirror's valid ring (false for a non-finite pixel).
  [[nodiscard]] bool in_ring(double u, double v) const {
    const double du = u - p_.cx, dv = v - p_.cy;
    const double r2 = du * du + dv * dv;
    return r2 >= p_.ring_inner * p_.ring_inner && r2 <= p_.ring_outer * p_.ring_outer;
  }

  /// The ξ/γ (Mei, cv::omnidir) form of this camera (see the class comment).
  [[nodiscard]] MeiIntrinsics to_mei() const {
    const double A = p_.l + p_.m;
    return MeiIntrinsics{p_.l, p_.fx * A, p_.fy * A, p_.cx, p_.cy};
  }

  /// The camera of a ξ/γ form, with A = 1 and the given ring.
  /// \throws InvalidArgument as Params::validate (ξ ∉ [0, 1], γ ≤ 0, non-finite values).
  [[nodiscard]] static UnifiedCamera from_mei(const MeiIntrinsics& mei, double ring_inner, double ring_outer) {
    Params p;
    p.l = mei.xi;
    p.m = 1.0 - mei.xi;
    p.fx = mei.gamma1;
    p.fy = mei.gamma2;
    p.cx = mei.u0;
    p.cy = mei.v0;
    p.ring_inner = ring_inner;
    p.ring_outer = ring_outer;
    return UnifiedCamera(p);
  }

  /// A CV_8UC1 mask of `size`, 255 on the pixels whose centre lies in the ring.
  /// \throws InvalidArgument when size is empty or larger than 16384 × 16384.
  [[nodiscard]] cv::Mat ring_mask(cv::Size size) const;

 private:
  Params p_;
};

// ---- implementation ----

inline void UnifiedCamera::Params::validate() const {
  constexpr const char* fn = "UnifiedCamera::Params::validate";
  check::finite(l, fn, "l");
  check::finite(m, fn, "m");
  check::in_range(l, 0.0, 1.0, fn, "l");
  if (!(std::abs(l + m) >= 1e-9)) check::fail(fn, "l + m", "must be non-zero (|l + m| >= 1e-9)", check::to_text(l + m));
  check::positive(fx, fn, "fx");
  check::positive(fy, fn, "fy");
  check::finite(cx, fn, "cx");
  check::finite(cy, fn, "cy");
  check::non_negative(ring_inner, fn, "ring_inner");
  check::finite(ring_outer, fn, "ring_outer");
  if (!(ring_outer > ring_inner)) {
    check::fail(fn, "ring_outer", "must be > ring_inner (" + check::to_text(ring_inner) + ")", check::to_text(ring_outer));
  }
}

inline std::optional<Eigen::Vector2d> UnifiedCamera::project(const Eigen::Vector3d& P) const {
  constexpr const char* fn = "UnifiedCamera::project";
  check::finite(P, fn, "P");
  const double largest = P.cwiseAbs().maxCoeff();
  if (!(largest > 0.0)) check::fail(fn, "P", "must be a non-zero point", "|P| = 0");
  // eq. (1) depends on the ray only: taken from P scaled to a largest component of 1, it
  // stays finite for denormal points and for points whose norm overflows.
  const Eigen::Vector3d ray = (P / largest).normalized();
  const double den = p_.l - ray.z();
  if (!(den > 1e-12)) return std::nullopt;
  const double s = (p_.l + p_.m) / den;  // eq. (1)
  return Eigen::Vector2d(p_.cx + p_.fx * s * ray.x(), p_.cy + p_.fy * s * ray.y());
}

inline Eigen::Vector3d UnifiedCamera::back_project(const Eigen::Vector2d& pixel) const {
  check::finite(pixel, "UnifiedCamera::back_project", "pixel");
  const double x = (pixel.x() - p_.cx) / p_.fx, y = (pixel.y() - p_.cy) / p_.fy;
  const double A = p_.l + p_.m, rho2 = x * x + y * y;
  const double root = std::sqrt(rho2 * (1.0 - p_.l * p_.l) + A * A);
  const double k = (p_.l * A + std::copysign(root, A)) / (rho2 + A * A);  // eq. (2)
  return Eigen::Vector3d(k * x, k * y, p_.l - A * k);
}

inline SphereImageJacobian UnifiedCamera::flow_jacobian(const Eigen::Vector2d& pixel) const {
  check::finite(pixel, "UnifiedCamera::flow_jacobian", "pixel");
  const double x = (pixel.x() - p_.cx) / p_.fx, y = (pixel.y() - p_.cy) / p_.fy;
  const double A = p_.l + p_.m, rho2 = x * x + y * y, q = rho2 + A * A;
  const double root = std::sqrt(rho2 * (1.0 - p_.l * p_.l) + A * A);
  const double k = (p_.l * A + std::copysign(root, A)) / q;
  const double dk = (std::copysign(1.0 - p_.l * p_.l, A) / (2.0 * root) - k) / q;  // dk/d(ρ²)
  SphereImageJacobian J_sphere_image;                                                  // eq. (3)
  J_sphere_image.col(0) << (k + 2.0 * x * x * dk) / p_.fx, 2.0 * x * y * dk / p_.fx, -2.0 * A * x * dk / p_.fx;
  J_sphere_image.col(1) << 2.0 * x * y * dk / p_.fy, (k + 2.0 * y * y * dk) / p_.fy, -2.0 * A * y * dk / p_.fy;
  return J_sphere_image;
}

inline cv::Mat UnifiedCamera::ring_mask(cv::Size size) const {
  constexpr const char* fn = "UnifiedCamera::ring_mask";
  if (size.width <= 0 || size.height <= 0 || size.width > 16384 || size.height > 16384) {
    check::fail(fn, "size", "must be between 1x1 and 16384x16384", check::to_text(size));
  }
  cv::Mat mask(size, CV_8UC1);
  for (int v = 0; v < size.height; ++v) {
    auto* row = mask.ptr<unsigned char>(v);
    for (int u = 0; u < size.width; ++u) row[u] = in_ring(u, v) ? 255 : 0;
  }
  return mask;
}

}  // namespace sensorimotor::egomotion
