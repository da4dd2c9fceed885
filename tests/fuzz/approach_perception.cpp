// Fuzz target: the approach module's perception (approach/colour_blobs.hpp,
// approach/face_localiser.hpp): ColourBlobDetector (Params, detect, blob, bounding_box,
// touches_border, face) on fuzzed BGR frames, and FaceLocaliser (fit, localise) on fuzzed masks.
//
// Contract: InvalidArgument naming the function called, or: the detector's mask is the colour
// box test of every pixel; it keeps at most max_blobs blobs of at least min_area pixels, largest
// first, whose areas equal the 8-connected components' (cv::connectedComponentsWithStats) and
// each with its centroid in its pixel box and F4 the neck given; touches_border() is the box
// meeting the frame's edge; a face trapezoid has finite corners; a localisation is finite with
// ρ >= 0 and ι the model's.

#include "fuzz_support.hpp"

#include <sensorimotor/approach/colour_blobs.hpp>
#include <sensorimotor/approach/face_localiser.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

void check_location(const sm::EgoLocation& z, const sm::FaceModel& model) {
  fz::require(std::isfinite(z.rho) && z.rho >= 0.0 && std::isfinite(z.theta) && std::isfinite(z.phi), "a localisation is finite, ρ >= 0");
  fz::require(z.iota == model.centre_height, "ι is the model's");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  sm::ColourBlobDetector::Params p;
  p.colour = cv::Vec3b(in.byte(), in.byte(), in.byte());
  p.tolerance = in.count_int(0, 255);
  p.min_area = in.count_int(1, 40);
  p.max_blobs = in.count_size(1, 8);
  if (in.chance(16)) p.topology.radius_factor = in.number(0.0, 3.0);
  std::optional<sm::ColourBlobDetector> detector;
  if (!fz::attempt([&] { detector.emplace(p); }, {"ColourBlobDetector::Params::validate", "TopologyParams::validate"})) return 0;

  sm::NeckCamera camera;
  sm::FaceModel model;
  if (in.chance(32)) model = {in.number(0.0, 0.3), in.number(0.0, 0.3), in.number(-1.0, 1.0)};
  std::optional<sm::FaceLocaliser> localiser;
  fz::attempt([&] { localiser.emplace(camera, model); }, {"FaceModel::validate", "NeckCamera::validate"});

  const Eigen::Vector2d neck(in.number(-1.0, 1.0), in.number(-2.0, 2.0));
  for (int frame = 0; frame < 2; ++frame) {
    const cv::Size s(in.integer(1, 64), in.integer(1, 48));
    const cv::Mat bgr = in.image(in.image_type(CV_8UC3), s);
    std::size_t n = 0;
    if (!fz::attempt([&] { n = detector->detect(bgr, neck); }, {"ColourBlobDetector::detect"})) continue;
    fz::require(bgr.type() == CV_8UC3 && std::isfinite(neck[0]) && std::isfinite(neck[1]), "detect() accepted a bad frame or neck");
    // The mask: the colour box test, recomputed here.
    cv::Mat lo, expected;
    const cv::Scalar low(std::max(0, p.colour[0] - p.tolerance), std::max(0, p.colour[1] - p.tolerance), std::max(0, p.colour[2] - p.tolerance));
    const cv::Scalar high(std::min(255, p.colour[0] + p.tolerance), std::min(255, p.colour[1] + p.tolerance), std::min(255, p.colour[2] + p.tolerance));
    cv::inRange(bgr, low, high, expected);
    fz::require(fz::same_pixels(detector->mask(), expected), "the salient mask is the colour box test");
    // The components, by OpenCV.
    cv::Mat labels, stats, centroids;
    const int k = cv::connectedComponentsWithStats(expected, labels, stats, centroids, 8, CV_32S);
    std::vector<int> areas;
    for (int c = 1; c < k; ++c) {
      if (stats.at<int>(c, cv::CC_STAT_AREA) >= p.min_area) areas.push_back(stats.at<int>(c, cv::CC_STAT_AREA));
    }
    std::sort(areas.rbegin(), areas.rend());
    fz::require(n == std::min(areas.size(), p.max_blobs) && n == detector->count(), "detect() keeps the max_blobs largest components");
    for (std::size_t i = 0; i < n; ++i) {
      const sm::BlobFeatures& b = detector->blob(i);
      fz::require(b.area == areas[i], "blob areas are the components' areas, largest first",
                  fz::text(b.area) + " vs " + std::to_string(areas[i]));
      const cv::Rect box = detector->bounding_box(i);
      fz::require(cv::countNonZero(expected(box)) >= b.area, "a blob's pixel box holds its pixels");
      fz::require(b.centroid.x >= box.x - 0.5 && b.centroid.x <= box.x + box.width - 0.5 && b.centroid.y >= box.y - 0.5 &&
                      b.centroid.y <= box.y + box.height - 0.5,
                  "a blob's centroid lies in its pixel box");
      fz::require((b.topology & ~0xF) == 0 && b.neck == neck, "F4 is the neck, F5 uses four bits");
      const bool border = box.x == 0 || box.y == 0 || box.x + box.width == s.width || box.y + box.height == s.height;
      fz::require(detector->touches_border(i) == border, "touches_border() is the box meeting the frame's edge");
      const std::optional<sm::FaceTrapezoid> t = detector->face(i);
      if (t) {
        for (const cv::Point2d& c : {t->top_left, t->top_right, t->bottom_left, t->bottom_right}) {
          fz::require(std::isfinite(c.x) && std::isfinite(c.y), "trapezoid corners are finite");
        }
        if (localiser) {
          std::optional<sm::EgoLocation> z;
          if (fz::attempt([&] { z = localiser->localise(*t, neck); }, {"FaceLocaliser::localise"}) && z) check_location(*z, model);
        }
      }
    }
    fz::attempt([&] { (void)detector->blob(n); }, {"ColourBlobDetector::blob"});
  }

  // FaceLocaliser::fit on a fuzzed mask with an offset.
  if (localiser) {
    const cv::Mat mask = in.image(in.image_type(CV_8UC1), cv::Size(in.integer(1, 40), in.integer(1, 40)));
    const cv::Point offset(in.count_int(-50, 50), in.count_int(-50, 50));
    std::optional<sm::FaceTrapezoid> t;
    if (fz::attempt([&] { t = localiser->fit(mask, offset); }, {"FaceLocaliser::fit", "FaceLocaliser::fit_extents"}) && t) {
      for (const cv::Point2d& c : {t->top_left, t->top_right, t->bottom_left, t->bottom_right}) {
        fz::require(std::isfinite(c.x) && std::isfinite(c.y), "fitted corners are finite");
      }
      std::optional<sm::EgoLocation> z;
      if (fz::attempt([&] { z = localiser->localise(*t, neck); }, {"FaceLocaliser::localise"}) && z) check_location(*z, model);
    }
  }
  return 0;
}
