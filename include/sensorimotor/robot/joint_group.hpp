#pragma once
/// \file
/// A group of joints read and commanded together (a head, an arm).

#include <Eigen/Core>

namespace sensorimotor::robot {

/// A group of n joints: encoders, limits and position/velocity commands.
///
/// Units: positions in rad (m for a prismatic joint), velocities in rad/s (m/s). Vectors
/// are ordered as the robot orders the joints (e.g. iCub's arm: shoulder pitch, roll,
/// yaw, elbow, wrist ...). Every vector argument and result has size(). Encoders are read
/// into caller-owned vectors (read_positions(), read_velocities()), so a control loop reads
/// them every cycle without allocating; positions() and velocities() are the allocating
/// convenience forms.
/// The papers' algorithms use only the identity of a group (head vs arm), never its
/// kinematics: 000 §III-B.
class JointGroup {
 public:
  virtual ~JointGroup() = default;

  /// Number of joints n.
  [[nodiscard]] virtual Eigen::Index size() const = 0;

  /// Writes the measured positions q, rad, into `q`, resized to size() (no allocation when it
  /// already has that size).
  virtual void read_positions(Eigen::VectorXd& q) const = 0;

  /// Writes the measured velocities q̇, rad/s, into `dq`, resized to size().
  virtual void read_velocities(Eigen::VectorXd& dq) const = 0;

  /// Measured positions q, rad, in a new vector.
  [[nodiscard]] Eigen::VectorXd positions() const {
    Eigen::VectorXd q(size());
    read_positions(q);
    return q;
  }

  /// Measured velocities q̇, rad/s, in a new vector.
  [[nodiscard]] Eigen::VectorXd velocities() const {
    Eigen::VectorXd dq(size());
    read_velocities(dq);
    return dq;
  }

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
