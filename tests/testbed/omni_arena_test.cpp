// OmniArena: the arc of advance() against a numerical integration, ray depths against the
// room's walls, seeded frames, and Lucas–Kanade flow on rendered frames against the flow
// predicted from the known motion and the ray-cast depth.
#include <sensorimotor/egomotion/flow_tracker.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tb = sensorimotor::testbed;
namespace ego = sensorimotor::egomotion;

TEST(OmniArena, AdvanceFollowsTheArc) {
  const tb::GroundPose start{3.0, 2.0, 0.4};
  for (const tb::GroundVelocity vel : {tb::GroundVelocity{0.1, 0.0}, tb::GroundVelocity{-0.12, 0.07}, tb::GroundVelocity{0.0, -0.1}}) {
    tb::GroundPose p = start;
    const int steps = 100000;
    const double t = 1.7, h = t / steps;
    for (int k = 0; k < steps; ++k) {  // midpoint rule
      const double theta = p.theta + 0.5 * h * vel.omega;
      p.x -= h * vel.v * std::sin(theta);
      p.y += h * vel.v * std::cos(theta);
      p.theta += h * vel.omega;
    }
    const tb::GroundPose q = tb::advance(start, vel, t);
    EXPECT_NEAR(q.x, p.x, 1e-9);
    EXPECT_NEAR(q.y, p.y, 1e-9);
    EXPECT_NEAR(q.theta, p.theta, 1e-10);
  }
}

TEST(OmniArena, DepthAlongMeetsTheRoom) {
  const tb::OmniArena arena(tb::OmniArena::small());
  const auto& p = arena.params();
  const tb::GroundPose pose{2.0, 1.5, 0.0};
  EXPECT_NEAR(arena.depth_along(pose, Eigen::Vector3d(0, 0, -1)), p.camera_height, 1e-12);
  EXPECT_NEAR(arena.depth_along(pose, Eigen::Vector3d(0, 0, 1)), p.height - p.camera_height, 1e-12);
  EXPECT_NEAR(arena.depth_along(pose, Eigen::Vector3d(0, 1, 0)), p.depth - 1.5, 1e-12);   // forward: +Y wall
  EXPECT_NEAR(arena.depth_along(pose, Eigen::Vector3d(1, 0, 0)), p.width - 2.0, 1e-12);   // right: +X wall
  const tb::GroundPose turned{2.0, 1.5, 3.14159265358979323846 / 2};                     // facing −X
  EXPECT_NEAR(arena.depth_along(turned, Eigen::Vector3d(0, 1, 0)), 2.0, 1e-12);
  EXPECT_TRUE(arena.inside(pose, 1.0));
  EXPECT_FALSE(arena.inside(pose, 1.6));
}

TEST(OmniArena, FramesAreSeeded) {
  const tb::OmniArena arena(tb::OmniArena::small());
  const tb::GroundPose pose{3.0, 3.0, 0.2};
  const tb::GroundVelocity vel{0.1, 0.05};
  const cv::Mat a = arena.render(pose, vel, 5), b = arena.render(pose, vel, 5), c = arena.render(pose, vel, 6);
  ASSERT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  const double diff = cv::norm(a, c, cv::NORM_L1) / static_cast<double>(a.total());
  EXPECT_GT(diff, 0.5);  // only the noise differs: mean |n1 − n2| = 2σ/√π ≈ 2.3 grey levels inside the ring
  EXPECT_LT(diff, 3.0);
}

TEST(OmniArena, RenderedFlowMatchesTheKnownMotion) {
  const tb::OmniArena arena;
  const ego::UnifiedCamera& camera = arena.true_camera();
  const tb::GroundPose start{4.0, 3.0, 0.7};
  const tb::GroundVelocity vel{0.1, 0.06};
  const double dt = 1.0, exposure_mid = 0.5 * arena.params().exposure;
  const cv::Mat prev = arena.render(start, vel, 1), next = arena.render(tb::advance(start, vel, dt), vel, 2);
  ego::FlowTracker tracker(camera);
  const ego::ImageFlow& flow = tracker.track(prev, next);
  ASSERT_GT(flow.size(), 700U);
  // The frames' times are the middles of their exposures.
  const tb::GroundPose a = tb::advance(start, vel, exposure_mid), b = tb::advance(start, vel, dt + exposure_mid);
  std::vector<double> errors;
  for (std::size_t i = 0; i < flow.size(); ++i) {
    const Eigen::Vector2d x(flow.points[i].x, flow.points[i].y);
    const Eigen::Vector3d ray = camera.back_project(x);
    const double t = arena.depth_along(a, ray);
    // The world point, then into the second camera frame: p_b = rot(z, −θ_b) (W − c_b).
    const double ca = std::cos(a.theta), sa = std::sin(a.theta), cb = std::cos(b.theta), sb = std::sin(b.theta);
    const Eigen::Vector3d W(a.x + t * (ca * ray.x() - sa * ray.y()), a.y + t * (sa * ray.x() + ca * ray.y()),
                            arena.params().camera_height + t * ray.z());
    const Eigen::Vector3d d(W.x() - b.x, W.y() - b.y, W.z() - arena.params().camera_height);
    const Eigen::Vector3d p_b(cb * d.x() + sb * d.y(), -sb * d.x() + cb * d.y(), d.z());
    const auto expected = camera.project(p_b);
    ASSERT_TRUE(expected.has_value());
    errors.push_back((*expected - x - Eigen::Vector2d(flow.flows[i].x, flow.flows[i].y)).norm());
  }
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
  EXPECT_LE(errors[errors.size() / 2], 0.15);
}
