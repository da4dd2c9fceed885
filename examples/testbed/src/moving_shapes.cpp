#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/moving_shapes.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace sensorimotor::testbed {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Writes `value` into every pixel of `image` (CV_8UC1 or CV_8UC3) whose centre satisfies
// `inside`, scanning the bounding box [x0, x1] × [y0, y1] clipped to the image.
template <typename Inside>
void fill(cv::Mat& image, double x0, double y0, double x1, double y1, const cv::Scalar& value, Inside inside) {
  const int xa = std::max(0, static_cast<int>(std::floor(x0)));
  const int ya = std::max(0, static_cast<int>(std::floor(y0)));
  const int xb = std::min(image.cols - 1, static_cast<int>(std::ceil(x1)));
  const int yb = std::min(image.rows - 1, static_cast<int>(std::ceil(y1)));
  const int channels = image.channels();
  uchar v[3];
  for (int c = 0; c < channels; ++c) v[c] = cv::saturate_cast<uchar>(value[c]);
  for (int y = ya; y <= yb; ++y) {
    uchar* row = image.ptr<uchar>(y);
    for (int x = xa; x <= xb; ++x) {
      if (!inside(static_cast<double>(x), static_cast<double>(y))) continue;
      for (int c = 0; c < channels; ++c) row[channels * x + c] = v[c];
    }
  }
}

void check_shape(const Shape& s, std::size_t i) {
  const std::string fn = "MovingShapes";
  const std::string name = "shapes[" + std::to_string(i) + "].";
  for (const auto& [field, value] :
       {std::pair<const char*, double>{"p0.x", s.p0.x}, {"p0.y", s.p0.y}, {"v.x", s.v.x}, {"v.y", s.v.y},
        {"amplitude.x", s.amplitude.x}, {"amplitude.y", s.amplitude.y}, {"frequency", s.frequency},
        {"phase", s.phase}, {"angle0", s.angle0}, {"angle_amplitude", s.angle_amplitude}}) {
    check::finite(value, fn, name + field);
  }
  switch (s.kind) {
    case Shape::Kind::disk:
      check::positive(s.radius, fn, name + "radius");
      break;
    case Shape::Kind::box:
      check::positive(s.width, fn, name + "width");
      check::positive(s.height, fn, name + "height");
      break;
    case Shape::Kind::arm:
      check::positive(s.width, fn, name + "width");
      check::positive(s.length, fn, name + "length");
      check::non_negative(s.hand_radius, fn, name + "hand_radius");
      break;
  }
}

}  // namespace

MovingShapes::MovingShapes(cv::Size size, std::uint64_t seed, std::vector<Shape> shapes, double grain)
    : shapes_(std::move(shapes)) {
  if (size.width <= 0 || size.height <= 0) check::fail("MovingShapes", "size", "must be non-empty", check::to_text(size));
  check::non_negative(grain, "MovingShapes", "grain");
  for (std::size_t i = 0; i < shapes_.size(); ++i) check_shape(shapes_[i], i);
  background_ = textured_background(size, seed, grain);
}

MovingShapes MovingShapes::arm_and_ball(cv::Size size, std::uint64_t seed) {
  if (size.width <= 0 || size.height <= 0) {
    check::fail("MovingShapes::arm_and_ball", "size", "must be non-empty", check::to_text(size));
  }
  const double k = size.width / 320.0;
  const double ky = size.height / 240.0;
  Shape arm;
  arm.kind = Shape::Kind::arm;
  arm.bgr = cv::Scalar(200, 200, 195);  // light grey cover
  arm.hand_bgr = cv::Scalar(120, 160, 220);
  arm.p0 = cv::Point2d(40.0 * k, 230.0 * ky);
  arm.length = 130.0 * k;
  arm.width = 22.0 * k;
  arm.hand_radius = 14.0 * k;
  arm.angle0 = -1.0472;          // −60°
  arm.angle_amplitude = 0.6981;  // ±40°
  arm.frequency = 0.5;
  Shape ball;
  ball.kind = Shape::Kind::disk;
  ball.bgr = cv::Scalar(60, 200, 70);  // green
  ball.radius = 13.0 * k;
  ball.p0 = cv::Point2d(250.0 * k, 110.0 * ky);
  ball.amplitude = cv::Point2d(35.0 * k, 55.0 * ky);
  ball.frequency = 0.37;
  ball.phase = 0.9;
  return MovingShapes(size, seed, {arm, ball});
}

void MovingShapes::check_index(std::size_t i, const char* function) const {
  if (i >= shapes_.size()) {
    check::fail(function, "i", "must be < " + std::to_string(shapes_.size()), std::to_string(i));
  }
}

cv::Point2d MovingShapes::position(std::size_t i, double t) const {
  check_index(i, "MovingShapes::position");
  const Shape& s = shapes_[i];
  const double w = std::sin(kTwoPi * s.frequency * t + s.phase);
  return s.p0 + s.v * t + cv::Point2d(s.amplitude.x * w, s.amplitude.y * w);
}

cv::Point2d MovingShapes::velocity(std::size_t i, double t) const {
  check_index(i, "MovingShapes::velocity");
  const Shape& s = shapes_[i];
  const double w = kTwoPi * s.frequency * std::cos(kTwoPi * s.frequency * t + s.phase);
  return s.v + cv::Point2d(s.amplitude.x * w, s.amplitude.y * w);
}

double MovingShapes::angle(std::size_t i, double t) const {
  check_index(i, "MovingShapes::angle");
  const Shape& s = shapes_[i];
  if (s.kind != Shape::Kind::arm) return 0.0;
  return s.angle0 + s.angle_amplitude * std::sin(kTwoPi * s.frequency * t + s.phase);
}

double MovingShapes::angular_velocity(std::size_t i, double t) const {
  check_index(i, "MovingShapes::angular_velocity");
  const Shape& s = shapes_[i];
  if (s.kind != Shape::Kind::arm) return 0.0;
  return s.angle_amplitude * kTwoPi * s.frequency * std::cos(kTwoPi * s.frequency * t + s.phase);
}

cv::Point2d MovingShapes::centre(std::size_t i, double t) const {
  check_index(i, "MovingShapes::centre");
  const Shape& s = shapes_[i];
  const cv::Point2d p = position(i, t);
  if (s.kind != Shape::Kind::arm) return p;
  const double a = angle(i, t);
  return p + s.length * cv::Point2d(std::cos(a), std::sin(a));
}

cv::Point2d MovingShapes::centre_velocity(std::size_t i, double t) const {
  check_index(i, "MovingShapes::centre_velocity");
  const Shape& s = shapes_[i];
  const cv::Point2d v = velocity(i, t);
  if (s.kind != Shape::Kind::arm) return v;
  const double a = angle(i, t);
  return v + s.length * angular_velocity(i, t) * cv::Point2d(-std::sin(a), std::cos(a));
}

void MovingShapes::paint(std::size_t i, double t, cv::Mat& image, const cv::Scalar& value,
                         const cv::Scalar& hand_value) const {
  const Shape& s = shapes_[i];
  const cv::Point2d p = position(i, t);
  switch (s.kind) {
    case Shape::Kind::disk: {
      const double r2 = s.radius * s.radius;
      fill(image, p.x - s.radius, p.y - s.radius, p.x + s.radius, p.y + s.radius, value,
           [&](double x, double y) { return (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) < r2; });
      break;
    }
    case Shape::Kind::box: {
      const double hx = 0.5 * s.width, hy = 0.5 * s.height;
      fill(image, p.x - hx, p.y - hy, p.x + hx, p.y + hy, value, [&](double x, double y) {
        return x >= p.x - hx && x < p.x + hx && y >= p.y - hy && y < p.y + hy;
      });
      break;
    }
    case Shape::Kind::arm: {
      const double a = angle(i, t);
      const cv::Point2d u(std::cos(a), std::sin(a));
      const cv::Point2d tip = p + s.length * u;
      const double hw = 0.5 * s.width;
      fill(image, std::min(p.x, tip.x) - hw, std::min(p.y, tip.y) - hw, std::max(p.x, tip.x) + hw,
           std::max(p.y, tip.y) + hw, value, [&](double x, double y) {
             const double along = (x - p.x) * u.x + (y - p.y) * u.y;
             const double across = -(x - p.x) * u.y + (y - p.y) * u.x;
             return along >= 0.0 && along < s.length && std::abs(across) < hw;
           });
      if (s.hand_radius > 0.0) {
        const double r2 = s.hand_radius * s.hand_radius;
        fill(image, tip.x - s.hand_radius, tip.y - s.hand_radius, tip.x + s.hand_radius, tip.y + s.hand_radius,
             hand_value, [&](double x, double y) { return (x - tip.x) * (x - tip.x) + (y - tip.y) * (y - tip.y) < r2; });
      }
      break;
    }
  }
}

void MovingShapes::render(double t, cv::Mat& out) const {
  check::finite(t, "MovingShapes::render", "t");
  background_.copyTo(out);
  for (std::size_t i = 0; i < shapes_.size(); ++i) paint(i, t, out, shapes_[i].bgr, shapes_[i].hand_bgr);
}

cv::Mat MovingShapes::render(double t) const {
  cv::Mat out;
  render(t, out);
  return out;
}

cv::Mat MovingShapes::mask(std::size_t i, double t) const {
  check_index(i, "MovingShapes::mask");
  check::finite(t, "MovingShapes::mask", "t");
  cv::Mat m(background_.size(), CV_8UC1, cv::Scalar(0));
  paint(i, t, m, cv::Scalar(255), cv::Scalar(255));
  return m;
}

cv::Mat MovingShapes::visible_mask(std::size_t i, double t) const {
  cv::Mat m = mask(i, t);
  cv::Mat cover(background_.size(), CV_8UC1, cv::Scalar(0));
  for (std::size_t j = i + 1; j < shapes_.size(); ++j) paint(j, t, cover, cv::Scalar(255), cv::Scalar(255));
  m.setTo(0, cover);
  return m;
}

std::vector<robot::Frame> MovingShapes::record(double t0, double fps, int count) const {
  check::finite(t0, "MovingShapes::record", "t0");
  check::positive(fps, "MovingShapes::record", "fps");
  check::at_least(count, 1, "MovingShapes::record", "count");
  std::vector<robot::Frame> frames;
  frames.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double t = t0 + k / fps;
    frames.push_back({render(t), t});
  }
  return frames;
}

}  // namespace sensorimotor::testbed
