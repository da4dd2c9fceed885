// Fuzz target: the egomotion module's geometry — UnifiedCamera (Params::validate, project,
// back_project, flow_jacobian, in_ring, to_mei/from_mei), to_sphere and motion_field
// (egomotion/unified_camera.hpp, egomotion/spherical_flow.hpp).
//
// Parameters anywhere (inside and outside the model's range, non-finite), points and pixels
// of any size, flows of mismatched lengths. Contract: InvalidArgument exactly on non-finite or
// out-of-range input; otherwise back_project is a unit vector, project(back_project(x)) = x
// where the ray is imaged, back_project(project(P)) = P/|P|, J_sphere_image is tangent
// (P̂ᵀJ = 0) and equals central differences of back_project, from_mei(to_mei()) projects the
// same pixels, to_sphere's output has the input's length and unit points, and motion_field
// satisfies eq. (5).

#include "fuzz_support.hpp"

#include <sensorimotor/egomotion/spherical_flow.hpp>
#include <sensorimotor/egomotion/unified_camera.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace ego = sensorimotor::egomotion;

namespace {

ego::UnifiedCamera::Params params(fz::Input& in) {
  ego::UnifiedCamera::Params p;
  if (in.chance(200)) {  // mostly sensible values
    p.l = in.finite(0.0, 1.0);
    p.m = in.finite(-2.0, 2.0);
    p.fx = in.finite(1.0, 500.0);
    p.fy = in.finite(1.0, 500.0);
    p.cx = in.finite(0.0, 400.0);
    p.cy = in.finite(0.0, 400.0);
    p.ring_inner = in.finite(0.0, 50.0);
    p.ring_outer = p.ring_inner + in.finite(0.0, 300.0);
  } else {
    p.l = in.number(-0.5, 1.5);
    p.m = in.number(-2.0, 2.0);
    p.fx = in.number(-10.0, 500.0);
    p.fy = in.number(-10.0, 500.0);
    p.cx = in.number(0.0, 400.0);
    p.cy = in.number(0.0, 400.0);
    p.ring_inner = in.number(-5.0, 50.0);
    p.ring_outer = in.number(-5.0, 300.0);
  }
  return p;
}

bool in_model(const ego::UnifiedCamera::Params& p) {
  const bool finite = std::isfinite(p.l) && std::isfinite(p.m) && std::isfinite(p.fx) && std::isfinite(p.fy) &&
                      std::isfinite(p.cx) && std::isfinite(p.cy) && std::isfinite(p.ring_inner) && std::isfinite(p.ring_outer);
  return finite && p.l >= 0.0 && p.l <= 1.0 && std::abs(p.l + p.m) >= 1e-9 && p.fx > 0.0 && p.fy > 0.0 &&
         p.ring_inner >= 0.0 && p.ring_outer > p.ring_inner;
}

void fuzz_camera(fz::Input& in) {
  const ego::UnifiedCamera::Params p = params(in);
  ego::UnifiedCamera camera;
  const bool ok = fz::attempt([&] { camera = ego::UnifiedCamera(p); }, {"UnifiedCamera::Params::validate"});
  fz::require(ok == in_model(p), "UnifiedCamera throws exactly on parameters outside the model's range");
  if (!ok) return;
  const double A = p.l + p.m;
  // Keep the numbers where double resolves them: |A| not tiny against the focal lengths,
  // focal lengths of at least 1e-3 px and centres within 1e6 px (else a pixel coordinate
  // near c no longer resolves the ray: the round trips lose |c| ε / f, 1e-6 at f = 1e-9 px).
  const bool moderate = std::abs(A) > 1e-3 && std::abs(A) < 1e3 && p.fx >= 1e-3 && p.fy >= 1e-3 && p.fx < 1e6 &&
                        p.fy < 1e6 && std::abs(p.cx) < 1e6 && std::abs(p.cy) < 1e6;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d pixel(in.number(-100.0, 500.0), in.number(-100.0, 500.0));
    Eigen::Vector3d P;
    const bool finite = pixel.allFinite();
    const bool ok_b = fz::attempt([&] { P = camera.back_project(pixel); }, {"UnifiedCamera::back_project"});
    fz::require(ok_b == finite, "back_project throws exactly on a non-finite pixel");
    ego::SphereImageJacobian J;
    const bool ok_j = fz::attempt([&] { J = camera.flow_jacobian(pixel); }, {"UnifiedCamera::flow_jacobian"});
    fz::require(ok_j == finite, "flow_jacobian throws exactly on a non-finite pixel");
    if (!finite) continue;
    const bool near_image = std::abs(pixel.x() - p.cx) < 1e6 * p.fx && std::abs(pixel.y() - p.cy) < 1e6 * p.fy;
    if (!near_image || !moderate) continue;
    fz::require(P.allFinite() && std::abs(P.norm() - 1.0) <= 1e-9, "back_project gives a unit vector (eq. 2)");
    fz::require(J.allFinite(), "J_sphere_image is finite");
    fz::require((P.transpose() * J).norm() <= 1e-9 * (1.0 + J.norm()), "J_sphere_image is tangent to the sphere");
    if (p.l < 1.0 || P.z() < 0.999) {
      const auto again = camera.project(P);
      if (again && p.l * 1.0 - P.z() > 1e-6) {
        fz::require((*again - pixel).norm() <= 1e-6 * (1.0 + (pixel - Eigen::Vector2d(p.cx, p.cy)).norm()),
                    "project(back_project(x)) = x (eq. 1, 2)");
      }
    }
    // Central differences where the ray is well inside the model (away from the mirror cone).
    if (p.l - P.z() > 0.05) {
      // The image varies on the scale |A| f (the horizon circle): the step is a fraction of it.
      const double h = 1e-4 * std::min(p.fx, p.fy) * std::min(1.0, std::abs(A));
      ego::SphereImageJacobian fd;
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d d = Eigen::Vector2d::Zero();
        d[c] = h;
        fd.col(c) = (camera.back_project(pixel + d) - camera.back_project(pixel - d)) / (2 * h);
      }
      fz::require((fd - J).norm() <= 1e-4 * (1e-12 + J.norm()) + 1e-9 / std::min(p.fx, p.fy),
                  "J_sphere_image = central differences of back_project (eq. 3)",
                  "|fd - J| " + fz::text((fd - J).norm()) + " |J| " + fz::text(J.norm()) + " l " + fz::text(p.l) +
                      " m " + fz::text(p.m) + " f " + fz::text(p.fx) + " " + fz::text(p.fy) + " pixel " +
                      fz::text(pixel.x() - p.cx) + " " + fz::text(pixel.y() - p.cy) + " Z " + fz::text(P.z()));
    }
  }
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d P = in.vector(3, -10.0, 10.0);
    std::optional<Eigen::Vector2d> pixel;
    const bool ok_p = fz::attempt([&] { pixel = camera.project(P); }, {"UnifiedCamera::project"});
    const bool valid = P.allFinite() && !(P.x() == 0.0 && P.y() == 0.0 && P.z() == 0.0);
    fz::require(ok_p == valid, "project throws exactly on a non-finite or zero point");
    if (!ok_p || !pixel) continue;
    fz::require(pixel->allFinite() || !moderate, "a projected pixel is finite",
                "P " + fz::text(P.x()) + " " + fz::text(P.y()) + " " + fz::text(P.z()) + " l " + fz::text(p.l) + " m " + fz::text(p.m));
    const Eigen::Vector3d ray = (P / fz::max_abs(P)).normalized();
    if (moderate && p.l - ray.z() > 1e-6 && pixel->allFinite()) {
      const Eigen::Vector3d back = camera.back_project(*pixel);
      fz::require((back - ray).norm() <= 1e-6, "back_project(project(P)) = P/|P|",
                  "err " + fz::text((back - ray).norm()) + " l " + fz::text(p.l) + " m " + fz::text(p.m) + " fx " +
                      fz::text(p.fx) + " fy " + fz::text(p.fy) + " P " + fz::text(P.x()) + " " + fz::text(P.y()) + " " +
                      fz::text(P.z()) + " pixel " + fz::text(pixel->x()) + " " + fz::text(pixel->y()) + " back " +
                      fz::text(back.x()) + " " + fz::text(back.y()) + " " + fz::text(back.z()) + " c " + fz::text(p.cx) + " " + fz::text(p.cy));
    }
  }
  if (A > 0.0 && moderate) {
    const ego::UnifiedCamera same = ego::UnifiedCamera::from_mei(camera.to_mei(), p.ring_inner, p.ring_outer);
    const Eigen::Vector3d P = in.finite_vector(3, -10.0, 10.0);
    if (P.norm() > 1e-3) {
      const auto a = camera.project(P), b = same.project(P);
      fz::require(a.has_value() == b.has_value(), "from_mei(to_mei()) images the same points");
      if (a && b) fz::require((*a - *b).norm() <= 1e-6 * (1.0 + a->norm()), "from_mei(to_mei()) projects the same pixels");
    }
  }

  // to_sphere on fuzzed lists.
  const std::size_t n = static_cast<std::size_t>(in.integer(0, 12));
  const std::size_t m = in.chance(20) ? static_cast<std::size_t>(in.integer(0, 12)) : n;
  std::vector<cv::Point2f> points(n), flows(m);
  bool finite = true;
  for (auto& q : points) {
    q = {in.number_f(-50.0f, 400.0f), in.number_f(-50.0f, 400.0f)};
    finite = finite && std::isfinite(q.x) && std::isfinite(q.y);
  }
  for (auto& f : flows) {
    f = {in.number_f(-20.0f, 20.0f), in.number_f(-20.0f, 20.0f)};
    finite = finite && std::isfinite(f.x) && std::isfinite(f.y);
  }
  const double dt = in.number(0.0, 2.0);
  const auto anchor = in.boolean() ? ego::FlowAnchor::midpoint : ego::FlowAnchor::start;
  ego::SphereFlow out;
  const bool ok_s = fz::attempt([&] { ego::to_sphere(camera, points, flows, out, dt, anchor); }, {"to_sphere"});
  // A finite point plus half a finite float flow can overflow float only beyond 1e38.
  fz::require(ok_s == (n == m && finite && dt > 0.0 && std::isfinite(dt)),
              "to_sphere throws exactly on mismatched lengths, non-finite values or dt <= 0");
  if (ok_s) {
    fz::require(out.points.size() == n && out.velocities.size() == n, "to_sphere keeps the length");
    for (std::size_t i = 0; i < n; ++i) {
      fz::require(std::abs(out.points[i].norm() - 1.0) <= 1e-9 || !moderate, "to_sphere's points are unit rays");
    }
  }
}

void fuzz_motion_field(fz::Input& in) {
  Eigen::Vector3d P = in.vector(3, -1.0, 1.0);
  if (in.chance(200) && P.allFinite() && P.norm() > 1e-6) P.normalize();
  const Eigen::Vector3d T = in.vector(3, -5.0, 5.0), Omega = in.vector(3, -2.0, 2.0);
  const double R = in.number(0.0, 20.0);
  Eigen::Vector3d U;
  const bool ok = fz::attempt([&] { U = ego::motion_field(P, T, Omega, R); }, {"motion_field"});
  const bool valid = P.allFinite() && T.allFinite() && Omega.allFinite() && R > 0.0 && std::isfinite(R) &&
                     std::abs(P.norm() - 1.0) <= 1e-9;
  fz::require(ok == valid, "motion_field throws exactly on non-finite input, R <= 0 or a non-unit ray");
  if (!ok || fz::max_abs(T) > 1e100 || fz::max_abs(Omega) > 1e100 || R < 1e-100) return;
  // (stableNorm: a T of 1e-173 has a squared norm below double's range.)
  const double t = T.stableNorm(), omega = Omega.stableNorm();
  const double scale = t * (t / R + omega);
  fz::require(std::abs(T.dot(P.cross(U + Omega.cross(P)))) <= 1e-9 * (1e-300 + scale), "eq. (5) holds on eq. (4)");
  // U · P = (T · P)(|P|² − 1) / R exactly: a ray accepted at |P| = 1 ± 1e-9 leaves U off the
  // tangent plane by up to 2e-9 |T| / R, which is eq. (4) itself, not rounding.
  const double off_tangent = T.dot(P) * (P.squaredNorm() - 1.0) / R;
  fz::require(std::abs(U.dot(P) - off_tangent) <= 1e-9 * (1e-300 + U.stableNorm() + t / R + omega),
              "U is tangent to the sphere (up to eq. 4's (T · P)(|P|² − 1) / R)");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const int calls = in.integer(1, 3);
  for (int c = 0; c < calls && !in.empty(); ++c) {
    if (in.boolean()) {
      fuzz_camera(in);
    } else {
      fuzz_motion_field(in);
    }
  }
  return 0;
}
