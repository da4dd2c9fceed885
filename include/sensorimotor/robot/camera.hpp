#pragma once
/// \file
/// Image source of a robot.

#include <sensorimotor/core/deep_mat.hpp>

#include <opencv2/core.hpp>

#include <optional>

namespace sensorimotor::robot {

/// One image with the time it was exposed. A copy of a Frame owns its pixels (DeepMat).
struct Frame {
  DeepMat image;       ///< CV_8UC3, BGR (OpenCV's channel order), pixels
  double stamp = 0.0;  ///< exposure time on the robot's Clock, s
};

/// A camera: each grab_into() writes the next frame into caller-owned storage.
///
/// Image frame: origin at the top-left pixel, x to the right, y down, in pixels.
/// Implementations over YARP, ROS 2 or a vendor SDK convert their image to BGR CV_8UC3 and
/// write its pixels into frame.image (frame.image.create(size, CV_8UC3), then fill it, or
/// copyTo it), so that a loop grabbing into the same Frame allocates nothing once the size is
/// set, and never leave frame.image sharing a buffer they will write again later.
class Camera {
 public:
  virtual ~Camera() = default;

  /// Writes the next frame into `frame`, reusing its image buffer; returns false, leaving
  /// `frame` unchanged, when the stream has ended (a finished recording, a closed device).
  /// Stamps of successive frames are strictly increasing.
  virtual bool grab_into(Frame& frame) = 0;

  /// The next frame in a new buffer (allocates); std::nullopt when the stream has ended.
  [[nodiscard]] std::optional<Frame> grab() {
    Frame frame;
    if (!grab_into(frame)) return std::nullopt;
    return frame;
  }

  /// Image size every frame has, pixels.
  [[nodiscard]] virtual cv::Size size() const = 0;
};

}  // namespace sensorimotor::robot
