#pragma once
/// \file
/// Time source of a robot.

namespace sensorimotor::robot {

/// A monotonic clock in seconds, shared by the camera and the joint groups of a robot.
///
/// The loops read time only through this interface, so the same code runs on a real robot
/// (wall or middleware time) and in a deterministic simulation (time advanced by
/// sleep_until).
class Clock {
 public:
  virtual ~Clock() = default;

  /// Current time, s. Never decreases.
  [[nodiscard]] virtual double now() const = 0;

  /// Blocks (or, in a simulation, advances time) until now() >= t, t in s.
  /// Returns at once when t <= now().
  virtual void sleep_until(double t) = 0;
};

}  // namespace sensorimotor::robot
