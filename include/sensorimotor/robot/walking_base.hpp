#pragma once
/// \file
/// A walking base that also takes planar position steps (002 §5: "the walk primitive of the
/// robot receives commands in position").

#include <sensorimotor/robot/mobile_base.hpp>

namespace sensorimotor::robot {

/// A planar displacement in the base frame at the moment it is commanded (x forward, y left).
struct PlanarDisplacement {
  double dx = 0.0;    ///< forward, m
  double dy = 0.0;    ///< leftward, m
  double dyaw = 0.0;  ///< yaw, rad (counter-clockwise positive)
};

/// A walking base (e.g. a humanoid's walk engine: NAOqi's moveTo, a footstep planner) that
/// walks a commanded displacement at its own pace and then stops by itself, so that a command
/// that is not followed by another in time ends safely. command_velocity() (MobileBase) holds a
/// velocity as before.
class WalkingBase : public MobileBase {
 public:
  /// Starts walking `d` from the current pose, replacing any motion in progress (an unfinished
  /// displacement or a held velocity); returns at once.
  virtual void command_displacement(const PlanarDisplacement& d) = 0;

  /// True while a displacement or a non-zero velocity is being executed.
  [[nodiscard]] virtual bool moving() const = 0;
};

}  // namespace sensorimotor::robot
