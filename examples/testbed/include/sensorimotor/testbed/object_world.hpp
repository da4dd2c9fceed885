#pragma once
/// \file
/// The snapshot-acquisition world of 001 §III–IV: the 7-DOF arm of Arm7 holds one of six
/// textured objects in its skin-coloured hand before a static textured background, seen by a
/// fixed camera with per-frame noise, a slow lighting drift and a synthetic disparity image.

#include <sensorimotor/robot/arm_kinematics.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>

namespace sensorimotor::testbed {

/// The objects the hand can hold (distinct colours and textures; the can's and the box's
/// colours also occur in the background).
enum class HeldObject {
  cup,     ///< red cylinder with white dots and a blue handle
  box,     ///< cuboid with a different colour on each face and dark stripes
  ball,    ///< sphere of six blue, white and red longitudinal segments
  bottle,  ///< green cylinder with a white label band, a neck and a red cap
  can,     ///< grey metallic cylinder with a red band and dark text lines
  toy,     ///< purple body and head (two spheres) with orange spots
};
inline constexpr int kHeldObjectCount = 6;
/// "cup", "box", …
[[nodiscard]] const char* object_name(HeldObject object);

/// One rendered view and its ground truth (all of the camera's size).
struct ObjectView {
  cv::Mat image;        ///< CV_8UC3 BGR, with blur, noise and lighting
  cv::Mat disparity;    ///< CV_32F, px (f · baseline / depth + noise), NaN in holes
  cv::Mat object_mask;  ///< CV_8UC1, 255 where the held object is visible
  cv::Mat hand_mask;    ///< CV_8UC1, 255 where the hand (palm, fingers) is visible
  cv::Mat arm_mask;     ///< CV_8UC1, 255 where the forearm or upper arm is visible
};

/// A synthetic robot for snapshot acquisition (001 §III–IV): Arm7's kinematics and joint
/// limits; the held object's centre is Arm7's tool point (its frame the hand's orientation,
/// so robot::ArmKinematics of the world is Arm7 itself); Arm7's camera pose with the image
/// size of Params (focal length 500 px × width / 640, principal point at the image centre).
///
/// Rendering is a small ray caster: the object, the hand (palm and four fingers and a thumb as
/// capsules, skin-coloured) and the sleeved forearm and upper arm are primitives (spheres,
/// capsules, capped cylinders, boxes) in their link frames, shaded Lambertian under a light
/// fixed in the base frame, over a static background (testbed::textured_background plus
/// coloured patches) on a slanted plane 0.9–1.4 m away. Each frame: optics blur (σ 0.6 px),
/// a global lighting gain 1 + a sin(2π t / T), Gaussian noise drawn for that frame from a
/// generator seeded by (seed, frame number). Disparity: f · 0.09 m / depth plus Gaussian noise,
/// with holes (NaN): fixed textureless patches of the background, occlusion bands at depth
/// edges and a few random blobs per frame.
///
/// Joints are velocity controlled (speeds clamped to max_joint_speed), integrated on the
/// clock and stopped at the limits. camera().grab_into() renders the scene at clock.now();
/// the ground truth of that frame is then available. While the robot is hidden
/// (set_robot_visible(false), for learning the background) only the background is drawn.
class ObjectWorld {
 public:
  struct Params {
    std::uint64_t seed = 1;
    HeldObject object = HeldObject::cup;
    cv::Size size{320, 240};          ///< image size, px (both sides >= 32)
    double noise_sigma = 2.0;         ///< camera noise, grey levels per channel
    double drift_amplitude = 0.04;    ///< a of the lighting gain, in [0, 0.5)
    double drift_period = 40.0;       ///< T of the lighting gain, s (> 0)
    double disparity_noise = 0.3;     ///< σ of the disparity noise, px
    double max_joint_speed = 1.5;     ///< rad/s
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
  };

  /// \param clock time source; must outlive the world. Joints start at Arm7::home().
  ObjectWorld(robot::Clock& clock, const Params& params);
  ~ObjectWorld();
  ObjectWorld(const ObjectWorld&) = delete;
  ObjectWorld& operator=(const ObjectWorld&) = delete;

  [[nodiscard]] robot::Camera& camera();
  [[nodiscard]] robot::JointGroup& arm();
  /// The kinematics of the held object (Arm7: tool = the object's centre).
  [[nodiscard]] const Arm7& kinematics() const { return arm7_; }
  /// The camera model: A = pinhole().calibration() maps base-frame points to pixels.
  [[nodiscard]] const PinholeCamera& pinhole() const { return camera_model_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// Shows or hides the robot (arm, hand, object) from the next frame on.
  void set_robot_visible(bool visible) { robot_visible_ = visible; }

  /// The last frame grab_into() returned and its ground truth (empty before the first grab).
  [[nodiscard]] const ObjectView& last_view() const { return view_; }

  /// Renders the scene for joint positions q at time t with the noise of frame number
  /// `frame_key`, without changing the world (test views at postures the loop never visited).
  /// \throws InvalidArgument when q has not 7 finite elements or t is not finite.
  void render(const Eigen::VectorXd& q, double t, std::uint64_t frame_key, bool robot_visible, ObjectView& out) const;

  /// What a robot knows of its arm in the image from proprioception: the forearm and upper
  /// arm (elbow–wrist and shoulder–elbow segments of the kinematics) projected and drawn with
  /// their radius plus `margin_px`, into `mask` (CV_8UC1 of the image size, 255 = excluded).
  /// The hand is not included (the segmenter models it).
  void arm_exclusion(const Eigen::VectorXd& q, double margin_px, cv::Mat& mask) const;

  /// arm_exclusion() that also uses the frame's stereo: an excluded pixel whose measured
  /// disparity (CV_32F of the image size, NaN or <= 0 = none) puts the surface more than
  /// `in_front_m` m nearer than the arm's front surface along that pixel's ray is given back
  /// (the held object or the hand in front of the arm). The arm's depth along a ray is that
  /// of the forearm's or upper arm's capsule (or of its axis, in the margin).
  /// \throws InvalidArgument when the disparity is not CV_32FC1 of the image size or
  ///         in_front_m is negative or not finite.
  void arm_exclusion(const Eigen::VectorXd& q, double margin_px, const cv::Mat& disparity, double in_front_m, cv::Mat& mask) const;

  /// Moves the joints forward to clock.now().
  void sync();

 private:
  class Camera;
  class Joints;
  friend class Camera;
  friend class Joints;

  robot::Clock* clock_;
  Params params_;
  Arm7 arm7_;
  PinholeCamera camera_model_;
  cv::Mat background_, background_depth_, static_holes_;
  std::unique_ptr<SimulatedJoints> joints_;
  std::unique_ptr<Camera> camera_;
  std::unique_ptr<Joints> arm_group_;
  double synced_ = 0.0;
  std::uint64_t frames_ = 0;
  bool robot_visible_ = true;
  ObjectView view_;
};

/// A posture that holds the object `distance` m in front of the camera at the image centre
/// (ViewController with the distance law, 6 s of 10 ms steps from the home posture), then
/// turns it for `rotate_s` s at (s_u, s_v) rad/s (servo method 3): a view the observe loop
/// would reach. Deterministic; the world is not changed.
[[nodiscard]] Eigen::VectorXd placed_posture(const ObjectWorld& world, double distance, double s_u = 0.0, double s_v = 0.0,
                                             double rotate_s = 0.0);

/// The hand's colour mixture (eq. 14; 5 components, variance floor 9 grey levels²) fitted on
/// the hand pixels of three views at other postures and noise draws than any loop frame,
/// each smoothed with `smoothing_sigma` px as the segmenter smooths its frames: the hand's
/// shading changes with the posture, which one view does not cover. With object_margin_px > 0
/// the hand pixels within that distance of the object (Chebyshev, px) are left out: after
/// the smoothing they blend skin with the object's colours, and a component fitted to them
/// takes the object's own edge for the hand.
[[nodiscard]] ColorGmm fit_hand_model(const ObjectWorld& world, double smoothing_sigma, int object_margin_px = 0);

}  // namespace sensorimotor::testbed
