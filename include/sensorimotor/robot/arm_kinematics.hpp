#pragma once
/// \file
/// Forward kinematics of an arm.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sensorimotor::robot {

/// Forward kinematics of an n-joint serial arm, all in the arm's base frame.
///
/// pose(q) = base_T_tool, the tool (hand, or a point of a held object) frame in the base
/// frame; translation in m. jacobian(q) is the 6×n geometric Jacobian
/// J_twist_q = [J_pos; J_rot]: rows 0–2 map q̇ (rad/s) to the tool point's linear velocity
/// in the base frame (m/s), rows 3–5 to the tool's angular velocity in the base frame
/// (rad/s). 001 §II uses J_pos and J_rot of the grasped object.
class ArmKinematics {
 public:
  virtual ~ArmKinematics() = default;

  /// Number of joints n.
  [[nodiscard]] virtual Eigen::Index dof() const = 0;

  /// base_T_tool for joint positions q (size dof(), rad).
  [[nodiscard]] virtual Eigen::Isometry3d pose(const Eigen::VectorXd& q) const = 0;

  /// 6×n geometric Jacobian [J_pos; J_rot] at q, in the base frame.
  [[nodiscard]] virtual Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(
      const Eigen::VectorXd& q) const = 0;

  /// jacobian(q) written into caller-owned storage J (resized to 6 × dof(); no allocation when
  /// it already has that size), so that a control loop reads it every cycle without
  /// allocating. The default copies jacobian(q) (which allocates); override it where the
  /// Jacobian can be built in place.
  virtual void jacobian_into(const Eigen::VectorXd& q, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const {
    J = jacobian(q);
  }

  /// Tool point in the base frame, m: the translation of pose(q).
  [[nodiscard]] Eigen::Vector3d position(const Eigen::VectorXd& q) const {
    return pose(q).translation();
  }
};

}  // namespace sensorimotor::robot
