// Image Jacobian (001 eq. 2) against central differences of the projection, the camera-ray
// null vector (eq. 3) against the ray p − C of a camera with known centre.
#include "servo_test_support.hpp"

#include <sensorimotor/servo/image_jacobian.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sm = sensorimotor;
namespace servo = sensorimotor::servo;
using servo::test::TestCamera;

namespace {

// The projection written out independently of the library: u = h1/h3, v = h2/h3.
Eigen::Vector2d pixel(const servo::Calibration& A, const Eigen::Vector3d& p) {
  const Eigen::Vector3d h = A * p.homogeneous();
  return {h[0] / h[2], h[1] / h[2]};
}

servo::ImageJacobian central_differences(const servo::Calibration& A, const Eigen::Vector3d& p, double step) {
  servo::ImageJacobian J;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[k] = step;
    J.col(k) = (pixel(A, p + dp) - pixel(A, p - dp)) / (2.0 * step);
  }
  return J;
}

}  // namespace

TEST(ImageJacobian, MatchesCentralDifferencesAtRandomPoints) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), depth(0.2, 3.0), scale(0.1, 10.0);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const TestCamera cam = servo::test::random_camera(rng);
    const double z = depth(rng);
    const Eigen::Vector3d p = cam.point(xy(rng), xy(rng), z);
    // Any positive scale of A is the same camera.
    const servo::Calibration A = scale(rng) * cam.A();
    const servo::ImageJacobian J = servo::image_jacobian(A, p);
    const servo::ImageJacobian J_fd = central_differences(A, p, 1e-5 * z);
    const double rel = (J - J_fd).norm() / J.norm();
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-7) << "trial " << trial;
    EXPECT_LE((servo::project(A, p) - pixel(A, p)).norm(), 1e-9);
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(ImageJacobian, PointAtOrBehindTheCameraIsAnError) {
  std::mt19937_64 rng(3);
  const TestCamera cam = servo::test::random_camera(rng);
  const servo::Calibration A = cam.A();
  SM_EXPECT_INVALID((void)servo::image_jacobian(A, cam.point(0.1, 0.2, -0.5)), "image_jacobian", "p", "in front");
  SM_EXPECT_INVALID((void)servo::image_jacobian(A, cam.centre() + cam.R.transpose() * Eigen::Vector3d(0.3, -0.2, 0.0)),
                    "image_jacobian", "p");
  SM_EXPECT_INVALID((void)servo::project(A, cam.point(0.0, 0.0, -1.0)), "project", "p");
  SM_EXPECT_INVALID((void)servo::image_jacobian(A, Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 1)),
                    "image_jacobian", "p", "finite");
  servo::Calibration bad = A;
  bad(1, 3) = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID((void)servo::image_jacobian(bad, cam.point(0, 0, 1)), "image_jacobian", "A", "finite");
  servo::Calibration singular = A;
  singular.row(1).head<3>() = 2.0 * singular.row(0).head<3>();
  SM_EXPECT_INVALID((void)servo::image_jacobian(singular, cam.point(0, 0, 1)), "image_jacobian", "A", "non-singular");
  SM_EXPECT_INVALID((void)servo::camera_centre(singular), "camera_centre", "A");
}

TEST(CameraRayNull, IsTheUnitRayAwayFromTheCameraOrthogonalToBothRows) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), depth(0.2, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const TestCamera cam = servo::test::random_camera(rng);
    const Eigen::Vector3d p = cam.point(xy(rng), xy(rng), depth(rng));
    const servo::ImageJacobian J = servo::image_jacobian(cam.A(), p);
    const Eigen::Vector3d N = servo::camera_ray_null(J);
    EXPECT_NEAR(N.norm(), 1.0, 1e-12);
    EXPECT_LE(std::abs(J.row(0).normalized().dot(N)), 1e-12);
    EXPECT_LE(std::abs(J.row(1).normalized().dot(N)), 1e-12);
    const Eigen::Vector3d ray = (p - cam.centre()).normalized();  // away from the camera
    EXPECT_LE((N - ray).norm(), 1e-12) << "trial " << trial;
    EXPECT_LE((servo::camera_centre(cam.A()) - cam.centre()).norm(), 1e-9);
  }
}

TEST(CameraRayNull, IsContinuousAlongASampledPath) {
  std::mt19937_64 rng(5);
  const TestCamera cam = servo::test::random_camera(rng);
  // A path sweeping across the whole image and in depth, 2000 samples.
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  double largest_jump = 0.0;
  const int samples = 2000;
  for (int k = 0; k <= samples; ++k) {
    const double s = static_cast<double>(k) / samples;
    const Eigen::Vector3d p =
        cam.point(0.7 * std::cos(6.0 * s), 0.5 * std::sin(9.0 * s), 0.3 + 2.0 * s * s);
    const Eigen::Vector3d N = servo::camera_ray_null(servo::image_jacobian(cam.A(), p));
    if (k > 0) largest_jump = std::max(largest_jump, (N - previous).norm());
    previous = N;
  }
  // The ray turns by at most ~0.01 rad between samples; a sign flip would jump by 2.
  EXPECT_LT(largest_jump, 0.02);
}

TEST(CameraRayNull, FollowsTheSignOfDetM) {
  // A mirrored camera (f_x < 0): j_u × j_v then points toward the camera, as documented.
  std::mt19937_64 rng(13);
  TestCamera cam = servo::test::random_camera(rng);
  cam.K(0, 0) = -cam.K(0, 0);
  const Eigen::Vector3d p = cam.point(0.1, -0.2, 1.0);
  const Eigen::Vector3d N = servo::camera_ray_null(servo::image_jacobian(cam.A(), p));
  EXPECT_LE((N + (p - cam.centre()).normalized()).norm(), 1e-12);
}

TEST(CameraRayNull, RejectsDegenerateRows) {
  servo::ImageJacobian J;
  J << 1, 2, 3, 2, 4, 6;
  SM_EXPECT_INVALID((void)servo::camera_ray_null(J), "camera_ray_null", "J_im", "linearly independent");
  J << 0, 0, 0, 1, 0, 0;
  SM_EXPECT_INVALID((void)servo::camera_ray_null(J), "camera_ray_null", "J_im", "non-zero");
  J << 1, 0, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0;
  SM_EXPECT_INVALID((void)servo::camera_ray_null(J), "camera_ray_null", "J_im", "finite");
}
