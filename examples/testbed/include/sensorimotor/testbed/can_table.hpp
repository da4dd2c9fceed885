#pragma once
/// \file
/// Box-shaped cans on a table, seen by the head camera of a walking humanoid (002 §5, Fig. 6
/// and 8): a walking base taking displacements, a pan/tilt neck and a camera with perception
/// delays, walk noise and slips, missed detections and false blobs, and the ground truth.

#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/joint_group.hpp>
#include <sensorimotor/robot/walking_base.hpp>
#include <sensorimotor/testbed/clock.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <utility>

namespace sensorimotor::testbed {

/// A planar pose in the world: position (m) and yaw (rad).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

/// The world of 002's experiment: two or more similar cans a few cm apart on a table, a Nao-like
/// robot walking toward one of them.
///
/// World frame: x toward the cans (the table's depth), y to the left seen from the robot's start,
/// z up, m. Each can is a box (width × depth × height) standing on the table top with its front
/// face in the plane x = 0, facing −x; can i has its centre at y_i = ((n − 1)/2 − i)(width +
/// spacing), so can 0 is the leftmost seen from the front. Only the front face has the salient
/// colour (002 Fig. 2: "the lateral face of the can … is not salient"); sides and top are dull.
/// Behind the cans the table (top at table_height, front edge at x = −table_overhang), the floor
/// (z = 0) and a wall (x = wall_distance), each with a seeded texture.
///
/// The robot: its ground frame G (between the feet: x forward, y left, z up) at pose() in the
/// world; a neck pivot at neck_pivot in G turning by yaw β then pitch α (α > 0 looks down, β > 0
/// left); a pinhole camera (fx, fy, cx, cy, size; OpenCV's pixel frame, pixel centres at integer
/// coordinates) at camera_in_head in the head frame, looking along its x axis — the geometry of
/// sensorimotor::NeckCamera, rendered here by independent code.
///
/// Robot interfaces, all on the DeterministicClock given:
///  - base(): a robot::WalkingBase. A displacement d is walked at the mean speeds v (002 §5:
///    [0.022 m/s, 0.04 m/s, 0.106 rad/s]) in T = max_i |d_i| / v_i as one constant twist, at a pace
///    that varies per command by (1 + N(0, pace_noise)) ("irregular performance of the walk
///    primitive"); what is actually walked is d with each component scaled by (1 + N(0,
///    walk_noise)) plus N(0, walk_noise_abs · √(T / 1 s)), and slips come as a Poisson process
///    of slip_rate per second of walking, each adding N(0, slip_xy) m and N(0, slip_yaw) rad: the
///    longer a command, the less its outcome is what was asked. A velocity is held (with one
///    noise draw per command) until the next.
///  - neck(): a 2-joint robot::JointGroup (α, β) that moves to a position command at neck_speed
///    rad/s per joint, within its limits; velocity commands are integrated.
///  - camera(): a robot::Camera. grab_into() renders the view at the call (the frame's stamp),
///    then lets the clock run for the perception delay before returning: delays are drawn per
///    frame, delay_mean × (1 + N(0, delay_jitter)) (at least 10 % of the mean), plus with
///    probability peak_probability an unexpected peak of U(peak_min, peak_max) s (002 §5: "the
///    expected delay profile was occasionally exceeded in more than 2000 ms"). The robot keeps
///    walking meanwhile. Per frame, each can's face is degraded with probability miss_probability
///    (a shadow that takes it out of the salient colour, or a band that cuts it in two), and with
///    probability false_blob_probability a small salient reflection appears near the cans; every
///    pixel gets seeded noise.
/// Ground truth: target(), can_location(i) (ζ of can i in G), the face polygons of the last frame
/// (can_at()), and goal_error() (the robot's pose against the goal in front of the target).
/// Every draw comes from one std::mt19937_64 seeded with `seed`: same seed, same run. Rendering
/// and the interfaces allocate nothing once the first frame is drawn.
class CanTable {
 public:
  static constexpr int max_cans = 5;

  struct Params {
    std::uint64_t seed = 1;
    int cans = 2;                 ///< in [1, max_cans]
    int target = 0;               ///< the can to approach, in [0, cans)
    double can_width = 0.06, can_depth = 0.06, can_height = 0.10;  ///< m
    double spacing = 0.04;        ///< gap between neighbouring cans, m (002: about 4 cm)
    double table_height = 0.25;   ///< m
    double table_overhang = 0.10; ///< m of table in front of the cans
    double wall_distance = 1.5;   ///< m behind the cans
    cv::Vec3b face_colour{45, 45, 205};      ///< BGR of the salient front faces
    cv::Vec3b side_colour{95, 120, 105};     ///< BGR of the other faces
    Pose2 start{-0.9, 0.0, 0.0};             ///< G's start pose in the world
    Eigen::Vector2d neck_start{0.35, 0.0};   ///< (α, β), rad
    // camera and neck (Nao-like; must match the NeckCamera the loop is given)
    double fx = 288.6, fy = 288.6, cx = 159.5, cy = 119.5;
    cv::Size size{320, 240};
    Eigen::Vector3d neck_pivot{0.0, 0.0, 0.42};
    Eigen::Vector3d camera_in_head{0.05, 0.0, 0.06};
    Eigen::Vector2d neck_lower{-0.6, -2.0}, neck_upper{0.8, 2.0};
    double neck_speed = 4.0;      ///< rad/s (002 §5)
    // walk
    double walk_vx = 0.022, walk_vy = 0.04, walk_omega = 0.106;  ///< mean speeds (002 §5)
    double walk_noise = 0.08;     ///< relative sd of each walked component
    /// sd per √s of walking: m, m, rad. About 1 cm after a 1.7 s step, a small humanoid's
    /// odometry; with a third of it the anticipation stayed accurate to a few mm over the long
    /// delay and 002 Fig. 7's loss of discriminative power did not show on every seed range.
    Eigen::Vector3d walk_noise_abs{0.009, 0.009, 0.024};
    double pace_noise = 0.1;      ///< relative sd of the walking pace, per command
    double slip_rate = 0.15;      ///< slips per second of walking
    double slip_xy = 0.01, slip_yaw = 0.02;  ///< sd of a slip, m and rad
    // perception
    double delay_mean = 0.3;      ///< s (002: about 300 ms and 1700 ms)
    double delay_jitter = 0.15;   ///< relative sd
    double peak_probability = 0.02;
    double peak_min = 1.0, peak_max = 3.0;  ///< s
    double miss_probability = 0.002;         ///< per can and frame
    double false_blob_probability = 0.03;    ///< per frame
    double pixel_noise = 5.0;     ///< grey levels (sd)
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };

  /// \throws InvalidArgument when params are invalid.
  CanTable(DeterministicClock& clock, const Params& params);
  CanTable(const CanTable&) = delete;
  CanTable& operator=(const CanTable&) = delete;

  [[nodiscard]] robot::WalkingBase& base() { return base_; }
  [[nodiscard]] robot::JointGroup& neck() { return neck_; }
  [[nodiscard]] robot::Camera& camera() { return camera_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// G's pose in the world now.
  [[nodiscard]] Pose2 pose() const;
  [[nodiscard]] int target() const { return params_.target; }
  /// Can i's front-face centre in the world, m.
  [[nodiscard]] Eigen::Vector3d face_centre(int i) const;
  /// ζ = (ρ, θ, ι, φ) of can i's face in G now (φ: yaw of the inward normal, +x in the world).
  [[nodiscard]] std::array<double, 4> can_location(int i) const;
  /// The goal of can i: the pose from which its face is seen at distance `rho` straight ahead.
  [[nodiscard]] Pose2 goal(int i, double rho) const;
  /// Distance (m) and yaw difference (rad, absolute) of G from goal(i, rho) now.
  [[nodiscard]] std::pair<double, double> goal_error(int i, double rho) const;

  /// The can whose front face covers pixel px in the last frame drawn (degraded or not); empty
  /// when none does.
  [[nodiscard]] std::optional<int> can_at(const cv::Point2d& px) const;
  /// True when can i's face was degraded in the last frame.
  [[nodiscard]] bool degraded(int i) const { return degraded_[static_cast<std::size_t>(i)]; }
  /// The delay of the last frame, s.
  [[nodiscard]] double last_delay() const { return last_delay_; }
  /// Frames drawn so far.
  [[nodiscard]] std::size_t frames() const { return frames_; }

 private:
  class Base final : public robot::WalkingBase {
   public:
    explicit Base(CanTable& world) : world_(&world) {}
    void command_velocity(const robot::PlanarVelocity& v) override;
    void command_displacement(const robot::PlanarDisplacement& d) override;
    [[nodiscard]] bool moving() const override;

   private:
    CanTable* world_;
  };
  class Neck final : public robot::JointGroup {
   public:
    explicit Neck(CanTable& world) : world_(&world) {}
    [[nodiscard]] Eigen::Index size() const override { return 2; }
    void read_positions(Eigen::VectorXd& q) const override;
    void read_velocities(Eigen::VectorXd& dq) const override;
    [[nodiscard]] Eigen::VectorXd lower_limits() const override;
    [[nodiscard]] Eigen::VectorXd upper_limits() const override;
    void command_positions(const Eigen::VectorXd& q) override;
    void command_velocities(const Eigen::VectorXd& dq) override;

   private:
    CanTable* world_;
  };
  class Camera final : public robot::Camera {
   public:
    explicit Camera(CanTable& world) : world_(&world) {}
    bool grab_into(robot::Frame& frame) override;
    [[nodiscard]] cv::Size size() const override { return world_->params_.size; }

   private:
    CanTable* world_;
  };

  // A convex polygon in pixels (at most 8 vertices after clipping).
  struct Polygon {
    std::array<cv::Point2d, 8> p{};
    int n = 0;
  };

  void sync() const;
  double normal();
  double uniform();
  void render(cv::Mat& image);
  void draw_background(cv::Mat& image) const;
  bool project_face(const std::array<Eigen::Vector3d, 4>& corners, Polygon& out) const;
  static void fill(cv::Mat& image, const Polygon& poly, const cv::Vec3b& colour);
  [[nodiscard]] Eigen::Matrix3d world_R_head() const;
  [[nodiscard]] Eigen::Vector3d camera_centre() const;

  DeterministicClock* clock_;
  Params params_;
  Base base_;
  Neck neck_;
  Camera camera_;
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;

  // Lazily integrated state (synced to the clock on every read and command).
  mutable Pose2 pose_;
  mutable double synced_ = 0.0;
  mutable Eigen::Vector2d neck_q_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d neck_target_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d neck_velocity_ = Eigen::Vector2d::Zero();
  mutable Eigen::Vector2d neck_achieved_ = Eigen::Vector2d::Zero();
  bool neck_velocity_mode_ = false;
  double twist_[3] = {0.0, 0.0, 0.0};  // body-frame (ẋ, ẏ, ω) being walked
  double twist_end_ = 0.0;            // when it ends (+inf for a held velocity)

  cv::Mat noise_;  // CV_8SC1 noise tile, added at a random offset per frame
  std::array<Polygon, max_cans> faces_{};
  std::array<bool, max_cans> visible_{}, degraded_{};
  double last_delay_ = 0.0;
  std::size_t frames_ = 0;
};

}  // namespace sensorimotor::testbed
