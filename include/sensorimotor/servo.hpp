#pragma once
/// \file
/// servo: object observation control of 001 §II — image Jacobian, camera-ray null vector,
/// centring/size controller with null-space joint-limit avoidance, depth-rotation
/// controller, view angles.

#include <sensorimotor/servo/image_jacobian.hpp>
#include <sensorimotor/servo/joint_limits.hpp>
#include <sensorimotor/servo/task_solver.hpp>
#include <sensorimotor/servo/types.hpp>
#include <sensorimotor/servo/view_angles.hpp>
#include <sensorimotor/servo/view_controller.hpp>
