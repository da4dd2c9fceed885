// Regression tests of the fuzzers' findings (tests/fuzz/approach_*.cpp).
//
// approach_control, crash-e8206490: ego_cylinder_point with ρ = 2.6e301 m returned ι = −inf
// (ρ² overflowed); ρ is now limited to [1e-12, 1e6] m.
// approach_control, crash-3d4d6a4b: a NeckCamera pivot at z = −1e30 m put the ego-cylinder
// point off the pixel's ray (cos 0.26: the ray's offset lost to rounding at 1e30); pivot and
// camera_in_head are now limited to ±1000 m.
// approach_control, crash-137eeaed: approach_error with ρ* = 1e160 m returned ê_ρ = inf (the
// squares of the translation overflowed; ρ* = DBL_MAX overflows even an overflow-safe norm);
// every EgoLocation's ρ is now limited to [0, 1e6] m, as ego_cylinder_point's radius.
// approach_control, crash-213a1c7c: ego_cylinder_point returned θ = ι = NaN for a pixel whose
// (px − c) / f overflowed (the ray normalised Inf); such a pixel now throws.
// approach_control: WalkLaw::step with limits near DBL_MAX gave a NaN step (v dt = Inf, then
// Inf · 0); constant_velocity_motion now throws when v dt exceeds double's range.
// approach_control: approach_error and anticipate with φ or a motion near ±DBL_MAX gave NaN
// (differences overflowed); locations' angles and ι, and motions, are now within ±1e6.
#include <sensorimotor/approach/ego.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace sm = sensorimotor;

TEST(FuzzRegression, EgoCylinderRadiusIsBounded) {
  const sm::NeckCamera cam;
  const Eigen::Vector2d neck(0.3, 0.1);
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {100.0, 80.0}, neck, 2.62446e301), "ego_cylinder_point", "rho");
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {100.0, 80.0}, neck, 1e-13), "ego_cylinder_point", "rho");
  // At the largest radius accepted the point is finite and on the cylinder.
  const std::optional<Eigen::Vector3d> far = sm::ego_cylinder_point(cam, {160.0, 100.0}, Eigen::Vector2d(-0.01, 0.0), 1e6);
  ASSERT_TRUE(far);
  EXPECT_EQ((*far)[0], 1e6);
  EXPECT_TRUE(std::isfinite((*far)[1]) && std::isfinite((*far)[2]));
}

TEST(FuzzRegression, NeckCameraOffsetsAreBounded) {
  sm::NeckCamera cam;
  cam.pivot.z() = -1e30;
  SM_EXPECT_INVALID(cam.validate(), "NeckCamera::validate", "pivot");
  cam.pivot = Eigen::Vector3d(0.0, 0.0, 0.42);
  cam.camera_in_head.x() = 2e3;
  SM_EXPECT_INVALID(cam.validate(), "NeckCamera::validate", "camera_in_head");
  // The fuzzer's input with the pivot at the bound: the point lies on the pixel's ray.
  cam.camera_in_head = sm::NeckCamera{}.camera_in_head;
  cam.pivot = Eigen::Vector3d(0.0, 0.0, -1000.0);
  ASSERT_NO_THROW(cam.validate());
  const Eigen::Vector2d neck(0.90222, -0.747539);
  const cv::Point2d px(-15.6297, 130.285);
  const std::optional<Eigen::Vector3d> ego = sm::ego_cylinder_point(cam, px, neck, 0.424857);
  if (ego) {
    const Eigen::Vector3d p((*ego)[0] * std::cos((*ego)[1]), (*ego)[0] * std::sin((*ego)[1]), (*ego)[2]);
    EXPECT_GT((p - cam.centre(neck)).normalized().dot(cam.ray(px, neck)), 1.0 - 1e-6);
  }
}

TEST(FuzzRegression, ApproachErrorRejectsLocationsBeyondAThousandKilometres) {
  const sm::EgoLocation observed{2.55683, 1.1704, 0.0597086, 0.0810625};
  SM_EXPECT_INVALID((void)sm::approach_error(observed, sm::EgoLocation{1e160, -2.38705, -0.716762, 0.3}), "approach_error", "desired");
  SM_EXPECT_INVALID((void)sm::approach_error(sm::EgoLocation{1.7e308, 0.0, 0.0, 0.0}, observed), "approach_error", "observed");
  // At the bound the error is finite: ê_ρ = |o − R o*| ≈ 1e6 m.
  const sm::ApproachError e = sm::approach_error(observed, sm::EgoLocation{1e6, -2.38705, -0.716762, 0.3});
  EXPECT_TRUE(std::isfinite(e.rho) && std::isfinite(e.theta));
  EXPECT_NEAR(e.rho, 1e6, 3.0);
}

TEST(FuzzRegression, EgoCylinderPointOfAPixelWithoutAFiniteRayThrows) {
  sm::NeckCamera cam;
  cam.fx = 1e-310;  // (px − cx) / fx = −6e311: Inf
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {100.0, 80.0}, Eigen::Vector2d(0.3, 0.1), 1.37), "ego_cylinder_point", "px");
  cam.fx = 1e-3;
  SM_EXPECT_INVALID((void)sm::ego_cylinder_point(cam, {1e308, 80.0}, Eigen::Vector2d(0.3, 0.1), 1.37), "ego_cylinder_point", "px");
}

TEST(FuzzRegression, ConstantVelocityMotionBeyondDoubleThrows) {
  SM_EXPECT_INVALID((void)sm::constant_velocity_motion({1e305, 0.0, 0.0}, 1e6), "constant_velocity_motion", "v, dt");
  const sm::PlanarMotion m = sm::constant_velocity_motion({1e300, 0.0, 0.0}, 1e6);
  EXPECT_EQ(m.dx, 1e306);
}

TEST(FuzzRegression, LocationAnglesAndMotionsAreBounded) {
  const sm::EgoLocation ok{2.33472, 3.14159, -1.3, 0.5};
  SM_EXPECT_INVALID((void)sm::approach_error(sm::EgoLocation{2.33472, 3.14159, -1.36e306, -1.79769e308}, ok), "approach_error", "observed");
  SM_EXPECT_INVALID((void)sm::anticipate(ok, sm::PlanarMotion{1e300, 0.0, 0.0}), "anticipate", "m");
  SM_EXPECT_INVALID((void)sm::anticipate(ok, sm::PlanarMotion{0.0, 0.0, -1.79769e308}), "anticipate", "m");
  const sm::EgoLocation ahead = sm::anticipate(ok, sm::PlanarMotion{1e6, 0.0, 1e6});
  EXPECT_TRUE(std::isfinite(ahead.rho) && std::abs(ahead.phi) <= 3.2);
}
