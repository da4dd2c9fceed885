// UnifiedCamera (003 eq. 1-3): the projection/back-projection round trip, the paper's sign
// rule for Ẑ, J_sphere_image against central differences of back_project, the ξ/γ form
// against cv::omnidir::projectPoints, the ring, and bad input.
#include <sensorimotor/egomotion/unified_camera.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#if defined(SENSORIMOTOR_HAVE_OMNIDIR)
#include <opencv2/ccalib/omnidir.hpp>
#endif

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sm = sensorimotor;
namespace ego = sensorimotor::egomotion;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<ego::UnifiedCamera::Params> cameras() {
  std::vector<ego::UnifiedCamera::Params> out;
  ego::UnifiedCamera::Params p;
  out.push_back(p);  // the default, spherical-mirror-like
  p.l = 1.0;
  p.m = 0.5;  // parabolic
  p.fx = 60.0;
  p.fy = 64.0;
  out.push_back(p);
  p.l = 0.0;
  p.m = 1.0;  // pinhole
  out.push_back(p);
  p.l = 0.45;
  p.m = -1.3;  // negative A: a flipped image
  p.cx = 80.0;
  p.cy = 90.0;
  out.push_back(p);
  return out;
}

// A direction of elevation e (rad above the horizon) and azimuth a.
Eigen::Vector3d direction(double elevation, double azimuth) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

}  // namespace

TEST(UnifiedCamera, ProjectBackProjectRoundTripOverTheFieldOfView) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& params : cameras()) {
    const ego::UnifiedCamera camera(params);
    // Imaged when l R − Z > 0: elevations below asin(l) (a margin of 2° short of it).
    const double top = params.l >= 1.0 ? kPi / 2 - 0.05 : std::asin(params.l) - 0.035;
    const double bottom = params.l == 0.0 ? 0.035 - kPi / 2 : -kPi / 2 + 1e-3;
    const double lo = params.l == 0.0 ? -kPi / 2 : bottom;
    const double hi = params.l == 0.0 ? -0.2 : top;
    double worst_sphere = 0.0, worst_pixel = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double e = lo + (hi - lo) * unit(rng), a = 2 * kPi * unit(rng), R = 0.1 + 20.0 * unit(rng);
      const Eigen::Vector3d P = R * direction(e, a);
      const auto pixel = camera.project(P);
      ASSERT_TRUE(pixel.has_value()) << "e " << e;
      const Eigen::Vector3d P_hat = camera.back_project(*pixel);
      worst_sphere = std::max(worst_sphere, (P_hat - P / R).norm());
      const auto again = camera.project(P_hat);
      ASSERT_TRUE(again.has_value());
      worst_pixel = std::max(worst_pixel, (*again - *pixel).norm() / (1.0 + pixel->norm()));
    }
    EXPECT_LE(worst_sphere, 1e-10) << "l " << params.l;
    EXPECT_LE(worst_pixel, 1e-10) << "l " << params.l;
  }
}

TEST(UnifiedCamera, PointsAboveTheMirrorConeAreNotImaged) {
  const ego::UnifiedCamera camera;  // l = 0.8: Z/R >= 0.8 is not imaged
  EXPECT_FALSE(camera.project(direction(std::asin(0.8) + 0.01, 0.3)).has_value());
  EXPECT_FALSE(camera.project(Eigen::Vector3d(0, 0, 2)).has_value());
  EXPECT_TRUE(camera.project(direction(std::asin(0.8) - 0.01, 0.3)).has_value());
  ego::UnifiedCamera::Params parabolic;
  parabolic.l = 1.0;
  EXPECT_FALSE(ego::UnifiedCamera(parabolic).project(Eigen::Vector3d(0, 0, 1)).has_value());
  EXPECT_TRUE(ego::UnifiedCamera(parabolic).project(direction(1.5, 0)).has_value());
}

TEST(UnifiedCamera, SignRuleOfEquationTwo) {
  // 003 eq. (2): Ẑ < 0 exactly when ρ < |l + m| / l (the horizon circle).
  for (const auto& params : cameras()) {
    if (params.l == 0.0) continue;
    const ego::UnifiedCamera camera(params);
    const double horizon = std::abs(params.l + params.m) / params.l;
    for (double rho : {0.0, 0.3 * horizon, 0.9 * horizon, 0.999 * horizon, 1.001 * horizon, 1.5 * horizon, 3.0 * horizon}) {
      const Eigen::Vector2d pixel(params.cx + params.fx * rho * 0.6, params.cy + params.fy * rho * 0.8);
      const Eigen::Vector3d P = camera.back_project(pixel);
      EXPECT_NEAR(P.norm(), 1.0, 1e-14);
      // The paper's magnitude: Ẑ² = 1 − X̂² − Ŷ².
      EXPECT_NEAR(std::abs(P.z()), std::sqrt(std::max(0.0, 1.0 - P.x() * P.x() - P.y() * P.y())), 1e-12);
      if (rho < horizon) {
        EXPECT_LT(P.z(), 0.0) << "rho " << rho;
      } else {
        EXPECT_GT(P.z(), 0.0) << "rho " << rho;
      }
    }
    // The horizon itself: Z = 0 projects onto ρ = |A| / l.
    const auto pixel = camera.project(direction(0.0, 0.7));
    ASSERT_TRUE(pixel.has_value());
    const double x = (pixel->x() - params.cx) / params.fx, y = (pixel->y() - params.cy) / params.fy;
    EXPECT_NEAR(std::hypot(x, y), horizon, 1e-12);
  }
}

TEST(UnifiedCamera, FlowJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> px(-160.0, 160.0);
  for (const auto& params : cameras()) {
    const ego::UnifiedCamera camera(params);
    double worst = 0.0;
    for (int k = 0; k < 500; ++k) {
      const Eigen::Vector2d pixel(params.cx + px(rng), params.cy + px(rng));
      const ego::SphereImageJacobian J_sphere_image = camera.flow_jacobian(pixel);
      ego::SphereImageJacobian J_fd;
      const double h = 1e-4;
      for (int c = 0; c < 2; ++c) {
        Eigen::Vector2d d = Eigen::Vector2d::Zero();
        d[c] = h;
        J_fd.col(c) = (camera.back_project(pixel + d) - camera.back_project(pixel - d)) / (2 * h);
      }
      const double rel = (J_sphere_image - J_fd).norm() / J_fd.norm();
      worst = std::max(worst, rel);
      // A sphere velocity is tangent: P̂ᵀ J = 0.
      EXPECT_LE((camera.back_project(pixel).transpose() * J_sphere_image).norm(), 1e-14 * (1 + J_fd.norm()));
    }
    EXPECT_LE(worst, 1e-6) << "l " << params.l;
  }
}

TEST(UnifiedCamera, MeiFormRoundTripsAndProjectsTheSamePixels) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& params : cameras()) {
    if (params.l + params.m < 0.0) continue;  // γ < 0: a flipped K, not a calibration
    const ego::UnifiedCamera camera(params);
    const ego::MeiIntrinsics mei = camera.to_mei();
    EXPECT_EQ(mei.xi, params.l);
    EXPECT_DOUBLE_EQ(mei.gamma1, params.fx * (params.l + params.m));
    const ego::UnifiedCamera back = ego::UnifiedCamera::from_mei(mei, params.ring_inner, params.ring_outer);
    const ego::MeiIntrinsics again = back.to_mei();
    EXPECT_DOUBLE_EQ(again.xi, mei.xi);
    EXPECT_DOUBLE_EQ(again.gamma1, mei.gamma1);
    EXPECT_DOUBLE_EQ(again.gamma2, mei.gamma2);
    EXPECT_EQ(again.u0, mei.u0);
    EXPECT_EQ(again.v0, mei.v0);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d P = (1 + 5 * unit(rng)) * direction(-1.5 + 2.0 * unit(rng) * (params.l > 0.5 ? 1.0 : 0.6), 6.28 * unit(rng));
      const auto a = camera.project(P), b = back.project(P);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      EXPECT_LE((*a - *b).norm(), 1e-9);
      // Mei's model written out: m = (x_s, y_s)/(z_s + ξ) on P_mei = (X, Y, −Z), p = K m.
      const Eigen::Vector3d s = Eigen::Vector3d(P.x(), P.y(), -P.z()).normalized();
      const Eigen::Vector2d m(s.x() / (s.z() + mei.xi), s.y() / (s.z() + mei.xi));
      EXPECT_LE((Eigen::Vector2d(mei.gamma1 * m.x() + mei.u0, mei.gamma2 * m.y() + mei.v0) - *a).norm(), 1e-9);
    }
  }
}

#if defined(SENSORIMOTOR_HAVE_OMNIDIR)
TEST(UnifiedCamera, MeiFormAgreesWithOpenCvOmnidir) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& params : cameras()) {
    if (params.l + params.m < 0.0 || params.l == 0.0) continue;
    const ego::UnifiedCamera camera(params);
    const ego::MeiIntrinsics mei = camera.to_mei();
    std::vector<cv::Vec3d> object;
    std::vector<Eigen::Vector2d> ours;
    while (object.size() < 100) {
      const Eigen::Vector3d P = (1 + 5 * unit(rng)) * direction(-1.4 + 1.8 * unit(rng), 6.28 * unit(rng));
      const auto pixel = camera.project(P);
      if (!pixel) continue;
      object.emplace_back(P.x(), P.y(), -P.z());  // P_mei = diag(1, 1, −1) P
      ours.push_back(*pixel);
    }
    const cv::Matx33d K(mei.gamma1, 0, mei.u0, 0, mei.gamma2, mei.v0, 0, 0, 1);
    std::vector<cv::Vec2d> theirs;
    cv::omnidir::projectPoints(object, theirs, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, mei.xi, cv::Vec4d(0, 0, 0, 0));
    ASSERT_EQ(theirs.size(), ours.size());
    for (std::size_t i = 0; i < ours.size(); ++i) {
      EXPECT_NEAR(theirs[i][0], ours[i].x(), 1e-9);
      EXPECT_NEAR(theirs[i][1], ours[i].y(), 1e-9);
    }
  }
}
#endif

TEST(UnifiedCamera, RingAndMask) {
  const ego::UnifiedCamera camera;
  const auto& p = camera.params();
  EXPECT_TRUE(camera.in_ring(p.cx + 0.5 * (p.ring_inner + p.ring_outer), p.cy));
  EXPECT_FALSE(camera.in_ring(p.cx + 0.5 * p.ring_inner, p.cy));
  EXPECT_FALSE(camera.in_ring(p.cx, p.cy + p.ring_outer + 1.0));
  EXPECT_FALSE(camera.in_ring(std::numeric_limits<double>::quiet_NaN(), p.cy));
  const cv::Mat mask = camera.ring_mask({320, 320});
  ASSERT_EQ(mask.type(), CV_8UC1);
  int inside = 0;
  for (int v = 0; v < 320; ++v) {
    for (int u = 0; u < 320; ++u) {
      const bool in = std::hypot(u - p.cx, v - p.cy) >= p.ring_inner && std::hypot(u - p.cx, v - p.cy) <= p.ring_outer;
      EXPECT_EQ(mask.at<unsigned char>(v, u) != 0, in);
      inside += in;
    }
  }
  EXPECT_NEAR(inside, kPi * (p.ring_outer * p.ring_outer - p.ring_inner * p.ring_inner), 400.0);
}

TEST(UnifiedCamera, BadInputThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ego::UnifiedCamera::Params p;
  p.l = 1.2;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "l", "[0, 1]");
  p.l = -0.1;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "l");
  p = {};
  p.m = -p.l;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "l + m", "non-zero");
  p = {};
  p.fx = 0.0;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "fx", "> 0");
  p = {};
  p.fy = nan;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "fy");
  p = {};
  p.m = nan;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "m", "finite");
  p = {};
  p.ring_outer = p.ring_inner;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "ring_outer", "ring_inner");
  p = {};
  p.ring_inner = -1.0;
  SM_EXPECT_INVALID(ego::UnifiedCamera{p}, "UnifiedCamera::Params::validate", "ring_inner");
  SM_EXPECT_INVALID((void)ego::UnifiedCamera::from_mei({1.5, 10, 10, 0, 0}, 1, 2), "UnifiedCamera::Params::validate", "l");

  const ego::UnifiedCamera camera;
  SM_EXPECT_INVALID((void)camera.project(Eigen::Vector3d::Zero()), "UnifiedCamera::project", "P", "non-zero");
  SM_EXPECT_INVALID((void)camera.project(Eigen::Vector3d(nan, 0, 1)), "UnifiedCamera::project", "P", "finite");
  EXPECT_TRUE(camera.project(Eigen::Vector3d(1e300, 1e300, 0)).has_value());
  SM_EXPECT_INVALID((void)camera.back_project(Eigen::Vector2d(nan, 1)), "UnifiedCamera::back_project", "pixel");
  SM_EXPECT_INVALID((void)camera.flow_jacobian(Eigen::Vector2d(1, std::numeric_limits<double>::infinity())),
                    "UnifiedCamera::flow_jacobian", "pixel");
  SM_EXPECT_INVALID((void)camera.ring_mask({0, 10}), "UnifiedCamera::ring_mask", "size");
  SM_EXPECT_INVALID((void)camera.ring_mask({100000, 100000}), "UnifiedCamera::ring_mask", "size");
}
