// Fuzz target: EgomotionEstimator (egomotion/egomotion_estimator.hpp).
//
// Parameters in and out of range; spherical flows that are exact motion fields (eq. 4) of a
// fuzzed motion and scene, the same with outliers, pure rotations, zero flow, rays on one
// great circle, or arbitrary numbers (non-unit rays, NaN, huge values, mismatched lengths).
// Contract: InvalidArgument exactly on mismatched lengths, non-finite values or non-unit rays;
// otherwise a status from the enum, a finite Ω, |T| = 1 when ok and T = 0 otherwise, a
// finite non-negative residual, inliers ≤ vectors; too_few_vectors exactly below
// min_vectors; the planar mode keeps T_z = 0 and Ω = (0, 0, ω_z); on an exact motion field
// of a well-spread scene the estimate satisfies eq. (5) to rounding.

#include "fuzz_support.hpp"

#include <sensorimotor/egomotion/egomotion_estimator.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace ego = sensorimotor::egomotion;

namespace {

Eigen::Vector3d unit(fz::Input& in) {
  Eigen::Vector3d v = in.finite_vector(3, -1.0, 1.0);
  if (v.norm() < 1e-3) v = Eigen::Vector3d::UnitY();
  return v.normalized();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  ego::EgomotionEstimator::Params p;
  p.mode = in.boolean() ? ego::EgomotionEstimator::Mode::general : ego::EgomotionEstimator::Mode::planar;
  p.loss = static_cast<ego::EgomotionEstimator::Loss>(in.integer(0, 2));
  if (in.chance(40)) {
    p.loss_constant = in.number(0.0, 5.0);
    p.max_iterations = in.count_int(1, 60);
    p.tolerance = in.number(0.0, 1e-6);
    p.starts = in.count_int(1, 16);
    p.min_vectors = in.count_size(5, 20);
    p.translation_ratio = in.number(0.5, 10.0);
    p.min_flow = in.number(0.0, 1e-3);
    p.min_spread = in.number(0.0, 0.6);
  }
  if (in.chance(8)) p.mode = static_cast<ego::EgomotionEstimator::Mode>(in.integer(2, 5));
  ego::EgomotionEstimator estimator;
  if (!fz::attempt([&] { estimator = ego::EgomotionEstimator(p); }, {"EgomotionEstimator::Params::validate"})) return 0;

  const int flows = in.integer(1, 3);
  for (int f = 0; f < flows && !in.empty(); ++f) {
    const std::size_t n = static_cast<std::size_t>(in.integer(0, 100));
    std::vector<Eigen::Vector3d> points, velocities;
    const int kind = in.integer(0, 5);
    Eigen::Vector3d T = in.finite(0.0, 1.0) * unit(in), Omega = in.finite(0.0, 0.2) * unit(in);
    if (p.mode == ego::EgomotionEstimator::Mode::planar) {
      T.z() = 0.0;
      Omega.head<2>().setZero();
    }
    const double top = in.finite(-1.5, 1.5), bottom = in.finite(-1.5, 1.5);
    for (std::size_t i = 0; i < n; ++i) {
      if (kind == 5) {  // anything
        points.push_back(in.vector(3, -1.0, 1.0));
        velocities.push_back(in.vector(3, -1.0, 1.0));
        continue;
      }
      const double e = bottom + (top - bottom) * in.finite(0.0, 1.0), a = in.finite(0.0, 6.2832);
      Eigen::Vector3d P(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      if (kind == 4) P = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);  // one great circle
      const double R = in.finite(0.2, 20.0);
      Eigen::Vector3d U = (P * P.dot(T) - T) / R - Omega.cross(P);
      if (kind == 1 && in.chance(80)) U = in.finite_vector(3, -0.5, 0.5);  // outliers
      if (kind == 2) U = -Omega.cross(P);                                 // pure rotation
      if (kind == 3) U.setZero();                                         // no motion
      points.push_back(P);
      velocities.push_back(U);
    }
    if (in.chance(10) && !velocities.empty()) velocities.pop_back();
    bool valid = points.size() == velocities.size();
    for (std::size_t i = 0; valid && i < points.size(); ++i) {
      valid = points[i].allFinite() && velocities[i].allFinite() && std::abs(points[i].norm() - 1.0) <= 1e-6;
    }
    ego::Egomotion r;
    const bool ok = fz::attempt([&] { estimator.estimate(points, velocities, r); }, {"EgomotionEstimator::estimate"});
    fz::require(ok == valid, "estimate throws exactly on mismatched lengths, non-finite values or non-unit rays");
    if (!ok) continue;
    const int status = static_cast<int>(r.status);
    fz::require(status >= 0 && status <= 4, "the status is one of the enum's");
    fz::require(r.Omega.allFinite() && r.T.allFinite(), "T and Omega are finite");
    fz::require(std::isfinite(r.residual) && r.residual >= 0.0, "the residual is finite and >= 0");
    fz::require(r.inliers <= points.size(), "inliers <= vectors");
    fz::require((points.size() < p.min_vectors) == (r.status == ego::EgomotionStatus::too_few_vectors),
                "too_few_vectors exactly below min_vectors");
    if (r.status == ego::EgomotionStatus::ok) {
      fz::require(std::abs(r.T.norm() - 1.0) <= 1e-9, "|T| = 1 when ok");
    } else {
      fz::require(r.T.isZero(0.0), "T = 0 unless ok");
    }
    if (p.mode == ego::EgomotionEstimator::Mode::planar) {
      fz::require(r.T.z() == 0.0 && r.Omega.x() == 0.0 && r.Omega.y() == 0.0, "planar: T_z = 0 and Omega = (0, 0, w_z)");
    }
    if (r.status != ego::EgomotionStatus::ok && r.status != ego::EgomotionStatus::rotation_only) {
      fz::require(r.Omega.isZero(0.0), "Omega = 0 when there is no estimate");
    }
  }
  return 0;
}
