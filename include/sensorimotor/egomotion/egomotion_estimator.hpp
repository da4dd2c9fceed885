#pragma once
/// \file
/// Bruss–Horn egomotion on the unit sphere (003 §2, eq. 4–5).

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/egomotion/spherical_flow.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace sensorimotor::egomotion {

/// What an estimate is.
enum class EgomotionStatus {
  ok,                   ///< T (unit) and Ω estimated
  rotation_only,        ///< no translation in the flow: T = 0, Ω from the rotation-only fit
  too_few_vectors,      ///< fewer than Params::min_vectors: T = Ω = 0
  no_motion,            ///< the median |U| is at most Params::min_flow: T = Ω = 0
  degenerate_geometry,  ///< the rays lie on one great circle (or one point): T = Ω = 0
};

/// The camera's motion estimated from a spherical motion field (camera frame).
struct Egomotion {
  Eigen::Vector3d T = Eigen::Vector3d::Zero();      ///< translation direction, |T| = 1 (0 unless ok)
  Eigen::Vector3d Omega = Eigen::Vector3d::Zero();  ///< angular velocity, rad per U's time unit
  /// Root mean square of the eq. (5) residual over the inliers (ok), of |U − P̂ × Ω| over
  /// them (rotation_only), in rad per U's time unit; 0 otherwise.
  double residual = 0.0;
  std::size_t inliers = 0;  ///< vectors whose residual is within 3 robust deviations (+ 1e-9 median|U|)
  int iterations = 0;       ///< Gauss–Newton / reweighting iterations of the chosen start
  bool converged = false;   ///< the last step was below Params::tolerance
  EgomotionStatus status = EgomotionStatus::too_few_vectors;
  /// The evidence for translation: the median flow left by the rotation-only fit and the
  /// median flow-space residual of the full fit (|eq. (5)| / |P̂ × T|), rad per time unit.
  double rotation_only_flow = 0.0;
  double full_model_flow = 0.0;

  [[nodiscard]] bool translating() const { return status == EgomotionStatus::ok; }
};

/// Egomotion (T, Ω) of a camera from its spherical motion field, Bruss and Horn's
/// depth-free least squares on the unit sphere (003 §2).
///
/// For a static scene U(P̂) = ((T·P̂)P̂ − T)/R − Ω × P̂ (eq. 4); crossing with P̂ and dotting
/// with T removes the depth: eᵢ = T · (P̂ᵢ × (Uᵢ + Ω × P̂ᵢ)) = 0 (eq. 5). With cᵢ = P̂ᵢ × Uᵢ,
/// eᵢ = T·cᵢ + Ω·(T − (T·P̂ᵢ)P̂ᵢ): linear in Ω given T and in T given Ω.
///
/// - general mode: minimise Σ ρ(eᵢ/s) over |T| = 1 and Ω by Levenberg–Marquardt on
///   (T on the sphere through a 2-D tangent step, Ω ∈ ℝ³), from several starts — the linear
///   solution of eᵢ = T·cᵢ + P̂ᵢᵀ M P̂ᵢ (M symmetric, 9 unknowns, smallest eigenvector) and
///   fixed directions — each probed for 5 iterations; the one with the least median |eᵢ| is
///   refined to convergence;
/// - planar mode, for a differential robot whose camera axis is the rotation axis:
///   T = (cos φ, sin φ, 0), Ω = (0, 0, ω_z); ω_z is linear given φ, so φ is found on a 1°
///   grid of [0, π) from weighted moments and refined by Gauss–Newton on (φ, ω_z).
///
/// ρ is least squares, Huber or Cauchy (default) by iteratively reweighted least squares,
/// s = 1.4826 median|eᵢ| re-estimated at every iteration. eq. (5) holds for T and −T: the
/// sign is the one that gives most inliers a positive depth, 1/Rᵢ ∝ tᵢ·(Uᵢ + Ω × P̂ᵢ) > 0
/// with tᵢ = (T·P̂ᵢ)P̂ᵢ − T. Under a pure rotation eq. (5) holds for every T; the flow then
/// is explained by Ω alone: when the median flow left by the rotation-only fit
/// (Uᵢ ≈ P̂ᵢ × Ω) is at most translation_ratio times the full fit's median flow-space
/// residual |eᵢ|/|P̂ᵢ × T| (plus 1e-9 median|U|), the status is rotation_only and T = 0.
///
/// Units: U in rad per any time unit (the estimate's Ω is in the same); T is a direction.
/// Readings (the paper gives no solver): eq. (5) is minimised as printed, without Bruss and
/// Horn's 1/|P̂ × T| weighting; the rotation-only test and its ratio are this library's.
/// A call allocates nothing once its scratch buffers have grown to the flow's size.
class EgomotionEstimator {
 public:
  enum class Mode { general, planar };
  enum class Loss { least_squares, huber, cauchy };

  struct Params {
    Mode mode = Mode::general;
    Loss loss = Loss::cauchy;
    double loss_constant = 2.3849;    ///< c of the loss in units of s (Cauchy 2.3849, Huber 1.345)
    int max_iterations = 50;          ///< of the refined start (planar: reweightings)
    double tolerance = 1e-12;         ///< step (rad, and rad per time unit relative to 1 + |Ω|)
    int starts = 4;                   ///< general mode: the linear start plus starts − 1 fixed ones
    std::size_t min_vectors = 8;      ///< fewer: too_few_vectors
    double translation_ratio = 3.0;   ///< rotation-only test (see the class comment)
    double min_flow = 1e-12;          ///< median |U| at most this: no_motion
    double min_spread = 1e-3;         ///< √λ_min(mean P̂P̂ᵀ) below this: degenerate_geometry
    /// \throws InvalidArgument when a value is out of its range (positive constants and
    ///         iterations, starts in [1, 16], min_vectors ≥ 5, ratio ≥ 1, non-negative floors).
    void validate() const;
  };

  EgomotionEstimator() : EgomotionEstimator(Params{}) {}
  explicit EgomotionEstimator(const Params& params) : p_(params) { p_.validate(); }

  [[nodiscard]] const Params& params() const { return p_; }

  /// Estimates from P̂ᵢ, Uᵢ (equal lengths, P̂ᵢ unit to 1e-6, finite). The result is valid
  /// until the next call; the overload below writes into a caller-owned result.
  /// \throws InvalidArgument when the lengths differ, a value is not finite or a P̂ᵢ is not
  ///         a unit vector.
  const Egomotion& estimate(const SphereFlow& flow) {
    estimate(flow.points, flow.velocities, result_);
    return result_;
  }
  void estimate(const SphereFlow& flow, Egomotion& out) { estimate(flow.points, flow.velocities, out); }
  void estimate(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& velocities,
                Egomotion& out);

 private:
  static constexpr int kProbeIterations = 5;  // general mode: iterations each start is probed for

  struct Fit {
    Eigen::Vector3d T = Eigen::Vector3d::UnitY();
    Eigen::Vector3d Omega = Eigen::Vector3d::Zero();
    int iterations = 0;
    bool converged = false;
    double score = 0.0;
  };

  // Median of the first n values of `values` (reorders them).
  static double median(std::vector<double>& values, std::size_t n) {
    if (n == 0) return 0.0;
    auto mid = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(values.begin(), mid, values.begin() + static_cast<std::ptrdiff_t>(n));
    return *mid;
  }
  // eᵢ = T·(cᵢ + Ω − (P̂ᵢ·Ω) P̂ᵢ) = T·cᵢ + Ω·T − (P̂ᵢ·Ω)(P̂ᵢ·T), eq. (5); ot = Ω·T. In
  // scalars (the dot products in Eigen's order), for the per-iteration loops.
  static double residual(const Eigen::Vector3d& P, const Eigen::Vector3d& c, const Eigen::Vector3d& T,
                         const Eigen::Vector3d& Omega, double ot) {
    return (T.x() * c.x() + T.y() * c.y() + T.z() * c.z()) + ot -
           (P.x() * Omega.x() + P.y() * Omega.y() + P.z() * Omega.z()) * (P.x() * T.x() + P.y() * T.y() + P.z() * T.z());
  }
  void residuals(const Eigen::Vector3d& T, const Eigen::Vector3d& Omega) {
    const std::size_t n = P_->size();
    const double ot = Omega.dot(T);
    for (std::size_t i = 0; i < n; ++i) e_[i] = residual((*P_)[i], c_[i], T, Omega, ot);
  }
  double robust_scale() {
    const std::size_t n = P_->size();
    for (std::size_t i = 0; i < n; ++i) abs_[i] = std::abs(e_[i]);
    return 1.4826 * median(abs_, n);
  }
  // The IRLS weights wᵢ of the loss at eᵢ / (c s): 1 (least squares), min(1, 1/z) (Huber),
  // 1/(1 + z²) (Cauchy), z = |eᵢ| / (c s); one loop the compiler vectorises, with the
  // division by c s taken out as a multiplication by its inverse.
  void reweight(double scale) {
    const std::size_t n = P_->size();
    double* w = w_.data();
    const double* e = e_.data();
    if (p_.loss == Loss::least_squares || !(scale > 0.0)) {
      std::fill(w, w + n, 1.0);
      return;
    }
    const double inv = 1.0 / (p_.loss_constant * scale);
    if (p_.loss == Loss::huber) {
      for (std::size_t i = 0; i < n; ++i) {
        const double z = std::abs(e[i]) * inv;
        w[i] = z <= 1.0 ? 1.0 : 1.0 / z;
      }
      return;
    }
    const double inv2 = inv * inv;
    for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (1.0 + e[i] * e[i] * inv2);
  }
  // Ω minimising Σ wᵢ eᵢ² for a fixed T (3×3 normal equations; planar: ω_z only).
  Eigen::Vector3d solve_omega(const Eigen::Vector3d& T) const;
  Eigen::Vector3d linear_start() const;
  Fit start_general(const Eigen::Vector3d& T0);
  void fit_general(Fit& fit, int iterations);
  Fit fit_planar();
  Eigen::Vector3d fit_rotation_only(double& flow_left);

  Params p_;
  Egomotion result_;
  const std::vector<Eigen::Vector3d>* P_ = nullptr;
  const std::vector<Eigen::Vector3d>* U_ = nullptr;
  std::vector<Eigen::Vector3d> c_;
  std::vector<double> e_, w_, abs_, trial_;
};

// ---- implementation ----

inline void EgomotionEstimator::Params::validate() const {
  constexpr const char* fn = "EgomotionEstimator::Params::validate";
  check::positive(loss_constant, fn, "loss_constant");
  check::at_least(max_iterations, 1, fn, "max_iterations");
  if (max_iterations > 100000) check::fail(fn, "max_iterations", "must be <= 100000", std::to_string(max_iterations));
  check::non_negative(tolerance, fn, "tolerance");
  check::in_range(starts, 1, 16, fn, "starts");
  check::at_least(static_cast<long long>(min_vectors), 5, fn, "min_vectors");
  if (!(translation_ratio >= 1.0) || !std::isfinite(translation_ratio)) {
    check::fail(fn, "translation_ratio", "must be >= 1 and finite", check::to_text(translation_ratio));
  }
  check::non_negative(min_flow, fn, "min_flow");
  check::in_range(min_spread, 0.0, 0.5, fn, "min_spread");
  if (mode != Mode::general && mode != Mode::planar) check::fail(fn, "mode", "must be general or planar", std::to_string(static_cast<int>(mode)));
  if (loss != Loss::least_squares && loss != Loss::huber && loss != Loss::cauchy) {
    check::fail(fn, "loss", "must be least_squares, huber or cauchy", std::to_string(static_cast<int>(loss)));
  }
}

inline Eigen::Vector3d EgomotionEstimator::solve_omega(const Eigen::Vector3d& T) const {
  const std::size_t n = P_->size();
  if (p_.mode == Mode::planar) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& P = (*P_)[i];
      const double g = -P.dot(T) * P.z();  // ∂eᵢ/∂ω_z with T_z = 0
      num += w_[i] * g * T.dot(c_[i]);
      den += w_[i] * g * g;
    }
    return Eigen::Vector3d(0.0, 0.0, den > 0.0 ? -num / den : 0.0);
  }
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& P = (*P_)[i];
    const Eigen::Vector3d b = T - P.dot(T) * P;  // ∂eᵢ/∂Ω
    H.noalias() += w_[i] * b * b.transpose();
    g.noalias() += w_[i] * T.dot(c_[i]) * b;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  return lu.rank() == 3 ? Eigen::Vector3d(-lu.solve(g)) : Eigen::Vector3d::Zero();
}

inline Eigen::Vector3d EgomotionEstimator::linear_start() const {
  // eᵢ = T·cᵢ + P̂ᵢᵀ M P̂ᵢ with M = (T·Ω) I − sym(T Ωᵀ): homogeneous in (T, M).
  Eigen::Matrix<double, 9, 9> N = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> a;
  for (std::size_t i = 0; i < P_->size(); ++i) {
    const Eigen::Vector3d& P = (*P_)[i];
    a << c_[i], P.x() * P.x(), P.y() * P.y(), P.z() * P.z(), 2 * P.x() * P.y(), 2 * P.x() * P.z(), 2 * P.y() * P.z();
    N.noalias() += a * a.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(N);
  const Eigen::Vector3d T = eig.eigenvectors().col(0).head<3>();
  return T.norm() > 1e-9 ? Eigen::Vector3d(T.normalized()) : Eigen::Vector3d(Eigen::Vector3d::UnitY());
}

inline EgomotionEstimator::Fit EgomotionEstimator::start_general(const Eigen::Vector3d& T0) {
  Fit fit;
  fit.T = T0.normalized();
  std::fill(w_.begin(), w_.begin() + static_cast<std::ptrdiff_t>(P_->size()), 1.0);
  fit.Omega = solve_omega(fit.T);
  return fit;
}

inline void EgomotionEstimator::fit_general(Fit& fit, int iterations) {
  const std::size_t n = P_->size();
  fit.converged = false;
  double lambda = 1e-3;
  residuals(fit.T, fit.Omega);  // e_ holds the residuals of (fit.T, fit.Omega) from here on
  for (int it = 0; it < iterations; ++it) {
    ++fit.iterations;
    const double scale = robust_scale();
    // Tangent basis of T.
    const Eigen::Vector3d a = std::abs(fit.T.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d b1 = fit.T.cross(a).normalized(), b2 = fit.T.cross(b1);
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    double cost = 0.0;
    reweight(scale);
    {
      // H = Σ wᵢ Jᵢ Jᵢᵀ (its lower triangle, which the LDLT below reads) and g = Σ wᵢ eᵢ Jᵢ,
      // Jᵢ = (dᵢ·b₁, dᵢ·b₂, tᵢ) with dᵢ = ∂eᵢ/∂T = cᵢ + Ω − (P̂ᵢ·Ω) P̂ᵢ and
      // tᵢ = ∂eᵢ/∂Ω = T − (P̂ᵢ·T) P̂ᵢ; in scalars, so that the 20 sums stay in registers.
      double h[15] = {}, gs[5] = {};
      const double Ox = fit.Omega.x(), Oy = fit.Omega.y(), Oz = fit.Omega.z();
      const double Tx = fit.T.x(), Ty = fit.T.y(), Tz = fit.T.z();
      for (std::size_t i = 0; i < n; ++i) {
        const double w = w_[i], e = e_[i];
        cost += w * e * e;
        const Eigen::Vector3d& P = (*P_)[i];
        const Eigen::Vector3d& c = c_[i];
        const double po = P.x() * Ox + P.y() * Oy + P.z() * Oz, pt = P.x() * Tx + P.y() * Ty + P.z() * Tz;
        const double dx = c.x() + Ox - po * P.x(), dy = c.y() + Oy - po * P.y(), dz = c.z() + Oz - po * P.z();
        const double J[5] = {dx * b1.x() + dy * b1.y() + dz * b1.z(), dx * b2.x() + dy * b2.y() + dz * b2.z(),
                             Tx - pt * P.x(), Ty - pt * P.y(), Tz - pt * P.z()};
        int k = 0;
        for (int r = 0; r < 5; ++r) {
          const double wr = w * J[r];
          for (int col = 0; col <= r; ++col) h[k++] += wr * J[col];
          gs[r] += w * e * J[r];
        }
      }
      int k = 0;
      for (int r = 0; r < 5; ++r) {
        for (int col = 0; col <= r; ++col) H(r, col) = h[k++];
        g[r] = gs[r];
      }
    }
    if (!(cost > 0.0)) {
      fit.converged = true;
      break;
    }
    bool accepted = false, small = false;
    for (int attempt = 0; attempt < 12 && !accepted && !small; ++attempt) {
      Eigen::Matrix<double, 5, 5> A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-300);
      const Eigen::Matrix<double, 5, 1> step = -A.ldlt().solve(g);
      if (!step.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      // A step below the tolerance is convergence whether or not rounding lets it lower the cost.
      small = step.head<2>().norm() + step.tail<3>().norm() / (1.0 + fit.Omega.norm()) <= p_.tolerance;
      const Eigen::Vector3d T = (fit.T + step[0] * b1 + step[1] * b2).normalized();
      const Eigen::Vector3d Omega = fit.Omega + step.tail<3>();
      double trial = 0.0;
      const double ot = Omega.dot(T);
      for (std::size_t i = 0; i < n; ++i) {
        const double e = residual((*P_)[i], c_[i], T, Omega, ot);
        trial_[i] = e;
        trial += w_[i] * e * e;
      }
      if (trial <= cost) {
        fit.T = T;
        fit.Omega = Omega;
        e_.swap(trial_);
        accepted = true;
        lambda = std::max(lambda * 0.3, 1e-12);
      } else {
        lambda *= 10.0;
      }
    }
    if (small || !accepted) {
      fit.converged = small;
      break;
    }
  }
  for (std::size_t i = 0; i < n; ++i) abs_[i] = std::abs(e_[i]);
  fit.score = median(abs_, n);
}

inline EgomotionEstimator::Fit EgomotionEstimator::fit_planar() {
  const std::size_t n = P_->size();
  Fit fit;
  std::fill(w_.begin(), w_.begin() + static_cast<std::ptrdiff_t>(n), 1.0);
  double phi = 0.0, omega = 0.0;
  constexpr double kPi = 3.14159265358979323846;
  for (int it = 0; it < p_.max_iterations; ++it) {
    fit.iterations = it + 1;
    // Weighted moments: eᵢ = u·cᵢ + ω gᵢ, gᵢ = −P̂ᵢz (u·p̂ᵢ), u = (cos φ, sin φ).
    // (In scalars, so that the sums stay in registers.)
    double cxx = 0, cxy = 0, cyy = 0, gxx = 0, gxy = 0, gyy = 0, xxx = 0, xxy = 0, xyx = 0, xyy = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& P = (*P_)[i];
      const double w = w_[i], c0 = c_[i].x(), c1 = c_[i].y(), p0 = P.x(), p1 = P.y();
      cxx += w * c0 * c0;
      cxy += w * c0 * c1;
      cyy += w * c1 * c1;
      const double wg = w * P.z() * P.z(), wx = w * P.z();
      gxx += wg * p0 * p0;
      gxy += wg * p0 * p1;
      gyy += wg * p1 * p1;
      xxx -= wx * c0 * p0;
      xxy -= wx * c0 * p1;
      xyx -= wx * c1 * p0;
      xyy -= wx * c1 * p1;
    }
    Eigen::Matrix2d C, G, X;
    C << cxx, cxy, cxy, cyy;
    G << gxx, gxy, gxy, gyy;
    X << xxx, xxy, xyx, xyy;
    const Eigen::Matrix2d Xs = 0.5 * (X + X.transpose());
    const auto reduced = [&](double angle, double& w_z) {
      const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
      const double cc = u.dot(C * u), gg = u.dot(G * u), cg = u.dot(Xs * u);
      w_z = gg > 0.0 ? -cg / gg : 0.0;
      return gg > 0.0 ? cc - cg * cg / gg : cc;
    };
    double best = 0.0, best_cost = 0.0, w_z = 0.0;
    for (int k = 0; k < 180; ++k) {
      const double angle = k * kPi / 180.0;
      const double cost = reduced(angle, w_z);
      if (k == 0 || cost < best_cost) {
        best_cost = cost;
        best = angle;
      }
    }
    double new_phi = best, new_omega = 0.0;
    (void)reduced(new_phi, new_omega);
    // Gauss–Newton on (φ, ω) with these weights.
    for (int gn = 0; gn < 8; ++gn) {
      const Eigen::Vector2d u(std::cos(new_phi), std::sin(new_phi)), v(-u.y(), u.x());
      double h00 = 0, h01 = 0, h11 = 0, g0 = 0, g1 = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d& P = (*P_)[i];
        const double c0 = c_[i].x(), c1 = c_[i].y(), p0 = P.x(), p1 = P.y(), w = w_[i];
        const double up = u.x() * p0 + u.y() * p1, vp = v.x() * p0 + v.y() * p1;
        const double e = (u.x() * c0 + u.y() * c1) - new_omega * P.z() * up;
        const double J0 = (v.x() * c0 + v.y() * c1) - new_omega * P.z() * vp, J1 = -P.z() * up;
        h00 += w * J0 * J0;
        h01 += w * J0 * J1;
        h11 += w * J1 * J1;
        g0 += w * e * J0;
        g1 += w * e * J1;
      }
      Eigen::Matrix2d H;
      H << h00, h01, h01, h11;
      const Eigen::Vector2d g(g0, g1);
      const Eigen::FullPivLU<Eigen::Matrix2d> lu(H);
      if (lu.rank() < 2) break;
      const Eigen::Vector2d step = -lu.solve(g);
      if (!step.allFinite() || std::abs(step[0]) > 0.05) break;
      new_phi += step[0];
      new_omega += step[1];
      if (step.norm() <= 1e-15 * (1.0 + std::abs(new_omega))) break;
    }
    const double dphi = std::abs(std::remainder(new_phi - phi, kPi));
    const double domega = std::abs(new_omega - omega);
    phi = new_phi;
    omega = new_omega;
    fit.T = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    fit.Omega = Eigen::Vector3d(0.0, 0.0, omega);
    residuals(fit.T, fit.Omega);
    const double scale = robust_scale();
    if (p_.loss == Loss::least_squares || (it > 0 && dphi + domega / (1.0 + std::abs(omega)) <= std::max(p_.tolerance, 1e-13))) {
      fit.converged = true;
      break;
    }
    reweight(scale);
  }
  residuals(fit.T, fit.Omega);
  for (std::size_t i = 0; i < n; ++i) abs_[i] = std::abs(e_[i]);
  fit.score = median(abs_, n);
  return fit;
}

inline Eigen::Vector3d EgomotionEstimator::fit_rotation_only(double& flow_left) {
  // Uᵢ ≈ P̂ᵢ × Ω: Σ wᵢ (I − P̂ᵢP̂ᵢᵀ) Ω = −Σ wᵢ cᵢ (planar: Ω = ω_z e_z).
  const std::size_t n = P_->size();
  std::fill(w_.begin(), w_.begin() + static_cast<std::ptrdiff_t>(n), 1.0);
  Eigen::Vector3d Omega = Eigen::Vector3d::Zero();
  for (int it = 0; it < 8; ++it) {
    if (p_.mode == Mode::planar) {
      double num = 0.0, den = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d q = (*P_)[i].cross(Eigen::Vector3d::UnitZ());
        num += w_[i] * q.dot((*U_)[i]);
        den += w_[i] * q.squaredNorm();
      }
      Omega = Eigen::Vector3d(0.0, 0.0, den > 0.0 ? num / den : 0.0);
    } else {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d& P = (*P_)[i];
        H.noalias() += w_[i] * (Eigen::Matrix3d::Identity() - P * P.transpose());
        g.noalias() -= w_[i] * c_[i];
      }
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
      Omega = lu.rank() == 3 ? Eigen::Vector3d(lu.solve(g)) : Eigen::Vector3d::Zero();
    }
    for (std::size_t i = 0; i < n; ++i) e_[i] = ((*U_)[i] - (*P_)[i].cross(Omega)).norm();
    for (std::size_t i = 0; i < n; ++i) abs_[i] = e_[i];
    const double scale = 1.4826 * median(abs_, n);
    if (p_.loss == Loss::least_squares) break;
    reweight(scale);
  }
  for (std::size_t i = 0; i < n; ++i) abs_[i] = e_[i];
  flow_left = median(abs_, n);
  return Omega;
}

inline void EgomotionEstimator::estimate(const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<Eigen::Vector3d>& velocities, Egomotion& out) {
  constexpr const char* fn = "EgomotionEstimator::estimate";
  if (points.size() != velocities.size()) {
    check::fail(fn, "velocities", "must have as many elements as points (" + std::to_string(points.size()) + ")",
                std::to_string(velocities.size()));
  }
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) check::fail(fn, "points", "must be finite", "a non-finite point at index " + std::to_string(i));
    if (!velocities[i].allFinite()) {
      check::fail(fn, "velocities", "must be finite", "a non-finite velocity at index " + std::to_string(i));
    }
    const double norm = points[i].norm();
    if (!(std::abs(norm - 1.0) <= 1e-6)) {
      check::fail(fn, "points", "must be unit vectors (to 1e-6)", "|P| = " + check::to_text(norm) + " at index " + std::to_string(i));
    }
  }
  out = Egomotion{};
  if (n < p_.min_vectors) return;  // too_few_vectors
  P_ = &points;
  U_ = &velocities;
  if (c_.size() < n) {
    c_.resize(n);
    e_.resize(n);
    w_.resize(n);
    abs_.resize(n);
    trial_.resize(n);
  }
  for (std::size_t i = 0; i < n; ++i) abs_[i] = velocities[i].norm();
  const double flow = median(abs_, n);
  if (!(flow > p_.min_flow)) {
    out.status = EgomotionStatus::no_motion;
    return;
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) S.noalias() += points[i] * points[i].transpose();
  S /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S, Eigen::EigenvaluesOnly);
  if (!(std::sqrt(std::max(eig.eigenvalues()[0], 0.0)) >= p_.min_spread)) {
    out.status = EgomotionStatus::degenerate_geometry;
    return;
  }
  for (std::size_t i = 0; i < n; ++i) c_[i] = points[i].cross(velocities[i]);

  double rotation_left = 0.0;
  const Eigen::Vector3d Omega_rot = fit_rotation_only(rotation_left);

  Fit best;
  if (p_.mode == Mode::planar) {
    best = fit_planar();
  } else {
    static constexpr double kStarts[15][3] = {{0, 1, 0}, {1, 0, 0}, {0, 0, 1},    {0.7071, 0.7071, 0}, {-0.7071, 0.7071, 0},
                                              {0.5774, 0.5774, 0.5774},            {-0.5774, 0.5774, 0.5774},
                                              {0.5774, -0.5774, 0.5774},           {-0.5774, -0.5774, 0.5774},
                                              {0.7071, 0, 0.7071}, {-0.7071, 0, 0.7071}, {0, 0.7071, 0.7071},
                                              {0, -0.7071, 0.7071}, {0.3827, 0.9239, 0}, {-0.3827, 0.9239, 0}};
    // Every start is probed for a few iterations; the best one is refined to convergence.
    const int probe = std::min(p_.max_iterations, kProbeIterations);
    best = start_general(linear_start());
    fit_general(best, probe);
    for (int s = 1; s < p_.starts; ++s) {
      Fit fit = start_general(Eigen::Vector3d(kStarts[s - 1][0], kStarts[s - 1][1], kStarts[s - 1][2]));
      fit_general(fit, probe);
      if (fit.score < best.score) best = fit;
    }
    if (!best.converged && p_.max_iterations > probe) fit_general(best, p_.max_iterations - probe);
  }
  residuals(best.T, best.Omega);
  const double scale = robust_scale();
  reweight(scale);
  // Flow-space residual |eᵢ| / |P̂ᵢ × T| where the translational flow is not small.
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double sine = points[i].cross(best.T).norm();
    if (sine > 0.2) abs_[m++] = std::abs(e_[i]) / sine;
  }
  const double full_left = median(abs_, m);
  out.rotation_only_flow = rotation_left;
  out.full_model_flow = full_left;
  out.iterations = best.iterations;
  out.converged = best.converged;

  if (rotation_left <= p_.translation_ratio * full_left + 1e-9 * flow) {
    out.status = EgomotionStatus::rotation_only;
    out.Omega = Omega_rot;
    double sum = 0.0;
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) abs_[i] = (velocities[i] - points[i].cross(Omega_rot)).norm();
    for (std::size_t i = 0; i < n; ++i) e_[i] = abs_[i];
    const double s = 1.4826 * median(abs_, n);
    for (std::size_t i = 0; i < n; ++i) {
      if (e_[i] <= 3.0 * s + 1e-9 * flow) {
        sum += e_[i] * e_[i];
        ++k;
      }
    }
    out.inliers = k;
    out.residual = k > 0 ? std::sqrt(sum / static_cast<double>(k)) : 0.0;
    return;
  }
  out.status = EgomotionStatus::ok;
  // The sign of T: positive depth, 1/Rᵢ ∝ tᵢ·(Uᵢ + Ω × P̂ᵢ) with tᵢ = (T·P̂ᵢ)P̂ᵢ − T.
  double votes = 0.0, sum = 0.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::abs(e_[i]) <= 3.0 * scale + 1e-9 * flow)) continue;
    const Eigen::Vector3d& P = points[i];
    const Eigen::Vector3d t = P.dot(best.T) * P - best.T;
    const double depth = t.dot(velocities[i] + best.Omega.cross(P));
    votes += depth > 0.0 ? 1.0 : (depth < 0.0 ? -1.0 : 0.0);
    sum += e_[i] * e_[i];
    ++k;
  }
  out.T = votes < 0.0 ? Eigen::Vector3d(-best.T) : best.T;
  out.Omega = best.Omega;
  out.inliers = k;
  out.residual = k > 0 ? std::sqrt(sum / static_cast<double>(k)) : 0.0;
}

}  // namespace sensorimotor::egomotion
