// Regression tests of what tests/fuzz found in the egomotion module (docs/egomotion.md, Fuzzing).

#include <sensorimotor/egomotion/unified_camera.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace ego = sensorimotor::egomotion;

namespace {

// eq. (1) written out on a unit ray (X, Y, Z): u = c_x + f_x (l + m) X / (l − Z), likewise v.
Eigen::Vector2d closed_form(const ego::UnifiedCamera::Params& p, const Eigen::Vector3d& ray) {
  const double s = (p.l + p.m) / (p.l - ray.z());
  return {p.cx + p.fx * s * ray.x(), p.cy + p.fy * s * ray.y()};
}

}  // namespace

// fuzz_egomotion_camera: project((−d, −d, −d)) with d = 2.2e-308 gave an infinite pixel
// (l |P| − Z was denormal and (l + m) over it overflowed); a point whose norm overflows
// (components near DBL_MAX) would have projected to the image centre. eq. (1) depends on the
// ray only, and project now takes it from P scaled to a largest component of 1.
TEST(FuzzRegression, ProjectOfDenormalAndHugePointsIsTheirRaysPixel) {
  ego::UnifiedCamera::Params p;
  p.l = 0.141253;
  p.m = -1.07012;
  const ego::UnifiedCamera camera(p);
  const double d = std::numeric_limits<double>::min();
  const double big = std::numeric_limits<double>::max();
  const Eigen::Vector3d rays[] = {Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, -0.5, -0.25), Eigen::Vector3d(0.3, 0.9, 0.1)};
  for (const Eigen::Vector3d& r : rays) {
    const Eigen::Vector2d expected = closed_form(p, r.normalized());
    for (const double scale : {d, d / 1024.0, 1.0, big / 2.0, big}) {
      const Eigen::Vector3d P = r * scale;
      ASSERT_TRUE(P.allFinite());
      const auto pixel = camera.project(P);
      ASSERT_TRUE(pixel.has_value()) << "scale " << scale;
      ASSERT_TRUE(pixel->allFinite()) << "scale " << scale;
      // Denormal components hold fewer digits: 1/1024 of the smallest normal keeps 42 bits.
      const double tolerance = scale < d ? 1e-9 : 1e-12;
      EXPECT_LE((*pixel - expected).norm(), tolerance * (1.0 + expected.norm())) << "scale " << scale;
    }
  }
}

// fuzz_egomotion_camera: with f_y = 1e-9 px the round trip back_project(project(P)) was off
// by 1.9e-6: a pixel coordinate near c_y = O(100) no longer resolves the ray (|c| ε / f). Not a
// defect (the target's tolerance now requires f ≥ 1e-3 px and |c| < 1e6 px), but such a
// camera must still give unit, finite rays and a round trip as exact as the pixel allows.
TEST(FuzzRegression, TinyFocalLengthStillGivesUnitRays) {
  ego::UnifiedCamera::Params p;
  p.l = 0.954124;
  p.m = 0.173556;
  p.fx = 495.222;
  p.fy = 1e-9;
  p.cx = 150.0;
  p.cy = 171.5;
  const ego::UnifiedCamera camera(p);
  const Eigen::Vector3d P(-2.89662, -1.42473, -8.01328);
  const auto pixel = camera.project(P);
  ASSERT_TRUE(pixel.has_value());
  const Eigen::Vector3d back = camera.back_project(*pixel);
  ASSERT_TRUE(back.allFinite());
  EXPECT_NEAR(back.norm(), 1.0, 1e-12);
  // The y pixel resolves y = (v − c_y)/f_y to about ε |c_y| / f_y; the ray follows to that.
  const double resolution = std::numeric_limits<double>::epsilon() * p.cy / p.fy;
  EXPECT_LE((back - P.normalized()).norm(), 4.0 * resolution);
  EXPECT_TRUE(camera.flow_jacobian(*pixel).allFinite());
}
