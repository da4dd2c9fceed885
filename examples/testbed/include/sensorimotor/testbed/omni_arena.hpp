#pragma once
/// \file
/// An omnidirectional camera on a differential robot in a textured room, rendered by ray
/// casting (the world of 003 §2 and §5).

#include <sensorimotor/egomotion/unified_camera.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sensorimotor::testbed {

/// A differential robot's pose on the floor: position (m, world frame) and heading θ (rad):
/// world_R_robot = rot(z, θ), so the robot's forward axis +Y points at (−sin θ, cos θ).
struct GroundPose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// A differential robot's velocity: forward speed v (m/s, along the robot's +Y) and turn rate
/// ω (rad/s about +Z, counter-clockwise seen from above).
struct GroundVelocity {
  double v = 0.0;
  double omega = 0.0;
};

/// The pose after moving at `velocity` for `t` seconds from `pose` (the exact arc).
[[nodiscard]] GroundPose advance(const GroundPose& pose, const GroundVelocity& velocity, double t);

/// A room of width × depth × height (m) with a floor, four walls and a ceiling, each with its
/// own non-repeating grey texture (the sum of Gaussian-filtered noise at 2, 6 and 20 cm),
/// seen by a unified omnidirectional camera mounted camera_height above
/// the floor with its axis vertical (the robot frame: X right, Y forward, Z up).
///
/// A frame is rendered by ray casting every pixel's back-projected rays (supersample² a
/// pixel, bilinear texture lookup) while the robot moves: the rays of a pixel take in turn
/// blur_samples instants spread over the exposure (motion blur, stratified in time), then noise of noise_sigma grey levels drawn from the frame's
/// own seed is added and the result quantised to CV_8UC1. Pixels outside the camera's ring
/// show the mirror's rim (black) and, inside it, the camera itself (constant grey).
class OmniArena {
 public:
  struct Params {
    egomotion::UnifiedCamera::Params camera{};  ///< default: 320 × 320, l = 0.8
    cv::Size image_size{320, 320};
    double width = 8.0, depth = 6.0, height = 2.6;  ///< room, m
    double camera_height = 0.6;                     ///< viewpoint above the floor, m
    double texel = 0.01;                            ///< texture resolution, m
    int supersample = 2;                            ///< rays per pixel along each axis
    int blur_samples = 2;                           ///< instants of the exposure (<= supersample²)
    double exposure = 0.1;                          ///< s
    double noise_sigma = 2.0;                       ///< grey levels, per frame
    std::uint64_t seed = 1;                         ///< textures
    /// The calibration's error: the images are rendered by a camera whose l, focal lengths
    /// and centre differ from camera (what camera() returns, the robot's calibration) by
    /// these amounts, as a real mirror differs from its fitted single-viewpoint model.
    double error_l = 0.005;            ///< added to l
    double error_focal = 0.003;        ///< relative, on f_x and f_y
    double error_centre_px = 0.3;      ///< added to c_x, and subtracted from c_y
    /// \throws InvalidArgument when a value is out of range.
    void validate() const;
  };

  /// Params of the 166 × 166 camera (the same mirror, half the focal length).
  [[nodiscard]] static Params small();

  OmniArena() : OmniArena(Params{}) {}
  explicit OmniArena(const Params& params);

  [[nodiscard]] const Params& params() const { return p_; }
  /// The robot's calibration of its camera (Params::camera).
  [[nodiscard]] const egomotion::UnifiedCamera& camera() const { return camera_; }
  /// The camera the images are rendered with (camera() plus the calibration's error).
  [[nodiscard]] const egomotion::UnifiedCamera& true_camera() const { return true_camera_; }

  /// Renders the frame whose exposure starts at `pose` while the robot moves at `velocity`,
  /// with noise from `frame_seed`, into `out` (CV_8UC1, reused when it has the right size).
  /// The frame's time is the middle of its exposure.
  void render(const GroundPose& pose, const GroundVelocity& velocity, std::uint64_t frame_seed, cv::Mat& out) const;
  [[nodiscard]] cv::Mat render(const GroundPose& pose, const GroundVelocity& velocity, std::uint64_t frame_seed) const {
    cv::Mat out;
    render(pose, velocity, frame_seed, out);
    return out;
  }

  /// The distance (m) from the viewpoint at `pose` to the surface seen along the camera-frame
  /// ray `ray` (unit), e.g. for a ground-truth motion field.
  [[nodiscard]] double depth_along(const GroundPose& pose, const Eigen::Vector3d& ray) const;

  /// True when the robot at `pose` is at least `margin` m from every wall.
  [[nodiscard]] bool inside(const GroundPose& pose, double margin) const;

 private:
  float shade(const GroundPose& pose, const float* ray) const;

  Params p_;
  egomotion::UnifiedCamera camera_, true_camera_;
  cv::Mat floor_, ceiling_, walls_[4];  // CV_32F; walls: x = 0, x = width, y = 0, y = depth
  cv::Mat background_;                  // CV_32F: the rim and the camera's reflection
  std::vector<float> rays_;             // camera-frame rays, supersample² per ring pixel
  std::vector<int> pixels_;             // ring pixel index (row-major) per group of rays
  std::vector<unsigned char> covered_;  // rays of each pixel's group that lie in the ring
};

/// One movement of the egomotion experiment (003 §5, Table 1): start pose, constant velocity
/// for one frame interval dt (s).
struct OmniMovement {
  enum class Kind { translation, rotation, combined };
  Kind kind = Kind::translation;
  GroundPose start;
  GroundVelocity velocity;
  double dt = 1.0;
};

/// `count` movements from `seed`, cycling translation, rotation, combined: |v| in
/// [0.05, 0.15] m/s forward or backward, |ω| in [2, 6] °/s either way, dt = 1 s, start poses
/// at least 1.2 m from the walls with any heading.
[[nodiscard]] std::vector<OmniMovement> omni_movements(const OmniArena& arena, std::size_t count, std::uint64_t seed);

}  // namespace sensorimotor::testbed
