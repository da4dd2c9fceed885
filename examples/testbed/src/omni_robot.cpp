#include <sensorimotor/testbed/omni_robot.hpp>

#include <opencv2/imgproc.hpp>

namespace sensorimotor::testbed {

OmniRobot::OmniRobot(const OmniArena& arena, const GroundPose& start, const Params& params)
    : arena_(&arena), p_(params), pose_(start), rng_(params.seed) {
  if (p_.slip_bias > 0.0) slip_trial_ = std::normal_distribution<double>(0.0, p_.slip_bias)(rng_);
}

bool OmniRobot::grab_into(robot::Frame& frame) {
  if (frames_ > 0) {
    std::normal_distribution<double> unit(0.0, 1.0);
    const double slip = 1.0 + slip_trial_ + p_.slip_sigma * unit(rng_);
    const double heading = p_.heading_sigma * unit(rng_);
    const GroundVelocity actual{command_.v * slip, command_.omega + p_.omega_bias + heading / p_.dt};
    GroundPose next = advance(pose_, actual, p_.dt);
    if (!arena_->inside(next, p_.wall_margin)) {
      next.x = pose_.x;
      next.y = pose_.y;
    }
    pose_ = next;
  }
  const std::uint64_t frame_seed = (p_.seed << 32) ^ static_cast<std::uint64_t>(frames_);
  arena_->render(pose_, command_, frame_seed, gray_);
  gray_.convertTo(gray_, CV_8U, p_.light_gain, p_.light_offset);
  frame.image.create(gray_.size(), CV_8UC3);
  cv::cvtColor(gray_, frame.image, cv::COLOR_GRAY2BGR);
  frame.stamp = static_cast<double>(frames_) * p_.dt;
  ++frames_;
  return true;
}

RecordedRun drive_legs(OmniRobot& robot, const std::vector<DriveLeg>& legs) {
  RecordedRun run;
  robot::Frame frame;
  const auto grab = [&] {
    robot.grab_into(frame);
    run.frames.push_back(frame);
    run.poses.push_back(robot.pose());
  };
  grab();
  for (const DriveLeg& leg : legs) {
    for (int i = 0; i < leg.frames; ++i) {
      robot.command_velocity({leg.v, 0.0, leg.omega});
      grab();
    }
  }
  return run;
}

}  // namespace sensorimotor::testbed
