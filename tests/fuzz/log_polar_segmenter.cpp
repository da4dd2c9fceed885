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
         static_cast<long long>(p.rho_bins) * p.theta_bins <= (1LL << 20) &&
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
  // Rounded, and kept inside: a centre in (w - 0.5, w) rounds to w - 1.
  fz::require(b.centre.x == std::min(frame.cols - 1, static_cast<int>(std::lround(centre.x))) &&
                  b.centre.y == std::min(frame.rows - 1, static_cast<int>(std::lround(centre.y))),
              "the blob's centre is the requested centre rounded (into the frame)");
  fz::require(b.mask.type() == CV_8UC1 && b.mask.size() == frame.size(), "mask is CV_8UC1 of the frame's size");
  // (Whole-image checks through OpenCV, which is not instrumented: exec/s stays high.)
  cv::Mat not_binary;
  cv::inRange(b.mask, 1, 254, not_binary);
  fz::require(cv::countNonZero(not_binary) == 0, "mask values are 0 or 255");
  const int area = cv::countNonZero(b.mask);
  cv::Rect box;
  if (area > 0) {
    cv::Mat points;
    cv::findNonZero(b.mask, points);
    box = cv::boundingRect(points);
  }
  fz::require(b.area == area, "area = pixels in the mask");
  fz::require(b.bbox == box, "bbox = bounding box of the mask (empty when the mask is)");
  fz::require(b.image.type() == CV_8UC3 && b.image.size() == box.size(), "I_b is CV_8UC3 of the box's size");
  if (area > 0) {
    cv::Mat expected(box.size(), CV_8UC3, cv::Scalar::all(0));
    frame(box).copyTo(expected, b.mask(box));
    fz::require(fz::same_pixels(b.image, expected), "I_b is the frame inside the box, black outside the mask");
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
  fz::require(cv::checkRange(b.channel_logpolar, true, nullptr, -256.0, 256.0), "channel samples are finite grey levels");
  for (int j = 0; j < nt; ++j) {
    const int valid = b.valid_bins[static_cast<std::size_t>(j)];
    if (valid < nr) {
      const cv::Mat outside = b.logpolar.row(j).colRange(valid, nr);
      fz::require(cv::countNonZero(outside.reshape(1)) == 0, "the window is black outside the frame");
    }
  }
}

// Two blobs with the same fields and pixels.
bool same_blob(const sensorimotor::LogPolarBlob& a, const sensorimotor::LogPolarBlob& b) {
  const auto same = [](const cv::Mat& x, const cv::Mat& y) {
    if (x.empty() || y.empty()) return x.empty() && y.empty();
    return x.size() == y.size() && x.type() == y.type() && cv::norm(x, y, cv::NORM_INF) == 0.0;
  };
  return a.centre == b.centre && a.bbox == b.bbox && a.area == b.area && a.channel == b.channel && a.error == b.error &&
         a.channel_errors == b.channel_errors && a.border_radius == b.border_radius && a.border_bins == b.border_bins &&
         a.valid_bins == b.valid_bins && same(a.mask, b.mask) && same(a.image, b.image) && same(a.logpolar, b.logpolar) &&
         same(a.channel_logpolar, b.channel_logpolar);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  LogPolarSegmenter::Params p;
  const int preset = in.integer(0, 15);
  if (preset < 14) {  // mostly small grids (the paper's 64 x 128 is 1 in 16): construction dominates the cost
    const int scale = preset % 3;
    p.rho_bins = 8 << scale;
    p.theta_bins = 16 << scale;
    p.radius = in.pick<double>({8.0, 20.0, 40.0});
  }
  const bool fuzzed = in.boolean();
  if (fuzzed) {
    p.radius = in.number(1.0, 80.0);
    p.rho_bins = in.count_int(4, 48);
    p.theta_bins = in.count_int(8, 96);
    p.smoothing = in.count_int(0, 6);
    p.rectify = in.boolean();
  }
  if (fuzzed && params_valid(p) && static_cast<long long>(p.rho_bins) * p.theta_bins > 4096) {
    // Valid but slow to build (up to 2^20 grid samples): validate() only, to keep exec/s high.
    fz::require(fz::attempt([&] { p.validate(); }), "Params::validate accepts a valid grid");
    return 0;
  }
  if (fz::verbose()) std::fprintf(stderr, "grid %d x %d, radius %g\n", p.rho_bins, p.theta_bins, p.radius);
  std::optional<LogPolarSegmenter> seg;
  const bool constructed = fz::attempt([&] { seg.emplace(p); }, {"LogPolarSegmenter::Params"});
  fz::require(constructed == params_valid(p), "LogPolarSegmenter(params) throws exactly on invalid Params");
  if (!constructed) return 0;

  const cv::Size scene_size(in.integer(1, 64), in.integer(1, 64));
  const fz::Scene scene(in, scene_size);
  const int calls = in.integer(1, 4);
  sensorimotor::LogPolarBlob kept, kept_before;
  bool have_kept = false;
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
    if (fz::verbose()) std::fprintf(stderr, "segment source %d, frame %dx%d, centre (%g, %g)\n", source, frame.cols, frame.rows, centre.x, centre.y);
    const cv::Mat before = frame.clone();
    const bool valid = !frame.empty() && frame.type() == CV_8UC3 && std::isfinite(centre.x) && std::isfinite(centre.y) &&
                       centre.x >= 0.0 && centre.y >= 0.0 && centre.x < frame.cols && centre.y < frame.rows;
    const sensorimotor::LogPolarBlob* blob = nullptr;
    // Half the calls through the caller-owned overload, into a blob kept across calls.
    const bool into_kept = in.boolean();
    const bool ok = fz::attempt(
        [&] {
          if (into_kept) {
            seg->segment(frame, centre, kept);
            blob = &kept;
          } else {
            blob = &seg->segment(frame, centre);
          }
        },
        {"LogPolarSegmenter::segment"});
    fz::require(ok == valid, "segment throws exactly on a bad frame or a centre outside it");
    if (have_kept) fz::require(into_kept && ok ? true : same_blob(kept, kept_before), "a kept blob survives later segment() calls");
    if (!ok) continue;
    fz::require(blob == (into_kept ? &kept : &seg->blob()), "segment returns blob(), or writes the caller's blob");
    check_blob(*seg, seg->blob(), before, centre);  // the segmenter's own blob; the kept one must equal it
    if (into_kept) {
      fz::require(same_blob(kept, seg->blob()), "segment(frame, centre, out) writes what segment(frame, centre) returns");
      kept_before = kept;  // a deep copy (DeepMat)
      have_kept = true;
    }
  }
  return 0;
}
