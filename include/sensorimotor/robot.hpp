#pragma once
/// \file
/// robot: the pure-virtual robot I/O the loops talk through. The library implements none of
/// them; a user implements them over YARP, ROS 2 or a vendor SDK, the testbed over
/// synthetic worlds.

#include <sensorimotor/robot/arm_kinematics.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>
#include <sensorimotor/robot/mobile_base.hpp>
#include <sensorimotor/robot/walking_base.hpp>
