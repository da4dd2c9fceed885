#pragma once
/// \file
/// A mobile or walking base driven by a planar velocity.

namespace sensorimotor::robot {

/// Planar velocity of a base in its own frame (x forward, y left, z up).
struct PlanarVelocity {
  double vx = 0.0;     ///< ẋ, forward speed, m/s
  double vy = 0.0;     ///< ẏ, leftward speed, m/s (0 for a non-holonomic base)
  double omega = 0.0;  ///< ω, yaw rate about z, rad/s (counter-clockwise positive)
};

/// A mobile or walking base that tracks a planar velocity command (002 eq. 3, 003 §4).
class MobileBase {
 public:
  virtual ~MobileBase() = default;

  /// Velocity command in the base frame, held until the next command.
  virtual void command_velocity(const PlanarVelocity& v) = 0;

  /// Stop: a zero velocity command.
  void stop() { command_velocity(PlanarVelocity{}); }
};

}  // namespace sensorimotor::robot
