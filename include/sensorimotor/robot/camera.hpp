#pragma once
/// \file
/// Image source of a robot.

#include <opencv2/core.hpp>

#include <optional>

namespace sensorimotor::robot {

/// One image with the time it was exposed.
struct Frame {
  cv::Mat image;       ///< CV_8UC3, BGR (OpenCV's channel order), pixels
  double stamp = 0.0;  ///< exposure time on the robot's Clock, s
};

/// A camera: each grab() returns the next frame.
///
/// Image frame: origin at the top-left pixel, x to the right, y down, in pixels.
/// Implementations over YARP, ROS 2 or a vendor SDK convert their image to BGR CV_8UC3.
class Camera {
 public:
  virtual ~Camera() = default;

  /// Next frame; std::nullopt when the stream has ended (a finished recording, a closed
  /// device). Stamps of successive frames are strictly increasing.
  [[nodiscard]] virtual std::optional<Frame> grab() = 0;

  /// Image size every frame has, pixels.
  [[nodiscard]] virtual cv::Size size() const = 0;
};

}  // namespace sensorimotor::robot
