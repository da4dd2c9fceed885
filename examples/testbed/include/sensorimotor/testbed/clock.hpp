#pragma once
/// \file
/// Deterministic simulated time.

#include <sensorimotor/robot/clock.hpp>

namespace sensorimotor::testbed {

/// A Clock whose time moves only when told: sleep_until(t) jumps to t, advance(dt) adds dt.
/// Runs are reproducible and as fast as the computation allows.
class DeterministicClock final : public robot::Clock {
 public:
  /// \param start initial time, s (finite).
  explicit DeterministicClock(double start = 0.0);

  [[nodiscard]] double now() const override { return now_; }

  /// Jumps to t when t > now(); never goes back. \throws InvalidArgument on NaN/Inf.
  void sleep_until(double t) override;

  /// Adds dt >= 0 seconds. \throws InvalidArgument when dt < 0 or not finite.
  void advance(double dt);

 private:
  double now_;
};

}  // namespace sensorimotor::testbed
