#include <sensorimotor/body/body_explorer.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/motor/joint_range.hpp>

#include <algorithm>

namespace sensorimotor {

void BodyExplorer::Params::validate() const {
  constexpr const char* f = "BodyExplorer::Params::validate";
  check::positive(command_interval, f, "command_interval");
  check::positive(execution_interval, f, "execution_interval");
  check::positive(frame_interval, f, "frame_interval");
  check::positive(duration, f, "duration");
  head_pid.validate();
  arm_pid.validate();
}

BodyExplorer::BodyExplorer(robot::Camera& camera, robot::JointGroup& head, robot::JointGroup& arm, robot::Clock& clock,
                           MotorPattern& pattern, BodyDefinition& body, const Params& params)
    : camera_(&camera),
      head_(&head),
      arm_(&arm),
      clock_(&clock),
      pattern_(&pattern),
      body_(&body),
      params_((params.validate(), params)),
      head_pid_(params.head_pid),
      arm_pid_(params.arm_pid) {
  constexpr const char* f = "BodyExplorer";
  const auto& m = body.params().memory;
  if (head.size() != m.head_joints) {
    check::fail(f, "head.size()", "must equal the memory's head_joints = " + std::to_string(m.head_joints),
                std::to_string(head.size()));
  }
  if (arm.size() != m.arm_joints) {
    check::fail(f, "arm.size()", "must equal the memory's arm_joints = " + std::to_string(m.arm_joints),
                std::to_string(arm.size()));
  }
  check::vector_size(params_.head_pid.kp, head.size(), f, "params.head_pid.kp");
  check::vector_size(params_.arm_pid.kp, arm.size(), f, "params.arm_pid.kp");
}

ExplorationReport BodyExplorer::run(const FrameCallback& on_frame) {
  ExplorationReport report;
  const double start = clock_->now();
  const Eigen::VectorXd head_lo = head_->lower_limits(), head_hi = head_->upper_limits();
  const Eigen::VectorXd arm_lo = arm_->lower_limits(), arm_hi = arm_->upper_limits();
  Eigen::VectorXd head_target = head_->positions(), arm_target = arm_->positions();
  head_pid_.reset();
  arm_pid_.reset();

  // Three periodic events on the robot's clock; each is handled when its time has come.
  double next_command = start, next_control = start, next_frame = start + params_.frame_interval;
  constexpr double kEps = 1e-9;
  auto full = [&]() { return params_.target_records > 0 && body_->memory().size() >= params_.target_records; };

  while (!full() && clock_->now() - start < params_.duration) {
    clock_->sleep_until(std::min({next_command, next_control, next_frame}));
    const double now = clock_->now();
    if (now + kEps >= next_command) {  // motor intention, every Δt_mc
      const PostureTargets t = pattern_->targets(now - start, body_->memory());
      head_target = denormalize(t.head, head_lo, head_hi);
      arm_target = denormalize(t.arm, arm_lo, arm_hi);
      while (next_command <= now + kEps) next_command += params_.command_interval;
    }
    if (now + kEps >= next_control) {  // motor generation, every Δt_mx (eq. 9–10)
      head_->command_velocities(head_pid_.update(head_target, head_->positions()));
      arm_->command_velocities(arm_pid_.update(arm_target, arm_->positions()));
      while (next_control <= now + kEps) next_control += params_.execution_interval;
    }
    if (now + kEps >= next_frame) {  // perception, every frame
      const std::optional<robot::Frame> frame = camera_->grab();
      if (!frame) {
        report.camera_ended = true;
        break;
      }
      const BodyObservation& seen = body_->observe(frame->image, frame->stamp, head_->positions(), arm_->positions());
      ++report.frames;
      report.records += seen.stored ? 1 : 0;
      if (on_frame) on_frame(seen, frame->stamp);
      while (next_frame <= now + kEps) next_frame += params_.frame_interval;
    }
  }
  report.filled = full();
  report.elapsed = clock_->now() - start;
  return report;
}

}  // namespace sensorimotor
