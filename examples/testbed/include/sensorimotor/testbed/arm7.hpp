#pragma once
/// \file
/// A 7-DOF anthropomorphic arm holding a ball in front of a fixed calibrated pinhole camera
/// (the setting of 001 §II and §IV: ARMAR-III's right arm seen by its static right eye).

#include <sensorimotor/robot/arm_kinematics.hpp>
#include <sensorimotor/robot/joint_group.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <array>
#include <optional>

namespace sensorimotor::testbed {

/// One row of a classic Denavit–Hartenberg table and the joint's range.
///
/// link_T_next = Rz(q + offset) Tz(d) Tx(a) Rx(alpha); lengths in m, angles and limits in rad.
/// The joint rotates about the z axis of the frame the row starts from.
struct DhJoint {
  double a = 0.0;
  double alpha = 0.0;
  double d = 0.0;
  double offset = 0.0;
  double q_min = 0.0;
  double q_max = 0.0;
};

/// A fixed pinhole camera: intrinsics K, pose cam_T_base, image size.
///
/// Camera frame: x right, y down, z along the optical axis. Pixel of a point p (base frame):
/// s [u v 1]ᵀ = A [p; 1] with A = K [cam_R_base | cam_t_base] (001 eq. 1), s = depth z_cam.
struct PinholeCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d cam_T_base = Eigen::Isometry3d::Identity();
  cv::Size size{640, 480};

  /// A = K [R | t], 3×4, maps base-frame points to pixels.
  [[nodiscard]] Eigen::Matrix<double, 3, 4> calibration() const;

  /// Pixel (u, v) of p_base; std::nullopt when p lies at or behind the camera plane.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_base) const;

  /// Optical centre in the base frame, m.
  [[nodiscard]] Eigen::Vector3d centre_base() const;

  /// Principal point (c_x, c_y), px.
  [[nodiscard]] Eigen::Vector2d principal_point() const { return {K(0, 2), K(1, 2)}; }

  /// Camera at `eye` (base frame, m) looking at `target`, image "up" as close as possible to
  /// `up`; focal length f px, principal point at the image centre.
  /// \throws InvalidArgument when eye == target, up is parallel to the view direction,
  ///         f <= 0 or the size is empty.
  static PinholeCamera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up, double f, cv::Size size);
};

/// ARMAR-III-like right arm: shoulder (3 intersecting axes), elbow, wrist (3 axes), holding
/// a ball; the tool of robot::ArmKinematics is the ball's centre with the hand's orientation.
///
/// Base frame at the right shoulder: x forward, y left, z up, m. Joints (DH rows of dh()):
/// 0 shoulder flexion (+ raises the arm forward), 1 shoulder abduction (+ raises it
/// sideways), 2 humeral rotation, 3 elbow flexion, 4 forearm pronation, 5 wrist flexion,
/// 6 wrist deviation. Upper arm 0.30 m, forearm 0.27 m, ball centre 0.12 m beyond the wrist
/// and 0.05 m off the palm, ball radius 0.04 m; limits are human-like ranges narrowed like a
/// robot's (e.g. elbow [0°, 145°], wrist deviation ±30°). The camera (640×480, f = 500 px)
/// sits 0.35 m above the shoulder and 0.17 m towards the body centre, looking at the space in
/// front of the chest.
///
/// jacobian(q) is the geometric Jacobian of the ball's centre: column i is
/// [z_i × (p − o_i); z_i] for joint axis z_i through o_i, all in the base frame.
class Arm7 final : public robot::ArmKinematics {
 public:
  Arm7() : Arm7(1.0) {}
  /// The same arm with every length (upper arm, forearm, the ball's offset from the wrist)
  /// multiplied by link_scale: the kinematics a controller is given with a model error
  /// (e.g. 1.02 for 2 % long links); limits, ball radius and camera unchanged.
  /// \throws InvalidArgument unless link_scale is in [0.5, 2].
  explicit Arm7(double link_scale);

  [[nodiscard]] Eigen::Index dof() const override { return 7; }

  /// base_T_ball. \throws InvalidArgument when q has not 7 finite elements.
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::VectorXd& q) const override;

  /// 6×7 [J_pos; J_rot] of the ball's centre. \throws InvalidArgument like pose().
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const override;

  /// jacobian(q) into J without allocating once J is 6×7. \throws InvalidArgument like pose().
  void jacobian_into(const Eigen::VectorXd& q, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const override;

  /// base_T_hand: the frame after the last joint (wrist centre, hand orientation).
  [[nodiscard]] Eigen::Isometry3d hand_pose(const Eigen::VectorXd& q) const;

  /// Positions of the shoulder, elbow, wrist centre and ball centre, base frame, m.
  [[nodiscard]] std::array<Eigen::Vector3d, 4> skeleton(const Eigen::VectorXd& q) const;

  [[nodiscard]] const std::array<DhJoint, 7>& dh() const { return dh_; }
  [[nodiscard]] Eigen::VectorXd lower_limits() const;
  [[nodiscard]] Eigen::VectorXd upper_limits() const;

  /// A relaxed start configuration: upper arm forward-down, elbow bent, ball in view.
  [[nodiscard]] Eigen::VectorXd home() const;

  [[nodiscard]] const PinholeCamera& camera() const { return camera_; }
  [[nodiscard]] double ball_radius() const { return ball_radius_; }
  [[nodiscard]] const Eigen::Isometry3d& hand_T_ball() const { return hand_T_ball_; }

  /// Image diameter of the ball, px: 2 f r / sqrt(D² − r²) for a ball of radius r whose
  /// centre is D from the optical centre (exact for a ball on the optical axis, f = K(0,0)).
  /// std::nullopt when the camera is inside the ball or the ball is behind the camera.
  [[nodiscard]] std::optional<double> ball_image_size(const Eigen::VectorXd& q) const;

 private:
  void check_q(const Eigen::VectorXd& q, const char* function) const;
  // base_T_link_i for i = 0..7 (link 0 = the frame of the first joint axis).
  [[nodiscard]] std::array<Eigen::Isometry3d, 8> frames(const Eigen::VectorXd& q) const;

  std::array<DhJoint, 7> dh_;
  Eigen::Isometry3d base_T_link0_;
  Eigen::Isometry3d hand_T_ball_;
  double ball_radius_;
  PinholeCamera camera_;
};

/// A velocity-controlled joint group with mechanical stops: command_velocities(q̇) is held
/// and advance(dt) integrates q ← clamp(q + q̇ dt, q_min, q_max). velocities() is the
/// velocity actually achieved in the last advance() (zero where a stop blocked the joint).
class SimulatedJoints final : public robot::JointGroup {
 public:
  /// \param q0 start positions, inside [lower, upper]; lower < upper element-wise, all finite.
  /// \throws InvalidArgument otherwise.
  SimulatedJoints(Eigen::VectorXd q0, Eigen::VectorXd lower, Eigen::VectorXd upper);

  [[nodiscard]] Eigen::Index size() const override { return q_.size(); }
  void read_positions(Eigen::VectorXd& q) const override { q = q_; }
  void read_velocities(Eigen::VectorXd& dq) const override { dq = achieved_; }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return lower_; }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return upper_; }

  /// Moves at once to q (a converged position controller).
  /// \throws InvalidArgument when q has the wrong size, is not finite or lies outside the limits.
  void command_positions(const Eigen::VectorXd& q) override;

  /// \throws InvalidArgument when dq has the wrong size or is not finite.
  void command_velocities(const Eigen::VectorXd& dq) override;

  /// Integrates the held velocity over dt >= 0 s, stopping joints at their limits.
  void advance(double dt);

  /// True when joint j sits at one of its stops.
  [[nodiscard]] bool at_limit(Eigen::Index j) const;

 private:
  Eigen::VectorXd q_, lower_, upper_, dq_, achieved_;
};

}  // namespace sensorimotor::testbed
