#pragma once
/// \file
/// Input validation shared by every module. Each check throws sensorimotor::InvalidArgument
/// with the message `<function>: <argument> <what was expected>, got <what came>`.

#include <sensorimotor/core/error.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

namespace sensorimotor {
namespace check {

/// Throws InvalidArgument with the library's message format.
[[noreturn]] inline void fail(std::string_view function, std::string_view argument,
                              std::string_view expected, std::string_view got) {
  std::string message;
  message.reserve(function.size() + argument.size() + expected.size() + got.size() + 8);
  message.append(function).append(": ").append(argument).append(" ").append(expected);
  message.append(", got ").append(got);
  throw InvalidArgument(message);
}

/// Shortest round-trip text of a number (used in messages).
inline std::string to_text(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

/// "640x480" for a cv::Size.
inline std::string to_text(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

/// The image must hold pixels.
inline void image_not_empty(const cv::Mat& image, std::string_view function,
                            std::string_view argument) {
  if (image.empty()) fail(function, argument, "must be a non-empty image", "an empty image");
}

/// The image must be non-empty and of OpenCV type `type` (e.g. CV_8UC3).
inline void image_type(const cv::Mat& image, int type, std::string_view function,
                       std::string_view argument) {
  image_not_empty(image, function, argument);
  if (image.type() != type) {
    fail(function, argument, "must have type " + cv::typeToString(type),
         cv::typeToString(image.type()));
  }
}

/// The image must be non-empty and of size `size` (width x height).
inline void image_size(const cv::Mat& image, cv::Size size, std::string_view function,
                       std::string_view argument) {
  image_not_empty(image, function, argument);
  if (image.size() != size) fail(function, argument, "must have size " + to_text(size), to_text(image.size()));
}

/// The image must be non-empty, of type `type` and of size `size`.
inline void image_type_size(const cv::Mat& image, int type, cv::Size size,
                            std::string_view function, std::string_view argument) {
  image_type(image, type, function, argument);
  image_size(image, size, function, argument);
}

/// The vector (or matrix) must have exactly `n` coefficients.
template <typename Derived>
void vector_size(const Eigen::DenseBase<Derived>& v, Eigen::Index n, std::string_view function,
                 std::string_view argument) {
  if (v.size() != n) {
    fail(function, argument, "must have " + std::to_string(n) + " elements",
         std::to_string(v.size()) + " elements");
  }
}

/// The matrix must be rows x cols.
template <typename Derived>
void matrix_size(const Eigen::DenseBase<Derived>& m, Eigen::Index rows, Eigen::Index cols,
                 std::string_view function, std::string_view argument) {
  if (m.rows() != rows || m.cols() != cols) {
    fail(function, argument, "must be " + std::to_string(rows) + "x" + std::to_string(cols),
         std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
}

/// The number must be finite (not NaN, not +-Inf).
inline void finite(double value, std::string_view function, std::string_view argument) {
  if (!std::isfinite(value)) fail(function, argument, "must be finite", to_text(value));
}

/// Every coefficient must be finite.
template <typename Derived>
void finite(const Eigen::DenseBase<Derived>& v, std::string_view function,
            std::string_view argument) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = static_cast<double>(v.derived().coeff(i));
    if (!std::isfinite(x)) {
      fail(function, argument, "must be finite", to_text(x) + " at index " + std::to_string(i));
    }
  }
}

/// value > 0 (and finite).
inline void positive(double value, std::string_view function, std::string_view argument) {
  if (!(value > 0.0) || !std::isfinite(value)) fail(function, argument, "must be > 0 and finite", to_text(value));
}

/// value >= 0 (and finite).
inline void non_negative(double value, std::string_view function, std::string_view argument) {
  if (!(value >= 0.0) || !std::isfinite(value)) fail(function, argument, "must be >= 0 and finite", to_text(value));
}

/// lo <= value <= hi.
inline void in_range(double value, double lo, double hi, std::string_view function,
                     std::string_view argument) {
  if (!(value >= lo && value <= hi)) {
    fail(function, argument, "must be in [" + to_text(lo) + ", " + to_text(hi) + "]", to_text(value));
  }
}

/// A count must be at least `minimum`.
inline void at_least(long long value, long long minimum, std::string_view function,
                     std::string_view argument) {
  if (value < minimum) {
    fail(function, argument, "must be >= " + std::to_string(minimum), std::to_string(value));
  }
}

/// The point must lie inside the image: 0 <= x < width, 0 <= y < height.
inline void point_inside(cv::Point2d p, cv::Size size, std::string_view function,
                         std::string_view argument) {
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x < size.width && p.y < size.height)) {
    fail(function, argument, "must lie inside the " + to_text(size) + " image",
         "(" + to_text(p.x) + ", " + to_text(p.y) + ")");
  }
}

}  // namespace check
}  // namespace sensorimotor
