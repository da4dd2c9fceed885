#pragma once
/// \file
/// A static textured background with uniformly coloured shapes moving on known paths, and
/// their ground truth (masks, centres, velocities), for the vision tests and examples.

#include <sensorimotor/robot/camera.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sensorimotor::testbed {

/// One shape of a MovingShapes scene.
///
/// Its reference point moves as p(t) = p0 + v t + A ⊙ sin(2π f t + φ) (px, s). Pixel (x, y)
/// (centre at integer coordinates, x right, y down) belongs to the shape when
/// - disk: |(x, y) − p| < radius;
/// - box: p.x − width/2 ≤ x < p.x + width/2 and p.y − height/2 ≤ y < p.y + height/2;
/// - arm: a link pivoting at p, direction α(t) = α0 + α_A sin(2π f t + φ) (rad, measured from
///   +x toward +y): 0 ≤ s < length and |n| < width/2 for the coordinates (s, n) of the pixel
///   along and across the link; plus a hand, a disk of radius hand_radius and colour
///   hand_bgr at the tip p + length (cos α, sin α).
struct Shape {
  enum class Kind { disk, box, arm };
  Kind kind = Kind::disk;
  cv::Scalar bgr{0, 0, 255};
  double radius = 10.0;        ///< disk
  double width = 20.0;         ///< box width, arm link width, px
  double height = 20.0;        ///< box height
  double length = 100.0;       ///< arm link length, px
  double hand_radius = 12.0;   ///< arm hand radius, px
  cv::Scalar hand_bgr{120, 160, 220};
  cv::Point2d p0;              ///< px
  cv::Point2d v;               ///< px/s
  cv::Point2d amplitude;       ///< A, px
  double frequency = 0.0;      ///< f, Hz (position sine; for an arm, also the angle sine)
  double phase = 0.0;          ///< φ, rad
  double angle0 = 0.0;         ///< α0, rad (arm)
  double angle_amplitude = 0.0;  ///< α_A, rad (arm)

  /// A disk of `radius` px at p0 moving at constant velocity v, px/s.
  static Shape disk(cv::Point2d p0, double radius, cv::Scalar bgr, cv::Point2d v = {}) {
    Shape s;
    s.kind = Kind::disk;
    s.p0 = p0;
    s.v = v;
    s.radius = radius;
    s.bgr = bgr;
    return s;
  }

  /// A width × height px box centred at p0 moving at constant velocity v, px/s.
  static Shape box(cv::Point2d p0, double width, double height, cv::Scalar bgr, cv::Point2d v = {}) {
    Shape s;
    s.kind = Kind::box;
    s.p0 = p0;
    s.v = v;
    s.width = width;
    s.height = height;
    s.bgr = bgr;
    return s;
  }
};

/// Shapes drawn in order (later in front) over textured_background(size, seed, grain).
/// Rendering has no anti-aliasing, noise or lighting change, so the difference of two
/// frames is exactly the shapes' motion; the same parameters give the same images.
class MovingShapes {
 public:
  /// \throws InvalidArgument on an empty size, a negative grain, or a shape with a
  /// non-positive size or a non-finite parameter.
  MovingShapes(cv::Size size, std::uint64_t seed, std::vector<Shape> shapes, double grain = 6.0);

  /// The default scene, scaled to `size` (designed at 320×240): an arm-like grey link with a
  /// skin-coloured hand swinging from the lower left (α between −100° and −20°, 0.5 Hz) and a
  /// green ball, the distractor, on a Lissajous path on the right.
  [[nodiscard]] static MovingShapes arm_and_ball(cv::Size size = {320, 240}, std::uint64_t seed = 1);

  [[nodiscard]] cv::Size size() const { return background_.size(); }
  [[nodiscard]] const cv::Mat& background() const { return background_; }
  [[nodiscard]] const std::vector<Shape>& shapes() const { return shapes_; }

  /// The frame at time t (s), BGR CV_8UC3. `out` is reallocated only when needed.
  void render(double t, cv::Mat& out) const;
  [[nodiscard]] cv::Mat render(double t) const;

  /// 255 where shape i covers a pixel at time t (ignoring occlusion), CV_8UC1.
  [[nodiscard]] cv::Mat mask(std::size_t i, double t) const;

  /// 255 where shape i is visible at time t (not covered by a later shape), CV_8UC1.
  [[nodiscard]] cv::Mat visible_mask(std::size_t i, double t) const;

  /// The reference point p(t) of shape i, px (an arm's pivot).
  [[nodiscard]] cv::Point2d position(std::size_t i, double t) const;

  /// dp/dt, px/s.
  [[nodiscard]] cv::Point2d velocity(std::size_t i, double t) const;

  /// Link direction α(t) of an arm, rad (0 for other shapes).
  [[nodiscard]] double angle(std::size_t i, double t) const;

  /// dα/dt, rad/s.
  [[nodiscard]] double angular_velocity(std::size_t i, double t) const;

  /// Centre of shape i: p(t) for a disk or box, the hand centre (link tip) for an arm, px.
  [[nodiscard]] cv::Point2d centre(std::size_t i, double t) const;

  /// d centre / dt, px/s.
  [[nodiscard]] cv::Point2d centre_velocity(std::size_t i, double t) const;

  /// `count` frames at t0, t0 + 1/fps, ... for a RecordedCamera.
  /// \throws InvalidArgument when fps ≤ 0 or count < 1.
  [[nodiscard]] std::vector<robot::Frame> record(double t0, double fps, int count) const;

 private:
  void check_index(std::size_t i, const char* function) const;
  // Paints shape i at time t into `image` (any type: value `value`), within the image.
  void paint(std::size_t i, double t, cv::Mat& image, const cv::Scalar& value, const cv::Scalar& hand_value) const;

  cv::Mat background_;
  std::vector<Shape> shapes_;
};

}  // namespace sensorimotor::testbed
