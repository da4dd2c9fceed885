// approach: the per-frame perception of the approach loop, ColourBlobDetector::detect() (the
// salient set S of 002 §4 with F1-F5 of Table 1), on a 320 × 240 testbed frame of three cans
// seen from the start pose.
//
// Peer: cv::inRange for the colour box, cv::connectedComponentsWithStats (8-connected, CV_32S)
// for the components, their area and centroid, and cv::moments of each kept component's own
// mask for its second-order moments — a subset of our work (no box along γ, no F5), so the
// ratio is in the peer's favour. Floor: a memcpy of the BGR frame. Checked before timing: the
// same components of at least min_area px, same areas, centroids to 1e-9 px.
#include "bench_common.hpp"

#include <sensorimotor/approach.hpp>
#include <sensorimotor/testbed.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace sensorimotor::bench {
namespace {

cv::Mat can_frame() {
  testbed::DeterministicClock clock;
  testbed::CanTable::Params p;
  p.cans = 3;
  p.target = 1;
  p.false_blob_probability = 0.0;
  p.miss_probability = 0.0;
  testbed::CanTable world(clock, p);
  robot::Frame frame;
  world.camera().grab_into(frame);
  return frame.image.clone();
}

ColourBlobDetector::Params detector_params() {
  ColourBlobDetector::Params d;
  d.colour = testbed::CanTable::Params().face_colour;
  return d;
}

struct PeerBlob {
  double area;
  cv::Point2d centroid;
  cv::Moments moments;
};

// Preallocated peer storage, as a user tuning it would keep it between frames.
struct Peer {
  cv::Mat mask, labels, stats, centroids, component;
  std::vector<PeerBlob> blobs;

  void detect(const cv::Mat& bgr, const ColourBlobDetector::Params& d) {
    const cv::Scalar lo(std::max(0, d.colour[0] - d.tolerance), std::max(0, d.colour[1] - d.tolerance),
                        std::max(0, d.colour[2] - d.tolerance));
    const cv::Scalar hi(std::min(255, d.colour[0] + d.tolerance), std::min(255, d.colour[1] + d.tolerance),
                        std::min(255, d.colour[2] + d.tolerance));
    cv::inRange(bgr, lo, hi, mask);
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    blobs.clear();
    for (int l = 1; l < n; ++l) {
      const int area = stats.at<int>(l, cv::CC_STAT_AREA);
      if (area < d.min_area) continue;
      const cv::Rect box(stats.at<int>(l, cv::CC_STAT_LEFT), stats.at<int>(l, cv::CC_STAT_TOP), stats.at<int>(l, cv::CC_STAT_WIDTH),
                         stats.at<int>(l, cv::CC_STAT_HEIGHT));
      cv::compare(labels(box), l, component, cv::CMP_EQ);
      blobs.push_back({static_cast<double>(area), {centroids.at<double>(l, 0), centroids.at<double>(l, 1)}, cv::moments(component, true)});
    }
  }
};

const bool registered = [] {
  const ImageSize qvga = image_sizes()[0];
  const std::string name = qvga.name;
  add("BM_ColourBlobs/" + name, [](benchmark::State& state) {
    const cv::Mat frame = can_frame();
    ColourBlobDetector detector(detector_params());
    Peer peer;
    peer.detect(frame, detector.params());
    const std::size_t n = detector.detect(frame, Eigen::Vector2d(0.35, 0.0));
    bool same = n == peer.blobs.size() && n == 3;
    for (std::size_t i = 0; same && i < n; ++i) {
      const BlobFeatures& b = detector.blob(i);
      same = std::any_of(peer.blobs.begin(), peer.blobs.end(), [&](const PeerBlob& p) {
        return p.area == b.area && std::hypot(p.centroid.x - b.centroid.x, p.centroid.y - b.centroid.y) < 1e-9;
      });
    }
    if (!check(state, same, "ColourBlobDetector disagrees with inRange + connectedComponentsWithStats")) return;
    const Eigen::Vector2d neck(0.35, 0.0);
    for (auto _ : state) {
      std::size_t k = detector.detect(frame, neck);
      benchmark::DoNotOptimize(k);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(frame.total() * frame.elemSize()));
  });
  // Peer: inRange + connectedComponentsWithStats + per-blob moments, the OpenCV chain a user would write for
  // colour blobs (a subset of ours).
  add("BM_ColourBlobs_Peer/" + name, [](benchmark::State& state) {
    const cv::Mat frame = can_frame();
    const ColourBlobDetector::Params d = detector_params();
    Peer peer;
    peer.detect(frame, d);
    if (!check(state, peer.blobs.size() == 3, "the peer did not find the three cans")) return;
    for (auto _ : state) {
      peer.detect(frame, d);
      benchmark::DoNotOptimize(peer.blobs.data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(frame.total() * frame.elemSize()));
  });
  add("BM_ColourBlobs_Floor/" + name, [qvga](benchmark::State& state) {
    memcpy_floor(state, static_cast<std::size_t>(qvga.size.area()) * 3);
  });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
