#include <sensorimotor/testbed/plot.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sensorimotor::testbed {
namespace {

// A "nice" tick step covering `range` with about `count` ticks.
double tick_step(double range, int count) {
  const double raw = range / std::max(1, count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * magnitude) return m * magnitude;
  }
  return 10.0 * magnitude;
}

std::string tick_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

cv::Scalar palette(std::size_t i) {
  static const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
  return colours[i % (sizeof colours / sizeof colours[0])];
}

cv::Mat LinePlot::render(cv::Size size) const {
  cv::Mat image(size, CV_8UC3, cv::Scalar::all(255));
  double xl = x_lo, xh = x_hi, yl = y_lo, yh = y_hi;
  if (xl == xh || yl == yh) {
    double dxl = 1e300, dxh = -1e300, dyl = 1e300, dyh = -1e300;
    for (const Series& s : series) {
      for (const cv::Point2d& p : s.points) {
        dxl = std::min(dxl, p.x), dxh = std::max(dxh, p.x), dyl = std::min(dyl, p.y), dyh = std::max(dyh, p.y);
      }
    }
    if (dxl > dxh) dxl = 0.0, dxh = 1.0, dyl = 0.0, dyh = 1.0;
    if (xl == xh) xl = dxl, xh = dxh > dxl ? dxh : dxl + 1.0;
    if (yl == yh) yl = dyl, yh = dyh > dyl ? dyh : dyl + 1.0;
  }
  const int left = 64, right = 16, top = 32, bottom = 48;
  const cv::Rect area(left, top, size.width - left - right, size.height - top - bottom);
  auto to_px = [&](cv::Point2d p) {
    return cv::Point(area.x + static_cast<int>(std::lround((p.x - xl) / (xh - xl) * area.width)),
                     area.y + area.height - static_cast<int>(std::lround((p.y - yl) / (yh - yl) * area.height)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
  // Grid and ticks.
  const double xs = tick_step(xh - xl, 8), ys = tick_step(yh - yl, 6);
  for (double x = std::ceil(xl / xs) * xs; x <= xh + 1e-9 * xs; x += xs) {
    const cv::Point p = to_px({x, yl});
    cv::line(image, {p.x, area.y}, {p.x, area.y + area.height}, grid, 1);
    cv::putText(image, tick_text(x), {p.x - 10, area.y + area.height + 16}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(yl / ys) * ys; y <= yh + 1e-9 * ys; y += ys) {
    const cv::Point p = to_px({xl, y});
    cv::line(image, {area.x, p.y}, {area.x + area.width, p.y}, grid, 1);
    cv::putText(image, tick_text(y), {4, p.y + 4}, font, 0.4, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(image, area, ink, 1);
  // Curves, clipped to the plot area.
  cv::Mat clip = image(area);
  const cv::Point shift(-area.x, -area.y);
  for (const Series& s : series) {
    if (s.markers) {
      for (const cv::Point2d& p : s.points) cv::circle(clip, to_px(p) + shift, 2, s.colour, cv::FILLED, cv::LINE_AA);
    } else {
      for (std::size_t i = 1; i < s.points.size(); ++i) {
        cv::line(clip, to_px(s.points[i - 1]) + shift, to_px(s.points[i]) + shift, s.colour, 2, cv::LINE_AA);
      }
    }
  }
  // Labels and legend.
  cv::putText(image, title, {left, 20}, font, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(image, x_label, {area.x + area.width / 2 - 30, size.height - 10}, font, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(image, y_label, {4, top - 8}, font, 0.4, ink, 1, cv::LINE_AA);
  int row = 0;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    const cv::Point at(area.x + 10, area.y + 16 + 16 * row++);
    cv::line(image, at + cv::Point(0, -4), at + cv::Point(18, -4), s.colour, 2, cv::LINE_AA);
    cv::putText(image, s.label, at + cv::Point(24, 0), font, 0.4, ink, 1, cv::LINE_AA);
  }
  return image;
}

cv::Mat mosaic(const std::vector<cv::Mat>& images, int columns, cv::Size tile) {
  columns = std::max(1, columns);
  const int count = std::max<int>(1, static_cast<int>(images.size()));
  const int rows = (count + columns - 1) / columns;
  const int gap = 2;
  cv::Mat out(rows * (tile.height + gap) + gap, std::min(count, columns) * (tile.width + gap) + gap, CV_8UC3,
              cv::Scalar::all(128));
  for (std::size_t i = 0; i < images.size(); ++i) {
    cv::Mat colour;
    if (images[i].channels() == 1) {
      cv::cvtColor(images[i], colour, cv::COLOR_GRAY2BGR);
    } else {
      colour = images[i];
    }
    if (colour.empty()) continue;
    const double scale = std::min(static_cast<double>(tile.width) / colour.cols, static_cast<double>(tile.height) / colour.rows);
    cv::Mat scaled;
    cv::resize(colour, scaled, cv::Size(std::max(1, static_cast<int>(colour.cols * scale)), std::max(1, static_cast<int>(colour.rows * scale))),
               0.0, 0.0, cv::INTER_NEAREST);
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    const cv::Rect cell(gap + c * (tile.width + gap), gap + r * (tile.height + gap), tile.width, tile.height);
    out(cell).setTo(cv::Scalar::all(0));
    scaled.copyTo(out(cv::Rect(cell.x + (tile.width - scaled.cols) / 2, cell.y + (tile.height - scaled.rows) / 2, scaled.cols, scaled.rows)));
  }
  return out;
}

}  // namespace sensorimotor::testbed
