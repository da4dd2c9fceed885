#pragma once
/// \file
/// Minimal line plots and image mosaics for the examples' PNGs (OpenCV drawing only).

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace sensorimotor::testbed {

/// One curve of a LinePlot: points (x, y) in data units, drawn in `colour` (BGR).
struct Series {
  std::string label;
  std::vector<cv::Point2d> points;
  cv::Scalar colour{0, 0, 0};
  bool markers = false;  ///< draw a dot at each point instead of a polyline
};

/// A white-background line plot with axes, ticks, labels and a legend.
struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  /// Axis ranges; when lo == hi the range is taken from the data.
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;

  /// Renders the plot into a BGR image of `size`.
  [[nodiscard]] cv::Mat render(cv::Size size = {640, 400}) const;
};

/// Tiles images (any size, BGR or gray) into a grid of `columns`, each scaled to fit `tile`,
/// with a 2 px gap; an empty list gives a single gray tile.
[[nodiscard]] cv::Mat mosaic(const std::vector<cv::Mat>& images, int columns, cv::Size tile);

/// A distinct colour for curve i (a fixed palette).
[[nodiscard]] cv::Scalar palette(std::size_t i);

}  // namespace sensorimotor::testbed
