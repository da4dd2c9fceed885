// logpolar: LogPolarSegmenter::segment (sample R = 120 px on 64 ρ × 128 θ bins, five
// channels, O(ρ) split per row, smoothing, mask, I_b) against cv::warpPolar(WARP_POLAR_LOG)
// to the same grid size, which only samples.
#include "bench_common.hpp"

#include <sensorimotor/logpolar.hpp>
#include <sensorimotor/testbed/moving_shapes.hpp>

#include <opencv2/imgproc.hpp>

#include <string>

namespace sensorimotor::bench {
namespace {

constexpr double kRadius = 120.0;
constexpr int kRho = 64;
constexpr int kTheta = 128;

// A red disk of radius 40 px (scaled with the frame width) at the frame centre.
testbed::MovingShapes disk_scene(cv::Size size) {
  testbed::Shape disk;
  disk.kind = testbed::Shape::Kind::disk;
  disk.bgr = cv::Scalar(30, 30, 220);
  disk.radius = 40.0 * size.width / 640.0;
  disk.p0 = cv::Point2d(size.width / 2.0, size.height / 2.0);
  return testbed::MovingShapes(size, 3, {disk});
}

cv::Point2d centre_of(cv::Size size) { return {size.width / 2.0, size.height / 2.0}; }

void run_ours(benchmark::State& state, cv::Size size) {
  const testbed::MovingShapes scene = disk_scene(size);
  const cv::Mat frame = scene.render(0.0);
  LogPolarSegmenter::Params p;
  p.radius = kRadius;
  p.rho_bins = kRho;
  p.theta_bins = kTheta;
  LogPolarSegmenter seg(p);
  const LogPolarBlob& blob = seg.segment(frame, centre_of(size));
  const cv::Mat truth = scene.mask(0, 0.0);
  const double iou = static_cast<double>(cv::countNonZero(blob.mask & truth)) / cv::countNonZero(blob.mask | truth);
  if (!check(state, iou > 0.9 && blob.channel == OpponentChannel::R, "LogPolarSegmenter missed the red disk")) return;
  for (auto _ : state) {
    const LogPolarBlob& b = seg.segment(frame, centre_of(size));
    benchmark::DoNotOptimize(b.area);
  }
}

void run_peer(benchmark::State& state, cv::Size size) {
  const cv::Mat frame = disk_scene(size).render(0.0);
  cv::Mat dst;
  const cv::Point2f c(static_cast<float>(size.width / 2.0), static_cast<float>(size.height / 2.0));
  cv::warpPolar(frame, dst, cv::Size(kRho, kTheta), c, kRadius, cv::INTER_LINEAR | cv::WARP_POLAR_LOG);
  // Row 0 looks along +x: its middle samples lie inside the red disk.
  if (!check(state, dst.size() == cv::Size(kRho, kTheta) && dst.at<cv::Vec3b>(0, kRho / 2)[2] > 150,
             "warpPolar did not sample the disk")) {
    return;
  }
  for (auto _ : state) {
    cv::warpPolar(frame, dst, cv::Size(kRho, kTheta), c, kRadius, cv::INTER_LINEAR | cv::WARP_POLAR_LOG);
    benchmark::DoNotOptimize(dst.data);
  }
}

// The bytes of the window the sampling must read: the square of side 2R clipped to the frame.
void run_floor(benchmark::State& state, cv::Size size) {
  const int side = static_cast<int>(2 * kRadius);
  const std::size_t w = static_cast<std::size_t>(std::min(side, size.width));
  const std::size_t h = static_cast<std::size_t>(std::min(side, size.height));
  memcpy_floor(state, w * h * 3);
}

const bool registered = [] {
  for (const ImageSize& s : image_sizes()) {
    const cv::Size size = s.size;
    const std::string tail = std::string("/r120_64x128/") + s.name;
    add("BM_LogPolarSegment" + tail, [size](benchmark::State& state) { run_ours(state, size); });
    // Peer: cv::warpPolar(WARP_POLAR_LOG) to the same grid, the nearest OpenCV call (it only samples).
    add("BM_LogPolarSegment_Peer" + tail, [size](benchmark::State& state) { run_peer(state, size); });
    add("BM_LogPolarSegment_Floor" + tail, [size](benchmark::State& state) { run_floor(state, size); });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
