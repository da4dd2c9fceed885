#pragma once
/// \file
/// The body-definition world of 000 §IV: a pan/tilt head camera looking at a planar arm.

#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

namespace sensorimotor::testbed {

/// A synthetic robot for body definition: a 2-joint head (pan, tilt) carrying a 320×240
/// camera, a planar 3-joint arm (shoulder, elbow, wrist) drawn as coloured links over a
/// textured wall, an optional person moving a green ball, camera noise and flicker.
///
/// Geometry (all in px of an 1040×720 "wall" image W, x right, y down):
/// - The camera sees the window of W centred at c = (520 + k·pan, 360 − k·tilt), k = 400 px/rad,
///   pan ∈ [−0.9, 0.9] rad, tilt ∈ [−0.6, 0.6] rad (a pan/tilt head looking at a far plane).
/// - The shoulder is fixed at S = (450, 620). Link directions are absolute angles from "up"
///   (−y), clockwise positive: φ1 = q0, φ2 = q0 + q1, φ3 = q0 + q1 + q2, with link lengths
///   170 (upper arm), 140 (forearm), 45 (hand) px; p_elbow = S + 170 (sin φ1, −cos φ1), etc.
///   Limits q0 ∈ [−1, 1], q1 ∈ [−0.2, 2], q2 ∈ [−1.2, 1.2] rad.
/// - Joints obey velocity commands (rad/s, saturated at max_joint_speed) and position
///   commands (moved toward at max_joint_speed); positions stop at the limits.
/// - The distractor (a green ball of radius 16 px held by a person's forearm, 22 px wide,
///   reaching from 140 px to the lower right of the ball) either wanders between random points of the arm's workspace
///   at 80–220 px/s with pauses, or mirrors the hand: ball = hand reflected about the vertical
///   line x = 620, so it moves exactly as fast as the hand. It is drawn in front of the
///   arm (it passes between the camera and the arm).
/// - The hard distractor (000 §IV-B's "large blob", a person reacting to the robot) wanders
///   like the random one, with four differences: the ball's colour is drawn per world (each
///   BGR channel uniform in [20, 235], from the seed), one move in five brings the ball close
///   to the camera (its radius grows along the move to 40–64 px, and shrinks back on a later
///   move), at every start of the arm's motion (|q̇_arm| rising past 0.1 rad/s) the person
///   starts a move at the same time with probability ½ and then stops when the arm stops
///   (and waits for the next start, where it joins the arm again or resumes on its own
///   0.3–1.8 s later), and the person's forearm, about 210 px long, reaches in from
///   the arm's side of the ball so that it crosses the arm's image region.
/// - The crowd (a robot in a hallway): 6–10 people (the number drawn from the seed) walk
///   independently behind the arm, along the wall's x at 30–120 px/s either way, each at a
///   scale s ∈ [0.7, 1.1] (its depth): a torso (an ellipse of 26 s × 58 s px semi-axes, a
///   shirt colour of its own), a head (radius 16 s px, skin-like) and two legs of 92 s px
///   swinging ±0.45 rad at the pace of the walk; the rows
///   of their feet lie between y = 470 and 600 (people at several depths cross the view and
///   the arm's workspace). Each stops now and then (on average every 8 s, for 0.5–3 s) and
///   leaves the wall at one side to come back at the other. They are drawn behind the arm,
///   and distractor_mask() holds what of them is visible.
/// Every grab() renders the scene at clock.now() and keeps the ground-truth body mask of that
/// frame (arm, glove, held stick; minus what the person occludes).
///
/// The camera (closer to a real one than whole-pixel crops of a clean wall):
/// - Sub-pixel views: the view origin is not rounded; the wall is sampled bilinearly and the
///   arm, person and ball are drawn at 1/8 px.
/// - Motion blur while the head turns: the frame is the mean of the scene over the exposure
///   (Params::exposure, centred on the frame's time), i.e. a box of length |v| · exposure px
///   along the image motion v = (−400 q̇_pan, 400 q̇_tilt) px/s of the head; the arm's own
///   motion is not blurred.
/// - Sensor noise drawn for every frame from a generator seeded by (seed, frame number):
///   Gaussian of σ = noise_sigma per channel (quantiles of 12-bit uniforms, |n| ≤ 3.5 σ),
///   added with saturation; and a global gain 1 + flicker_sigma · N(0, 1) per frame.
class ArmWorld {
 public:
  enum class Distractor { none, random, mirroring, hard, crowd };
  enum class Hand { bare, glove, stick };

  struct Params {
    std::uint64_t seed = 1;
    Distractor distractor = Distractor::none;
    Hand hand = Hand::bare;
    double noise_sigma = 2.0;       ///< camera noise, grey levels (per channel, Gaussian)
    double flicker_sigma = 0.015;   ///< relative illumination gain noise per frame
    double max_joint_speed = 1.5;   ///< rad/s
    double exposure = 1.0 / 120;    ///< s, the motion blur's exposure time (0: none), in [0, 0.1]
    void validate() const;
  };

  static constexpr int kHeadJoints = 2;
  static constexpr int kArmJoints = 3;
  static inline const cv::Size kViewSize{320, 240};
  static inline const cv::Size kWallSize{1040, 720};

  /// \param clock time source; must outlive the world. Joints start at the middle of their range.
  ArmWorld(robot::Clock& clock, const Params& params);
  ~ArmWorld();
  ArmWorld(const ArmWorld&) = delete;
  ArmWorld& operator=(const ArmWorld&) = delete;

  [[nodiscard]] robot::Camera& camera();
  [[nodiscard]] robot::JointGroup& head();
  [[nodiscard]] robot::JointGroup& arm();

  /// Ground truth of the last frame grab() returned: 255 where the pixel shows the robot's
  /// body (arm links, hand, glove, stick), CV_8UC1 320×240. Empty before the first grab.
  [[nodiscard]] const cv::Mat& body_mask() const { return body_mask_; }

  /// Ground truth of the last frame: 255 where the person or the ball is visible.
  [[nodiscard]] const cv::Mat& distractor_mask() const { return distractor_mask_; }

  /// Hand tip (end of the hand, or of the stick) in view pixels of the current head pose;
  /// may lie outside the view.
  [[nodiscard]] cv::Point2d hand_in_view();

  /// Centre of the distractor ball in view pixels of the current head pose (meaningful only
  /// with a distractor; may lie outside the view).
  [[nodiscard]] cv::Point2d ball_in_view();

  /// Radius of the distractor ball, px (16, or 16–64 with the hard distractor).
  [[nodiscard]] double ball_radius() const { return ball_radius_; }

  /// Renders the scene for the given postures at the current time without changing the
  /// world (used to show an "actual" image for a commanded posture). Also returns the mask.
  [[nodiscard]] cv::Mat render_at(const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q, cv::Mat* body = nullptr);

  /// Moves every joint and the ball forward to clock.now().
  void sync();

 private:
  struct Joints;
  class Camera;
  class JointGroup;
  friend class Camera;
  friend class JointGroup;

  cv::Mat render(const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q, cv::Mat& body, cv::Mat& other,
                 bool camera_effects);
  void step_ball(double dt);
  void step_hard_ball(double dt);
  bool move_ball(double dt);  // toward the target after any pause; true on arrival
  void pick_hard_move();
  void step_crowd(double dt);
  void draw_crowd(cv::Mat& image, cv::Mat& other, cv::Point2d shift, double gain) const;

  robot::Clock* clock_;
  Params params_;
  cv::Mat wall_;
  std::unique_ptr<Joints> head_joints_, arm_joints_;
  std::unique_ptr<Camera> camera_;
  std::unique_ptr<JointGroup> head_group_, arm_group_;
  double synced_ = 0.0;
  double last_stamp_ = -1.0;
  std::mt19937_64 rng_;
  cv::Point2d ball_;
  cv::Point2d ball_target_;
  double ball_speed_ = 0.0;
  double ball_pause_ = 0.0;
  // The hard distractor: its own generator (the other conditions' paths stay as they were),
  // the ball's colour and radius (px), the radius at the end of the move, the person's side,
  // and whether the person moves with the arm.
  std::mt19937_64 hard_rng_;
  cv::Scalar ball_colour_;
  double ball_radius_ = 0.0, ball_radius_target_ = 0.0;
  double reach_side_ = 1.0;
  bool arm_was_moving_ = false, with_arm_ = false;
  // The crowd: one walker per person, positions in wall px (the feet's midpoint).
  struct Walker {
    cv::Point2d feet;
    double speed = 0.0, direction = 1.0, scale = 1.0, pause = 0.0, phase = 0.0;
    cv::Scalar shirt, trousers, skin;
  };
  std::vector<Walker> crowd_;
  std::mt19937_64 crowd_rng_;
  std::vector<std::int16_t> noise_table_;  // σ Φ⁻¹((i + ½) / 2¹²), rounded, for i < 2¹²
  std::uint64_t frames_ = 0;               // frames grabbed
  cv::Mat frame_, body_mask_, distractor_mask_, blur_kernel_, noise_;
};

/// Absolute positions of the arm's joints in wall pixels: shoulder, elbow, wrist, hand tip.
struct ArmPoints {
  cv::Point2d shoulder, elbow, wrist, tip;
};
[[nodiscard]] ArmPoints arm_points(const Eigen::VectorXd& arm_q);

/// Top-left corner of the camera view in wall pixels for head posture (pan, tilt), rad:
/// (520 + 400 pan − 160, 360 − 400 tilt − 120), not rounded, kept inside the wall. A wall
/// point w is seen at view pixel w − view_origin(head_q) (pixel (i, j) is the wall at
/// (j, i) + origin, bilinear).
[[nodiscard]] cv::Point2d view_origin(const Eigen::VectorXd& head_q);

}  // namespace sensorimotor::testbed
