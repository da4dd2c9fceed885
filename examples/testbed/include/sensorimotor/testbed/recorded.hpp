#pragma once
/// \file
/// A camera and a joint group that replay recordings held in memory.

#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

namespace sensorimotor::testbed {

/// A Camera replaying frames in order (copied into the caller's frame); grab_into() returns
/// false after the last one.
class RecordedCamera final : public robot::Camera {
 public:
  /// \param frames at least one frame; all CV_8UC3 of one size, stamps strictly increasing.
  /// \throws InvalidArgument otherwise.
  explicit RecordedCamera(std::vector<robot::Frame> frames);

  bool grab_into(robot::Frame& frame) override;
  [[nodiscard]] cv::Size size() const override { return size_; }

  /// Number of frames not yet grabbed.
  [[nodiscard]] std::size_t remaining() const { return frames_.size() - next_; }

 private:
  std::vector<robot::Frame> frames_;
  std::size_t next_ = 0;
  cv::Size size_;
};

/// One sample of a joint trajectory: positions q (rad) at time t (s).
struct JointSample {
  double t = 0.0;
  Eigen::VectorXd q;
};

/// One command a RecordedJointGroup received.
struct JointCommand {
  enum class Kind { position, velocity };
  double t = 0.0;          ///< clock time when received, s
  Kind kind = Kind::position;
  Eigen::VectorXd values;  ///< rad or rad/s
};

/// A JointGroup whose encoders replay a recorded trajectory and which logs the commands it
/// receives instead of obeying them.
///
/// read_positions() is the piecewise-linear interpolation of the samples at clock.now() (held
/// constant before the first and after the last sample); read_velocities() is the slope of the
/// segment containing clock.now() (zero outside the recording).
class RecordedJointGroup final : public robot::JointGroup {
 public:
  /// \param clock   time source; must outlive this object.
  /// \param samples at least one; each q of the size of the limits, finite, times strictly
  ///                increasing.
  /// \param lower,upper joint limits, rad, lower < upper.
  /// \throws InvalidArgument on any violation.
  RecordedJointGroup(const robot::Clock& clock, std::vector<JointSample> samples,
                     Eigen::VectorXd lower, Eigen::VectorXd upper);

  [[nodiscard]] Eigen::Index size() const override { return lower_.size(); }
  void read_positions(Eigen::VectorXd& q) const override;
  void read_velocities(Eigen::VectorXd& dq) const override;
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return lower_; }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return upper_; }
  void command_positions(const Eigen::VectorXd& q) override;
  void command_velocities(const Eigen::VectorXd& dq) override;

  /// Every command received, in order.
  [[nodiscard]] const std::vector<JointCommand>& commands() const { return commands_; }

 private:
  [[nodiscard]] std::size_t segment() const;  // index i with t_i <= now < t_{i+1}

  const robot::Clock* clock_;
  std::vector<JointSample> samples_;
  Eigen::VectorXd lower_, upper_;
  std::vector<JointCommand> commands_;
};

}  // namespace sensorimotor::testbed
