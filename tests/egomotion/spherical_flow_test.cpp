// to_sphere (003 eq. 3): with the midpoint anchor J·f is the sphere chord P̂(x + f) − P̂(x)
// to third order in |f|; with the start anchor to second order; bad input.
#include <sensorimotor/egomotion/spherical_flow.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ego = sensorimotor::egomotion;

TEST(ToSphere, MidpointAnchorGivesTheChordToThirdOrder) {
  const ego::UnifiedCamera camera;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586), radius(30.0, 140.0), unit(-1.0, 1.0);
  for (double size : {2.0, 1.0, 0.5}) {
    std::vector<cv::Point2f> points, flows;
    for (int k = 0; k < 300; ++k) {
      const double a = angle(rng), r = radius(rng);
      points.emplace_back(static_cast<float>(159.5 + r * std::cos(a)), static_cast<float>(159.5 + r * std::sin(a)));
      flows.emplace_back(static_cast<float>(size * unit(rng)), static_cast<float>(size * unit(rng)));
    }
    ego::SphereFlow mid, start;
    ego::to_sphere(camera, points, flows, mid, 0.5);
    ego::to_sphere(camera, points, flows, start, 0.5, ego::FlowAnchor::start);
    double worst_mid = 0.0, worst_start = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d x(points[i].x, points[i].y), f(flows[i].x, flows[i].y);
      const Eigen::Vector3d chord = (camera.back_project(x + f) - camera.back_project(x)) / 0.5;  // per second
      worst_mid = std::max(worst_mid, (mid.velocities[i] - chord).norm() / chord.norm());
      worst_start = std::max(worst_start, (start.velocities[i] - chord).norm() / chord.norm());
      EXPECT_LE((mid.points[i] - camera.back_project(x + 0.5 * f)).norm(), 1e-15);
      EXPECT_LE((start.points[i] - camera.back_project(x)).norm(), 1e-15);
    }
    // Relative errors: O(|f|²/r²) for the midpoint, O(|f|/r) for the start.
    EXPECT_LE(worst_mid, 2e-3 * size * size) << "size " << size;
    EXPECT_LE(worst_start, 0.05 * size) << "size " << size;
    EXPECT_LT(worst_mid, worst_start);
  }
}

TEST(ToSphere, ReusesTheOutputAndConvenienceAgrees) {
  const ego::UnifiedCamera camera;
  ego::ImageFlow flow;
  flow.points = {{100.0f, 160.0f}, {200.0f, 120.0f}};
  flow.flows = {{1.0f, 0.5f}, {-0.5f, 2.0f}};
  ego::SphereFlow out;
  out.points.assign(10, Eigen::Vector3d::Zero());
  out.velocities.assign(10, Eigen::Vector3d::Zero());
  ego::to_sphere(camera, flow.points, flow.flows, out);
  ASSERT_EQ(out.size(), 2U);
  const ego::SphereFlow again = ego::to_sphere(camera, flow);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out.points[i], again.points[i]);
    EXPECT_EQ(out.velocities[i], again.velocities[i]);
  }
}

TEST(ToSphere, BadInputThrows) {
  const ego::UnifiedCamera camera;
  ego::SphereFlow out;
  std::vector<cv::Point2f> points{{10.0f, 10.0f}, {20.0f, 20.0f}}, flows{{1.0f, 1.0f}};
  SM_EXPECT_INVALID(ego::to_sphere(camera, points, flows, out), "to_sphere", "flows", "as many");
  flows.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f);
  SM_EXPECT_INVALID(ego::to_sphere(camera, points, flows, out), "to_sphere", "flows", "finite");
  flows[1] = {0.0f, 0.0f};
  points[0].x = std::numeric_limits<float>::infinity();
  SM_EXPECT_INVALID(ego::to_sphere(camera, points, flows, out), "to_sphere", "points", "finite");
  points[0].x = 1.0f;
  SM_EXPECT_INVALID(ego::to_sphere(camera, points, flows, out, 0.0), "to_sphere", "dt", "> 0");
}
