#pragma once
// The object-observation scene of the segmentation and vision-core benchmarks: the testbed's
// ObjectWorld with the arm bringing a held cup to the image centre and rotating it in depth.

#include <sensorimotor/segmentation.hpp>
#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/object_world.hpp>

#include <opencv2/core.hpp>

#include <memory>
#include <utility>
#include <vector>

namespace sensorimotor::bench {

constexpr int kBackgroundFrames = 20;
constexpr int kFrames = 8;

// Background frames, then frames of the cup brought to the centre and rotated in depth (the
// servo's depth rotation at 0.3 rad/s, one frame every 1/15 s), with their exclusion masks and
// ground truth.
struct Scene {
  std::vector<cv::Mat> background, frames, excluded, truth;
  ColorGmm hand;

  explicit Scene(cv::Size size) {
    testbed::DeterministicClock clock;
    testbed::ObjectWorld::Params p;
    p.size = size;
    p.object = testbed::HeldObject::cup;
    testbed::ObjectWorld world(clock, p);
    world.set_robot_visible(false);
    robot::Frame f;
    for (int k = 0; k < kBackgroundFrames; ++k) {
      clock.advance(1.0 / 30);
      world.camera().grab_into(f);
      background.push_back(f.image.clone());
    }
    const testbed::Arm7& arm = world.kinematics();
    Eigen::VectorXd q = arm.home();
    const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
    servo::ViewController::Params cp;
    cp.depth_law = servo::DepthLaw::distance;
    cp.joint_limit_gain = 0.3;
    servo::ViewController controller(cp, lo, hi);
    servo::ViewGoal goal;
    goal.uv = world.pinhole().principal_point();
    goal.depth = 0.22;
    const double dt = 0.01;
    for (int step = 0; step < 600 + kFrames * 7; ++step) {
      if (step >= 600) goal.s_u = 0.3;
      const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
      servo::ViewObservation o;
      o.A = world.pinhole().calibration();
      o.p = arm.position(q);
      o.uv = *world.pinhole().project(o.p);
      q = (q + dt * Eigen::VectorXd(controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q).dq)).cwiseMax(lo).cwiseMin(hi);
      if (step >= 600 && (step - 600) % 7 == 0) {
        testbed::ObjectView v;
        world.render(q, 1.0 + step * dt, 100 + static_cast<std::uint64_t>(step), true, v);
        frames.push_back(v.image);
        truth.push_back(v.object_mask);
        cv::Mat e;
        world.arm_exclusion(q, 4.0, e);
        excluded.push_back(e);
        if (hand.empty()) {
          cv::Mat smooth;
          smooth_bgr(v.image, BackgroundModel::Params{}.smoothing_sigma, smooth);
          hand = ColorGmm::fit(smooth, v.hand_mask);
        }
      }
    }
  }
};

inline const Scene& scene(cv::Size size) {
  static std::vector<std::pair<cv::Size, std::unique_ptr<Scene>>> cache;  // benchmark set-up only
  for (const auto& [s, sc] : cache) {
    if (s == size) return *sc;
  }
  cache.emplace_back(size, std::make_unique<Scene>(size));
  return *cache.back().second;
}

}  // namespace sensorimotor::bench
