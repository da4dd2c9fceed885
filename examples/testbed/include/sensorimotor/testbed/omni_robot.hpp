#pragma once
/// \file
/// A differential robot with an omnidirectional camera in the rendered arena: the robot::Camera
/// and robot::MobileBase of the navigation loop (003 §4), with wheel slip, heading noise and
/// a lighting change.

#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/mobile_base.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <vector>

namespace sensorimotor::testbed {

/// The robot of OmniArena as a camera and a base. Frame k is rendered at pose p_k while the
/// robot moves at the velocity commanded before it, stamped k · dt. Between frames the base
/// runs the last command (v, ω) (robot::PlanarVelocity's vx and omega; vy is ignored, the base
/// is differential) for dt, perturbed:
///   v' = v (1 + s_trial + s_k),  ω' = ω + b + h_k / dt,
/// s_trial ~ N(0, slip_bias) drawn once (a wheel radius off), s_k ~ N(0, slip_sigma) and
/// h_k ~ N(0, heading_sigma) each interval, b = omega_bias. A move that would bring the robot
/// within wall_margin of a wall keeps its position (it has bumped) and only turns. Each image
/// is I' = light_gain · I + light_offset (saturated), then BGR.
class OmniRobot final : public robot::Camera, public robot::MobileBase {
 public:
  struct Params {
    double dt = 0.25;             ///< s between frames, > 0
    double slip_bias = 0.0;       ///< relative, per run
    double slip_sigma = 0.0;      ///< relative, per interval
    double heading_sigma = 0.0;   ///< rad, per interval
    double omega_bias = 0.0;      ///< rad/s
    double light_gain = 1.0;      ///< > 0
    double light_offset = 0.0;    ///< grey levels
    double wall_margin = 0.3;     ///< m
    std::uint64_t seed = 1;       ///< noise of the motion and of the frames
  };

  OmniRobot(const OmniArena& arena, const GroundPose& start, const Params& params);

  bool grab_into(robot::Frame& frame) override;
  [[nodiscard]] cv::Size size() const override { return arena_->params().image_size; }
  void command_velocity(const robot::PlanarVelocity& v) override { command_ = {v.vx, v.omega}; }

  /// The pose of the last frame (the start before any).
  [[nodiscard]] const GroundPose& pose() const { return pose_; }
  [[nodiscard]] const GroundVelocity& command() const { return command_; }
  [[nodiscard]] long long frames() const { return frames_; }
  /// Moves the robot (a new run from `pose`, commands reset to zero).
  void place(const GroundPose& pose) {
    pose_ = pose;
    command_ = {};
  }

 private:
  const OmniArena* arena_;
  Params p_;
  GroundPose pose_;
  GroundVelocity command_;
  std::mt19937_64 rng_;
  double slip_trial_ = 0.0;
  long long frames_ = 0;
  cv::Mat gray_;
};

/// One leg of a guided run: the velocity (v m/s, ω rad/s) held for `frames` frame intervals.
struct DriveLeg {
  double v = 0.0;
  double omega = 0.0;
  int frames = 0;
};

/// A recorded run: each frame and the true pose it was taken at.
struct RecordedRun {
  std::vector<robot::Frame> frames;
  std::vector<GroundPose> poses;
};

/// Drives `robot` leg by leg from where it stands and records frame 0 (before any command) and
/// the frame after every interval: 1 + Σ frames frames.
[[nodiscard]] RecordedRun drive_legs(OmniRobot& robot, const std::vector<DriveLeg>& legs);

}  // namespace sensorimotor::testbed
