// navigate: the per-frame image work of the navigation loop. The map image of a 320 × 320 BGR
// frame (grey, area resize to 166 × 166, Gaussian σ = 4) against the same three OpenCV calls;
// the compass strip of a 166 × 166 image (16 rings × 360 bins, bilinear) against cv::remap of
// the same points; the compass-aligned image (a rotation about the mirror's centre) against
// cv::warpAffine; the compass displacement (the sector shift search and fit of 4 bands × 24
// sectors of a 16 × 360 strip) against cv::matchTemplate of the same sectors; a memcpy of the
// input as the floor of each.
#include "bench_common.hpp"

#include <sensorimotor/core/image.hpp>
#include <sensorimotor/navigate/map_image.hpp>
#include <sensorimotor/topomap/compass.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

namespace sensorimotor::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;
const cv::Size kFrame(320, 320), kMap(166, 166);

// A smooth random image of `type`: noise blurred by σ = 2 px.
cv::Mat smooth(cv::Size size, int type, std::uint64_t seed) {
  cv::Mat noise(size, type);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out;
  cv::GaussianBlur(noise, out, cv::Size(), 2.0);
  return out;
}

void peer_map_image(const cv::Mat& frame, cv::Mat& gray, cv::Mat& resized, cv::Mat& out) {
  cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  cv::resize(gray, resized, kMap, 0.0, 0.0, cv::INTER_AREA);
  cv::GaussianBlur(resized, out, cv::Size(), 4.0, 4.0, cv::BORDER_REPLICATE);
}

// The remap maps of the compass's strip points (its defaults: c = (83, 83), r 20-80 px).
void strip_maps(const topomap::PanoramicCompass::Params& p, cv::Mat& map_x, cv::Mat& map_y) {
  map_x.create(p.rings, p.bins, CV_32FC1);
  map_y.create(p.rings, p.bins, CV_32FC1);
  for (int i = 0; i < p.rings; ++i) {
    const double r = p.r_min + (p.r_max - p.r_min) * i / (p.rings - 1);
    for (int j = 0; j < p.bins; ++j) {
      map_x.at<float>(i, j) = static_cast<float>(p.centre.x + r * std::cos(2.0 * kPi * j / p.bins));
      map_y.at<float>(i, j) = static_cast<float>(p.centre.y + r * std::sin(2.0 * kPi * j / p.bins));
    }
  }
}

constexpr double kAngle = 0.2;  // rad

cv::Mat rotation_matrix() { return cv::getRotationMatrix2D(cv::Point2f(83.0f, 83.0f), kAngle * 180.0 / kPi, 1.0); }

const bool registered = [] {
  add("BM_MapImage/320x320", [](benchmark::State& state) {
    const cv::Mat frame = smooth(kFrame, CV_8UC3, 1);
    navigate::MapImager imager;
    cv::Mat out, gray, resized, theirs;
    imager.convert(frame, out);
    peer_map_image(frame, gray, resized, theirs);
    if (!check(state, cv::norm(out, theirs, cv::NORM_INF) <= 1.0, "map image more than one grey level off OpenCV's")) return;
    for (auto _ : state) {
      imager.convert(frame, out);
      benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(frame.total() * frame.elemSize()));
  });
  // Peer: cv::cvtColor (BGR2GRAY) + cv::resize (INTER_AREA) + cv::GaussianBlur (σ 4, replicated
  // borders) into preallocated images: the map image as OpenCV makes it.
  add("BM_MapImage_Peer/320x320", [](benchmark::State& state) {
    const cv::Mat frame = smooth(kFrame, CV_8UC3, 1);
    cv::Mat gray, resized, out;
    peer_map_image(frame, gray, resized, out);
    if (!check(state, out.size() == kMap, "peer map image of the wrong size")) return;
    for (auto _ : state) {
      peer_map_image(frame, gray, resized, out);
      benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(frame.total() * frame.elemSize()));
  });
  add("BM_MapImage_Floor/320x320", [](benchmark::State& state) { memcpy_floor(state, static_cast<std::size_t>(kFrame.area()) * 3); });

  add("BM_CompassUnwrap/166x166", [](benchmark::State& state) {
    const cv::Mat image = smooth(kMap, CV_8UC1, 2);
    topomap::PanoramicCompass compass(topomap::PanoramicCompass::Params{});
    cv::Mat strip, map_x, map_y, theirs;
    compass.unwrap(image, strip);
    strip_maps(compass.params(), map_x, map_y);
    cv::remap(image, theirs, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    theirs.convertTo(theirs, CV_32F);
    if (!check(state, cv::norm(strip, theirs, cv::NORM_INF) <= 1.0, "strip more than one grey level off cv::remap's")) return;
    for (auto _ : state) {
      compass.unwrap(image, strip);
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(strip.total()));
  });
  // Peer: cv::remap (INTER_LINEAR, constant 0) of the same 5760 points with float maps, then
  // convertTo CV_32F, into preallocated images: the strip as the compass made it before.
  add("BM_CompassUnwrap_Peer/166x166", [](benchmark::State& state) {
    const cv::Mat image = smooth(kMap, CV_8UC1, 2);
    cv::Mat map_x, map_y, gray, strip;
    strip_maps(topomap::PanoramicCompass::Params{}, map_x, map_y);
    cv::remap(image, gray, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (!check(state, gray.size() == map_x.size(), "peer strip of the wrong size")) return;
    for (auto _ : state) {
      cv::remap(image, gray, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
      gray.convertTo(strip, CV_32F);
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(map_x.total()));
  });
  add("BM_CompassUnwrap_Floor/166x166", [](benchmark::State& state) { memcpy_floor(state, static_cast<std::size_t>(kMap.area())); });

  add("BM_RotateGray/166x166", [](benchmark::State& state) {
    const cv::Mat image = smooth(kMap, CV_8UC1, 3);
    cv::Mat out, theirs;
    rotate_gray(image, {83.0, 83.0}, kAngle, out);
    cv::warpAffine(image, theirs, rotation_matrix(), kMap, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    const cv::Rect inner(20, 20, 126, 126);  // source points well inside the image
    if (!check(state, cv::norm(out(inner), theirs(inner), cv::NORM_INF) <= 1.0, "rotation more than one grey level off cv::warpAffine's")) return;
    for (auto _ : state) {
      rotate_gray(image, {83.0, 83.0}, kAngle, out);
      benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.total()));
  });
  // Peer: cv::warpAffine (INTER_LINEAR, constant 0) with getRotationMatrix2D into a preallocated
  // image: the compass-aligned image as the navigator made it before.
  add("BM_RotateGray_Peer/166x166", [](benchmark::State& state) {
    const cv::Mat image = smooth(kMap, CV_8UC1, 3);
    const cv::Mat m = rotation_matrix();
    cv::Mat out;
    cv::warpAffine(image, out, m, kMap, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (!check(state, out.size() == kMap, "peer rotation of the wrong size")) return;
    for (auto _ : state) {
      cv::warpAffine(image, out, m, kMap, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
      benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.total()));
  });
  add("BM_RotateGray_Floor/166x166", [](benchmark::State& state) { memcpy_floor(state, static_cast<std::size_t>(kMap.area())); });

  // The strip of an image and of the same image turned by 3 bins: the displacement is 0.
  add("BM_CompassDisplacement/16x360", [](benchmark::State& state) {
    topomap::PanoramicCompass compass(topomap::PanoramicCompass::Params{});
    const cv::Mat reference = compass.unwrap(smooth(kMap, CV_8UC1, 4));
    cv::Mat live(reference.size(), CV_32FC1);
    for (int i = 0; i < live.rows; ++i) {
      for (int j = 0; j < live.cols; ++j) live.at<float>(i, j) = reference.at<float>(i, (j - 3 + live.cols) % live.cols);
    }
    const double angle = 3.0 * 2.0 * kPi / 360.0;
    const std::optional<topomap::DisplacementReading> d = compass.displacement(live, reference, angle);
    if (!check(state, d && std::abs(d->x) < 1e-3 && std::abs(d->y) < 1e-3 && std::abs(d->rotation) < 1e-3,
               "a turned strip read a displacement")) {
      return;
    }
    for (auto _ : state) {
      benchmark::DoNotOptimize(compass.displacement(live, reference, angle));
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(reference.total()));
  });
  // Peer: cv::matchTemplate (TM_SQDIFF, one thread) of each of the 96 live sectors (4 rings ×
  // 15 bins) over its reference sector widened by the ±11 bins searched (circularly padded once,
  // outside the loop), and cv::minMaxLoc of each result: the sector shift search without the
  // mean removal, the parabola and the fit.
  add("BM_CompassDisplacement_Peer/16x360", [](benchmark::State& state) {
    const topomap::PanoramicCompass::Params p;
    topomap::PanoramicCompass compass(p);
    const cv::Mat reference = compass.unwrap(smooth(kMap, CV_8UC1, 4));
    const cv::Mat live = reference.clone();
    const int shift = static_cast<int>(std::floor(p.max_sector_shift * p.bins / (2.0 * kPi)));
    cv::Mat padded;
    cv::copyMakeBorder(reference, padded, 0, 0, shift, shift, cv::BORDER_WRAP);
    const int band = p.rings / p.bands, width = p.bins / p.sectors;
    cv::Mat result(1, 2 * shift + 1, CV_32FC1);
    int zero_shifts = 0;
    const auto search = [&] {
      int found = 0;
      for (int b = 0; b < p.bands; ++b) {
        for (int k = 0; k < p.sectors; ++k) {
          const cv::Mat templ = live(cv::Rect(k * width, b * band, width, band));
          const cv::Mat image = padded(cv::Rect(k * width, b * band, width + 2 * shift, band));
          cv::matchTemplate(image, templ, result, cv::TM_SQDIFF);
          cv::Point at;
          cv::minMaxLoc(result, nullptr, nullptr, &at, nullptr);
          found += at.x == shift;
        }
      }
      return found;
    };
    zero_shifts = search();
    if (!check(state, zero_shifts == p.bands * p.sectors, "peer sector shifts of a strip against itself not all 0")) return;
    for (auto _ : state) {
      benchmark::DoNotOptimize(search());
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(reference.total()));
  });
  add("BM_CompassDisplacement_Floor/16x360", [](benchmark::State& state) { memcpy_floor(state, 2U * 16U * 360U * sizeof(float)); });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
