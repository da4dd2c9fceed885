// Regression tests of the fuzzers' findings (tests/fuzz/approach_*.cpp).
//
// approach_control, crash-e8206490: ego_cylinder_point with ρ = 2.6e301 m returned ι = −inf
// (ρ² overflowed); ρ is now limited to [1e-12, 1e6] m.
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
