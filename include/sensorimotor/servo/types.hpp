#pragma once
/// \file
/// Fixed-capacity Eigen types of the servo module: a step of a controller never touches the
/// heap, whatever the number of joints up to kMaxJoints.

#include <Eigen/Core>

namespace sensorimotor::servo {

/// Most joints a TaskSolver or ViewController handles (a 7-DOF arm plus a torso fits).
inline constexpr Eigen::Index kMaxJoints = 16;

/// Most task rows: 3 (001 eq. 7), 5 (eq. 11), 6 (eq. 11 with the rotation about the ray held).
inline constexpr Eigen::Index kMaxTaskRows = 6;

/// A joint-space vector (rad or rad/s), at most kMaxJoints long, stored inline.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;

/// A task-space vector, at most kMaxTaskRows long, stored inline.
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxTaskRows, 1>;

/// An m×n task Jacobian J_task_q, m <= kMaxTaskRows, n <= kMaxJoints, stored inline.
using TaskMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxTaskRows, kMaxJoints>;

/// An n×m generalised inverse, stored inline.
using InverseMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxTaskRows>;

/// An n×n joint-space matrix (a null-space projector), stored inline.
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>;

/// A 3×4 camera calibration matrix A of 001 eq. (1).
using Calibration = Eigen::Matrix<double, 3, 4>;

/// A 2×3 image Jacobian J_im of 001 eq. (2), px/m.
using ImageJacobian = Eigen::Matrix<double, 2, 3>;

}  // namespace sensorimotor::servo
