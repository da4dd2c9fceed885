#pragma once
/// \file
/// A group of joints read and commanded together (a head, an arm).

#include <Eigen/Core>

namespace sensorimotor::robot {

/// A group of n joints: encoders, limits and position/velocity commands.
///
/// Units: positions in rad (m for a prismatic joint), velocities in rad/s (m/s). Vectors
/// are ordered as the robot orders the joints (e.g. iCub's arm: shoulder pitch, roll,
/// yaw, elbow, wrist ...). Every vector argument and result has size().
/// The papers' algorithms use only the identity of a group (head vs arm), never its
/// kinematics: 000 §III-B.
class JointGroup {
 public:
  virtual ~JointGroup() = default;

  /// Number of joints n.
  [[nodiscard]] virtual Eigen::Index size() const = 0;

  /// Measured positions q, rad.
  [[nodiscard]] virtual Eigen::VectorXd positions() const = 0;

  /// Measured velocities q̇, rad/s.
  [[nodiscard]] virtual Eigen::VectorXd velocities() const = 0;

  /// Lower joint limits q_min, rad (q_min < q_max element-wise).
  [[nodiscard]] virtual Eigen::VectorXd lower_limits() const = 0;

  /// Upper joint limits q_max, rad.
  [[nodiscard]] virtual Eigen::VectorXd upper_limits() const = 0;

  /// Position command (the robot's own position controller tracks it), rad.
  virtual void command_positions(const Eigen::VectorXd& q) = 0;

  /// Velocity command, held until the next command, rad/s.
  virtual void command_velocities(const Eigen::VectorXd& dq) = 0;
};

}  // namespace sensorimotor::robot
