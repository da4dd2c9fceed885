// Fuzz target: the approach module's control and geometry (approach/ego.hpp, control.hpp,
// deliberation.hpp): approach_error, constant_velocity_motion, anticipate, compose,
// ego_cylinder_point, NeckCamera::project, WalkLaw (Params, lambda, command, step), saturate,
// LookAt::correction, confident and StopTolerances::holds on fuzzed numbers.
//
// Contract: InvalidArgument naming the function called, or finite results with their
// documented properties: e has ρ >= 0 and angles in [−π, π], and walking e (anticipate) shows
// the object where ζ* says; constant_velocity_motion turns by ω dt; anticipate keeps ι and is
// undone by the inverse motion; λ is in [0, 1]; a step never translates further than ê_ρ;
// saturate keeps each component within its limit and the direction; the ego-cylinder point
// lies at the radius asked, on the pixel's ray; look-at corrections are finite angles.

#include "fuzz_support.hpp"

#include <sensorimotor/approach/control.hpp>
#include <sensorimotor/approach/deliberation.hpp>
#include <sensorimotor/approach/ego.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

constexpr double kPi = 3.14159265358979323846;

sm::EgoLocation location(fz::Input& in) {
  return {in.number(0.0, 3.0), in.number(-kPi, kPi), in.number(-1.0, 1.0), in.number(-kPi, kPi)};
}

bool angle(double a) { return std::isfinite(a) && std::abs(a) <= kPi + 1e-12; }

bool moderate(const sm::EgoLocation& z) {
  return std::abs(z.rho) <= 1e3 && std::abs(z.theta) <= 1e3 && std::abs(z.phi) <= 1e3 && std::abs(z.iota) <= 1e3;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const sm::EgoLocation observed = location(in), desired = location(in);

  // The approach error: walking it brings the object to ζ*.
  sm::ApproachError e;
  if (fz::attempt([&] { e = sm::approach_error(observed, desired); }, {"approach_error"})) {
    fz::require(std::isfinite(e.rho) && e.rho >= 0.0 && angle(e.theta) && angle(e.phi), "e = (ρ >= 0, θ, φ), finite, wrapped",
                fz::text(e.rho) + " " + fz::text(e.theta) + " " + fz::text(e.phi) + " from observed (" + fz::text(observed.rho) + ", " +
                    fz::text(observed.theta) + ", " + fz::text(observed.iota) + ", " + fz::text(observed.phi) + "), desired (" +
                    fz::text(desired.rho) + ", " + fz::text(desired.theta) + ", " + fz::text(desired.iota) + ", " + fz::text(desired.phi) + ")");
    if (moderate(observed) && moderate(desired)) {
      const sm::PlanarMotion m{e.rho * std::cos(e.theta), e.rho * std::sin(e.theta), e.phi};
      const sm::EgoLocation seen = sm::anticipate(observed, m);
      const double scale = 1.0 + observed.rho + desired.rho;
      fz::require(std::abs(seen.rho * std::cos(seen.theta) - desired.rho * std::cos(desired.theta)) <= 1e-9 * scale &&
                      std::abs(seen.rho * std::sin(seen.theta) - desired.rho * std::sin(desired.theta)) <= 1e-9 * scale &&
                      std::abs(std::remainder(seen.phi - desired.phi, 2 * kPi)) <= 1e-9 * scale,
                  "after walking e the object is seen at ζ*");
    }
  }

  // Constant-velocity motion, anticipation and its inverse.
  const sm::robot::PlanarVelocity v{in.number(-0.2, 0.2), in.number(-0.2, 0.2), in.number(-0.5, 0.5)};
  const double dt = in.number(0.0, 3.0);
  sm::PlanarMotion m;
  if (fz::attempt([&] { m = sm::constant_velocity_motion(v, dt); }, {"constant_velocity_motion"})) {
    fz::require(m.dyaw == v.omega * dt, "the motion turns by ω dt");
    if (std::abs(v.vx) < 1e100 && std::abs(v.vy) < 1e100 && std::abs(v.omega) < 1e100 && dt < 1e100) {
      fz::require(std::isfinite(m.dx) && std::isfinite(m.dy), "a moderate twist gives a finite motion");
      const double travel = std::hypot(v.vx, v.vy) * dt;
      // (The absolute slack scales with dt: denormal velocities keep one significant bit.)
      fz::require(std::hypot(m.dx, m.dy) <= travel * (1.0 + 1e-9) + 1e-300 * std::max(1.0, dt), "the chord is no longer than the path",
                  fz::text(std::hypot(m.dx, m.dy)) + " > " + fz::text(travel) + " for v (" + fz::text(v.vx) + ", " + fz::text(v.vy) + ", " +
                      fz::text(v.omega) + "), dt " + fz::text(dt));
    }
    sm::EgoLocation ahead;
    if (fz::attempt([&] { ahead = sm::anticipate(observed, m); }, {"anticipate"})) {
      fz::require(ahead.iota == observed.iota && ahead.rho >= 0.0 && angle(ahead.theta) && angle(ahead.phi), "anticipate keeps ι, wraps angles");
      if (moderate(observed) && std::abs(m.dx) < 1e3 && std::abs(m.dy) < 1e3 && std::abs(m.dyaw) < 1e3 && observed.rho > 1e-6) {
        // The inverse motion of (dx, dy, dyaw) is (−R(−dyaw)(dx, dy), −dyaw).
        const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
        const sm::PlanarMotion back{-(c * m.dx + s * m.dy), -(-s * m.dx + c * m.dy), -m.dyaw};
        const sm::EgoLocation round = sm::anticipate(ahead, back);
        const double scale = 1.0 + observed.rho + std::hypot(m.dx, m.dy);
        fz::require(std::abs(round.rho - observed.rho) <= 1e-9 * scale &&
                        std::abs(std::remainder(round.phi - observed.phi, 2 * kPi)) <= 1e-9 * scale,
                    "anticipate by a motion and by its inverse is the identity");
        const sm::PlanarMotion identity = sm::compose(m, back);
        fz::require(std::abs(identity.dx) <= 1e-9 * scale && std::abs(identity.dy) <= 1e-9 * scale &&
                        std::abs(std::remainder(identity.dyaw, 2 * kPi)) <= 1e-9 * scale,
                    "a motion composed with its inverse is the identity");
      }
    }
  }

  // The walk law.
  sm::WalkLaw::Params wp;
  if (in.chance(64)) {
    wp.k1 = in.number(0.0, 2.0), wp.k2 = in.number(0.0, 2.0), wp.k3 = in.number(0.0, 2.0);
    wp.k4 = in.number(0.0, 2.0), wp.k5 = in.number(0.0, 2.0);
    wp.s1 = in.number(-100.0, 10.0), wp.s2 = in.number(-0.1, 1.0);
  }
  std::optional<sm::WalkLaw> law;
  if (fz::attempt([&] { law.emplace(wp); }, {"WalkLaw::Params::validate"})) {
    const sm::ApproachError ee = in.boolean() ? e : sm::ApproachError{in.number(0.0, 2.0), in.number(-kPi, kPi), in.number(-kPi, kPi)};
    const double l = law->lambda(std::isfinite(ee.rho) ? ee.rho : 0.0);
    fz::require(l >= 0.0 && l <= 1.0, "λ is in [0, 1]", fz::text(l));
    sm::robot::PlanarVelocity u;
    if (fz::attempt([&] { u = law->command(ee); }, {"WalkLaw::command"})) {
      fz::require(ee.rho >= 0.0 && std::isfinite(ee.theta) && std::isfinite(ee.phi), "command() accepted a bad error");
      if (ee.rho < 1e100 && std::abs(ee.phi) < 1e100) fz::require(std::isfinite(u.vx) && std::isfinite(u.vy) && std::isfinite(u.omega), "a moderate error gives a finite velocity");
    }
    const sm::robot::PlanarVelocity limit{in.number(0.0, 0.1), in.number(0.0, 0.1), in.number(0.0, 0.3)};
    sm::robot::PlanarVelocity sat;
    if (fz::attempt([&] { sat = sm::saturate(u, limit); }, {"saturate"})) {
      fz::require(std::abs(sat.vx) <= limit.vx * (1 + 1e-12) && std::abs(sat.vy) <= limit.vy * (1 + 1e-12) &&
                      std::abs(sat.omega) <= limit.omega * (1 + 1e-12),
                  "saturate() keeps every component within its limit");
    }
    const double duration = in.number(0.0, 3.0);
    sm::robot::PlanarDisplacement d;
    if (fz::attempt([&] { d = law->step(ee, limit, duration); }, {"WalkLaw::step", "WalkLaw::command", "saturate", "constant_velocity_motion"})) {
      fz::require(std::isfinite(d.dx) && std::isfinite(d.dy) && std::isfinite(d.dyaw), "a step is finite");
      fz::require(std::hypot(d.dx, d.dy) <= ee.rho * (1.0 + 1e-12) + 1e-300, "a step never translates further than ê_ρ");
    }
  }

  // Geometry of the neck camera.
  sm::NeckCamera cam;
  if (in.chance(48)) {
    cam.fx = in.number(1.0, 1000.0), cam.fy = in.number(1.0, 1000.0), cam.cx = in.number(0.0, 320.0), cam.cy = in.number(0.0, 240.0);
    cam.pivot = Eigen::Vector3d(in.number(-0.1, 0.1), in.number(-0.1, 0.1), in.number(0.0, 1.0));
  }
  const Eigen::Vector2d neck(in.number(-1.0, 1.0), in.number(-2.0, 2.0));
  const cv::Point2d px(in.number(-50.0, 370.0), in.number(-50.0, 290.0));
  const double radius = in.number(0.0, 3.0);
  std::optional<Eigen::Vector3d> ego;
  if (fz::attempt([&] { cam.validate(); })) {
    if (fz::attempt([&] { ego = sm::ego_cylinder_point(cam, px, neck, radius); }, {"ego_cylinder_point"}) && ego) {
      fz::require((*ego)[0] == radius && angle((*ego)[1]) && std::isfinite((*ego)[2]), "the ego-cylinder point is at the radius asked",
                  fz::text((*ego)[0]) + " " + fz::text((*ego)[1]) + " " + fz::text((*ego)[2]) + " radius " + fz::text(radius));
      const Eigen::Vector3d p((*ego)[0] * std::cos((*ego)[1]), (*ego)[0] * std::sin((*ego)[1]), (*ego)[2]);
      const Eigen::Vector3d to = p - cam.centre(neck), ray = cam.ray(px, neck);
      if (to.norm() > 1e-6 && to.norm() < 1e6) {
        fz::require(to.normalized().dot(ray) > 1.0 - 1e-6, "the ego-cylinder point lies ahead on the pixel's ray",
                    "cos " + fz::text(to.normalized().dot(ray)) + ", |to| " + fz::text(to.norm()) + ", ray (" + fz::text(ray.x()) + ", " +
                        fz::text(ray.y()) + ", " + fz::text(ray.z()) + "), ego (" + fz::text((*ego)[0]) + ", " + fz::text((*ego)[1]) + ", " +
                        fz::text((*ego)[2]) + "), neck (" + fz::text(neck[0]) + ", " + fz::text(neck[1]) + "), px (" + fz::text(px.x) + ", " +
                        fz::text(px.y) + "), pivot z " + fz::text(cam.pivot.z()));
      }
    }
    // The look-at law.
    sm::LookAt look;
    Eigen::Vector2d corr;
    if (fz::attempt([&] { corr = look.correction(cam, observed, neck); }, {"LookAt::correction"})) {
      fz::require(angle(corr[0]) && angle(corr[1]), "look-at corrections are finite angles");
    }
  }

  // Deliberation and the stop rule: plain predicates.
  sm::DeliberationParams dp;
  dp.min_p_o = in.number(0.0, 1.0), dp.min_p_d = in.number(0.0, 1.0);
  if (fz::attempt([&] { dp.validate(); }, {"DeliberationParams::validate"})) {
    const sm::Selection s{0, in.uniform(0.0, 1.0), in.uniform(0.0, 1.0)};
    fz::require(sm::confident(s, dp) == (s.p_o > dp.min_p_o && s.p_d > dp.min_p_d), "confident() is p_o > min_p_o and p_d > min_p_d");
    dp.enabled = false;
    fz::require(sm::confident(s, dp), "deliberation off acts on every choice");
  }
  sm::StopTolerances tol;
  (void)tol.holds(observed, desired);
  return 0;
}
