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
  head_lo_ = head_->lower_limits();
  head_hi_ = head_->upper_limits();
  arm_lo_ = arm_->lower_limits();
  arm_hi_ = arm_->upper_limits();
  head_->read_positions(head_target_);
  arm_->read_positions(arm_target_);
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
      const PostureTargets& t = pattern_->targets(now - start, body_->memory());
      denormalize(t.head, head_lo_, head_hi_, head_target_);
      denormalize(t.arm, arm_lo_, arm_hi_, arm_target_);
      while (next_command <= now + kEps) next_command += params_.command_interval;
    }
    if (now + kEps >= next_control) {  // motor generation, every Δt_mx (eq. 9–10)
      head_->read_positions(q_h_);
      head_->command_velocities(head_pid_.update(head_target_, q_h_));
      arm_->read_positions(q_a_);
      arm_->command_velocities(arm_pid_.update(arm_target_, q_a_));
      while (next_control <= now + kEps) next_control += params_.execution_interval;
    }
    if (now + kEps >= next_frame) {  // perception, every frame
      if (!camera_->grab_into(frame_)) {
        report.camera_ended = true;
        break;
      }
      head_->read_positions(q_h_);
      arm_->read_positions(q_a_);
      const BodyObservation& seen = body_->observe(frame_.image, frame_.stamp, q_h_, q_a_);
      ++report.frames;
      report.records += seen.stored ? 1 : 0;
      if (on_frame) on_frame(seen, frame_.stamp);
      while (next_frame <= now + kEps) next_frame += params_.frame_interval;
    }
  }
  report.filled = full();
  report.elapsed = clock_->now() - start;
  return report;
}

}  // namespace sensorimotor
