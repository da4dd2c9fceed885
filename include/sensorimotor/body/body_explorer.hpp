#pragma once
/// \file
/// The body-definition experiment driven through the robot interfaces (000 Fig. 3, §IV).

#include <sensorimotor/body/body_definition.hpp>
#include <sensorimotor/body/motor_pattern.hpp>
#include <sensorimotor/motor/pid_controller.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>

#include <cstddef>
#include <functional>

namespace sensorimotor {

/// How an exploration ended.
struct ExplorationReport {
  bool filled = false;          ///< the memory reached Params::target_records
  double elapsed = 0.0;         ///< s from the start to the end (the fill time when filled)
  std::size_t frames = 0;       ///< camera frames processed
  std::size_t records = 0;      ///< records stored (including any the ring forgot)
  bool camera_ended = false;    ///< the camera stream ended before the other conditions
};

/// Body exploration (000 Fig. 3): the motor intention gives head and arm targets every command
/// interval Δt_mc; a PID (eq. 9–10) turns them into velocity commands every execution
/// interval Δt_mx; every camera frame goes with the postures read at its time into
/// BodyDefinition (the postures read just after the grab stand for the frame's time). It talks to the robot only through robot::Camera, robot::JointGroup and
/// robot::Clock, so a simulation and a real robot run the same code.
///
/// Targets are normalised joint positions in [−1, 1] and are mapped to each group's limits;
/// the PID works in the groups' units (rad) and its gains are in 1/s. Encoders are read and
/// frames grabbed into the explorer's own storage (JointGroup::read_positions,
/// Camera::grab_into), so once running a step allocates nothing (tests/body: a whole
/// exploration on an allocation-free robot).
class BodyExplorer {
 public:
  struct Params {
    double command_interval = 0.1;    ///< Δt_mc, s (000 Table II)
    double execution_interval = 0.02; ///< Δt_mx, s (000 Table II)
    double frame_interval = 1.0 / 30; ///< camera period, s: the time waited before each grab()
    double duration = 600.0;          ///< stop after this long, s
    std::size_t target_records = 25;  ///< stop once the memory holds this many records (0: never)
    PidController::Params head_pid;   ///< gains for the head group
    PidController::Params arm_pid;    ///< gains for the arm group
    void validate() const;
  };

  /// Called after every frame with the observation (e.g. to score a stored record).
  using FrameCallback = std::function<void(const BodyObservation&, double stamp)>;

  /// All references must outlive the explorer. The groups' sizes must match the memory's
  /// head_joints / arm_joints and the PIDs'.
  /// \throws InvalidArgument on sizes that disagree or invalid parameters.
  BodyExplorer(robot::Camera& camera, robot::JointGroup& head, robot::JointGroup& arm, robot::Clock& clock,
               MotorPattern& pattern, BodyDefinition& body, const Params& params);

  /// Runs until the memory holds target_records, duration has passed or the camera ends.
  /// `on_frame` sees each observation (valid until the callback returns; copy it to keep it).
  ExplorationReport run(const FrameCallback& on_frame = {});

 private:
  robot::Camera* camera_;
  robot::JointGroup* head_;
  robot::JointGroup* arm_;
  robot::Clock* clock_;
  MotorPattern* pattern_;
  BodyDefinition* body_;
  Params params_;
  PidController head_pid_, arm_pid_;
  // Per-step storage, sized by the first step.
  Eigen::VectorXd head_lo_, head_hi_, arm_lo_, arm_hi_;
  Eigen::VectorXd head_target_, arm_target_, q_h_, q_a_;
  robot::Frame frame_;
};

}  // namespace sensorimotor
