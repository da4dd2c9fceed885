// Fuzz target: FlowTracker::track and track_flow (egomotion/flow_tracker.hpp).
//
// Images of any type and size (small, to keep LK fast), mismatched pairs, a second frame that
// is the first shifted, noised or unrelated; tracker parameters in and out of range, grid or
// good features. Contract: InvalidArgument exactly on parameters out of range, an empty,
// non-CV_8UC1, too small or mismatched image; otherwise equal-length finite points and flows
// whose starts and ends lie in the camera's ring and in the image.

#include "fuzz_support.hpp"

#include <sensorimotor/egomotion/flow_tracker.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>

namespace fz = sensorimotor::fuzz;
namespace ego = sensorimotor::egomotion;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size image_size(in.integer(0, 96), in.integer(0, 96));
  ego::UnifiedCamera::Params cp;
  cp.cx = in.finite(0.0, 96.0);
  cp.cy = in.finite(0.0, 96.0);
  cp.fx = cp.fy = in.finite(5.0, 60.0);
  cp.ring_inner = in.finite(0.0, 20.0);
  cp.ring_outer = cp.ring_inner + in.finite(1.0, 80.0);
  const ego::UnifiedCamera camera(cp);

  ego::FlowTracker::Params p;
  p.grid_step = in.integer(2, 12);
  p.good_features = in.chance(60);
  p.max_features = in.integer(1, 200);
  p.window = 2 * in.integer(2, 10) + 1;
  p.levels = in.integer(0, 4);
  p.max_count = in.integer(1, 30);
  p.fb_threshold = in.finite(0.05, 3.0);
  if (in.chance(16)) {
    p.window = in.count_int(5, 31);
    p.levels = in.count_int(0, 8);
    p.grid_step = in.count_int(1, 16);
    p.fb_threshold = in.number(0.0, 3.0);
    p.epsilon = in.number(0.0, 1.0);
    p.quality_level = in.number(0.0, 1.0);
  }
  std::string rejected;
  ego::FlowTracker tracker(camera);
  if (!fz::attempt([&] { tracker = ego::FlowTracker(camera, p); }, {"FlowTracker::Params::validate"}, &rejected)) return 0;

  const int type = in.image_type(CV_8UC1);
  const cv::Mat prev = in.image(type, image_size);
  cv::Mat next;
  switch (in.integer(0, 3)) {
    case 0: {
      if (prev.empty() || prev.depth() != CV_8U) {  // warpAffine takes 8-bit input here
        next = prev.clone();
        break;
      }
      const cv::Matx23d M(1, 0, in.finite(-4.0, 4.0), 0, 1, in.finite(-4.0, 4.0));
      cv::warpAffine(prev, next, M, prev.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
      break;
    }
    case 1: next = in.image(in.image_type(CV_8UC1), image_size); break;
    case 2: next = in.image(type, cv::Size(in.integer(0, 96), in.integer(0, 96))); break;
    default: next = prev.clone(); break;
  }
  const int min_side = p.window + 2;
  const bool valid = !prev.empty() && prev.type() == CV_8UC1 && !next.empty() && next.type() == CV_8UC1 &&
                     next.size() == prev.size() && prev.cols >= min_side && prev.rows >= min_side;
  ego::ImageFlow flow;
  const bool ok = fz::attempt([&] { tracker.track(prev, next, flow); }, {"FlowTracker::track"});
  fz::require(ok == valid, "track throws exactly on an empty, non-CV_8UC1, too small or mismatched image");
  if (!ok) return 0;
  fz::require(flow.points.size() == flow.flows.size(), "points and flows have one length");
  for (std::size_t i = 0; i < flow.size(); ++i) {
    const cv::Point2f a = flow.points[i], b = a + flow.flows[i];
    fz::require(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(b.x) && std::isfinite(b.y), "finite tracks");
    fz::require(camera.in_ring(a.x, a.y) && camera.in_ring(b.x, b.y), "starts and ends in the ring");
    fz::require(b.x >= 0 && b.y >= 0 && b.x <= static_cast<float>(prev.cols - 1) && b.y <= static_cast<float>(prev.rows - 1),
                "ends in the image");
  }
  return 0;
}
