// Fuzz target: sensorimotor::LogPolarSegmenter (logpolar/log_polar_segmenter.hpp).
//
// Fuzzed Params (including absurd ones), then a few segment() calls on frames of any type,
// size and stride (a synthetic scene or arbitrary bytes), at centres anywhere — inside, on the
// border rows and columns, a hair inside the far edge, just outside, not finite — and now and
// then on the previous call's own output images. Contract: InvalidArgument exactly on an
// empty or non-CV_8UC3 frame or a centre that is not finite or outside it; otherwise a blob
// whose mask is CV_8UC1 of the frame's size with values 0/255, whose area and bounding box
// are those of the mask, whose I_b is the frame inside the box masked, and whose errors,
// channel, border and grids satisfy their documented ranges.

#include "fuzz_support.hpp"

#include <sensorimotor/logpolar/log_polar_segmenter.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace fz = sensorimotor::fuzz;
using sensorimotor::LogPolarSegmenter;

namespace {

bool params_valid(const LogPolarSegmenter::Params& p) {
  return std::isfinite(p.radius) && p.radius > 1.0 && p.radius <= 16000.0 && p.rho_bins >= 4 && p.theta_bins >= 8 &&
         p.smoothing >= 0 && 2LL * p.smoothing < p.theta_bins;
}

cv::Point2d centre_for(fz::Input& in, cv::Size size) {
  const double w = size.width, h = size.height;
  const double inf = std::numeric_limits<double>::infinity();
  auto coordinate = [&](double extent) {
    switch (in.integer(0, 9)) {
      case 0: return 0.0;
      case 1: return extent - 1.0;
      case 2: return std::nextafter(extent, 0.0);  // a hair inside the far edge
      case 3: return extent;                       // just outside
      case 4: return -std::numeric_limits<double>::denorm_min();
      case 5: return in.number(-2.0, extent + 2.0);
      case 6: return extent - 0.5;
      default: return in.uniform(0.0, std::nextafter(extent, -inf));
    }
  };
  return {coordinate(w), coordinate(h)};
}

void check_blob(const LogPolarSegmenter& seg, const sensorimotor::LogPolarBlob& b, const cv::Mat& frame,
                cv::Point2d centre) {
  const LogPolarSegmenter::Params& p = seg.params();
  const int nr = p.rho_bins, nt = p.theta_bins;
  fz::require(&b == &seg.blob(), "segment returns blob()");
  fz::require(b.centre.x >= 0 && b.centre.y >= 0 && b.centre.x < frame.cols && b.centre.y < frame.rows,
              "the blob's centre is a pixel of the frame");
  fz::require(std::abs(b.centre.x - centre.x) <= 0.5 + 1e-9 && std::abs(b.centre.y - centre.y) <= 0.5 + 1e-9,
              "the blob's centre is the requested centre rounded");
  fz::require(b.mask.type() == CV_8UC1 && b.mask.size() == frame.size(), "mask is CV_8UC1 of the frame's size");
  int area = 0;
  cv::Rect box;
  int x0 = frame.cols, y0 = frame.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < frame.rows; ++y) {
    const auto* m = b.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      fz::require(m[x] == 0 || m[x] == 255, "mask values are 0 or 255");
      if (m[x] == 0) continue;
      ++area;
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
  }
  if (area > 0) box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  fz::require(b.area == area, "area = pixels in the mask");
  fz::require(b.bbox == box, "bbox = bounding box of the mask (empty when the mask is)");
  fz::require(b.image.type() == CV_8UC3 && b.image.size() == box.size(), "I_b is CV_8UC3 of the box's size");
  for (int y = 0; y < box.height; ++y) {
    const auto* m = b.mask.ptr<std::uint8_t>(box.y + y);
    const auto* f = frame.ptr<cv::Vec3b>(box.y + y);
    const auto* im = b.image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < box.width; ++x) {
      const cv::Vec3b expected = m[box.x + x] != 0 ? f[box.x + x] : cv::Vec3b(0, 0, 0);
      fz::require(im[x] == expected, "I_b is the frame inside the box, black outside the mask");
    }
  }
  const int channel = static_cast<int>(b.channel);
  fz::require(channel >= 0 && channel < sensorimotor::kOpponentChannels, "channel is one of R, G, B, Y, I");
  for (double e : b.channel_errors) fz::require(std::isfinite(e) && e >= 0.0 && e <= 1.0, "channel errors in [0, 1]");
  fz::require(b.error == b.channel_errors[static_cast<std::size_t>(channel)], "error is the chosen channel's");
  for (double e : b.channel_errors) fz::require(b.error <= e, "the chosen channel has the least error");
  fz::require(b.border_radius.size() == static_cast<std::size_t>(nt) && b.border_bins.size() == static_cast<std::size_t>(nt) &&
                  b.valid_bins.size() == static_cast<std::size_t>(nt),
              "one border radius, border bin count and valid bin count per theta row");
  const double step = seg.xi_step();
  fz::require(std::isfinite(step) && step > 0.0 && fz::near(step, std::log(p.radius) / nr, 1e-12), "xi step = ln(R) / n_rho");
  for (int j = 0; j < nt; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    fz::require(b.valid_bins[jj] >= 0 && b.valid_bins[jj] <= nr, "valid bins in [0, n_rho]");
    fz::require(b.border_bins[jj] >= 0 && b.border_bins[jj] <= std::max(0, b.valid_bins[jj]),
                "border bins within the row's valid bins");
    const double r = b.border_radius[jj];
    fz::require(std::isfinite(r) && r > 0.0 && r >= std::exp(-0.5 * step) * (1 - 1e-12) &&
                    r <= p.radius * std::exp(0.5 * step) * (1 + 1e-12),
                "border radius in [e^(-step/2), R e^(step/2)]");
  }
  fz::require(b.logpolar.type() == CV_8UC3 && b.logpolar.rows == nt && b.logpolar.cols == nr,
              "the log-polar window is CV_8UC3, theta rows x rho columns");
  fz::require(b.channel_logpolar.type() == CV_32FC1 && b.channel_logpolar.rows == nt && b.channel_logpolar.cols == nr,
              "the channel window is CV_32FC1, theta rows x rho columns");
  for (int j = 0; j < nt; ++j) {
    const auto* row = b.channel_logpolar.ptr<float>(j);
    const auto* px = b.logpolar.ptr<cv::Vec3b>(j);
    for (int i = 0; i < nr; ++i) {
      fz::require(std::isfinite(row[i]) && row[i] >= -256.0f && row[i] <= 256.0f, "channel samples are finite grey levels");
      if (i >= b.valid_bins[static_cast<std::size_t>(j)]) {
        fz::require(px[i] == cv::Vec3b(0, 0, 0), "the window is black outside the frame");
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  LogPolarSegmenter::Params p;
  if (in.boolean()) {
    p.radius = in.number(1.0, 80.0);
    p.rho_bins = in.count_int(4, 48);
    p.theta_bins = in.count_int(8, 96);
    p.smoothing = in.count_int(0, 6);
    p.rectify = in.boolean();
  }
  std::optional<LogPolarSegmenter> seg;
  const bool constructed = fz::attempt([&] { seg.emplace(p); }, {"LogPolarSegmenter::Params"});
  fz::require(constructed == params_valid(p), "LogPolarSegmenter(params) throws exactly on invalid Params");
  if (!constructed) return 0;

  const cv::Size scene_size(in.integer(1, 64), in.integer(1, 64));
  const fz::Scene scene(in, scene_size);
  const int calls = in.integer(1, 4);
  for (int k = 0; k < calls; ++k) {
    cv::Mat frame;
    const int source = in.integer(0, 9);
    if (source <= 5) {
      scene.render(k, cv::Point2d(in.uniform(-4, 4), in.uniform(-4, 4)), in.uniform(-1, 1), frame);
      if (in.chance(32)) frame = frame(cv::Rect(0, 0, std::max(1, frame.cols - 3), frame.rows));  // a strided view
    } else if (source <= 7) {
      frame = in.image(in.image_type(CV_8UC3), cv::Size(in.integer(0, 64), in.integer(0, 64)));
    } else if (source == 8) {
      frame = seg->blob().image;  // the previous call's I_b (a view of the segmenter's own buffer)
    } else {
      frame = seg->blob().logpolar;  // the previous call's sampled window
    }
    const cv::Point2d centre = centre_for(in, frame.size());
    const cv::Mat before = frame.clone();
    const bool valid = !frame.empty() && frame.type() == CV_8UC3 && std::isfinite(centre.x) && std::isfinite(centre.y) &&
                       centre.x >= 0.0 && centre.y >= 0.0 && centre.x < frame.cols && centre.y < frame.rows;
    const sensorimotor::LogPolarBlob* blob = nullptr;
    const bool ok = fz::attempt([&] { blob = &seg->segment(frame, centre); }, {"LogPolarSegmenter::segment"});
    fz::require(ok == valid, "segment throws exactly on a bad frame or a centre outside it");
    if (!ok) continue;
    check_blob(*seg, *blob, before, centre);
  }
  return 0;
}
