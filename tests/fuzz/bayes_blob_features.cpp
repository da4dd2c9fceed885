// Fuzz target: sensorimotor::blob_features (bayes/blob_features.hpp) on fuzzed masks, offsets,
// necks and polygons, and assign_topology over the blobs found.
//
// Contract: InvalidArgument from blob_features / vicinity_code / assign_topology /
// TopologyParams::validate, or features that agree with OpenCV on the same pixels: F2 = the
// count of nonzero pixels, F1 = cv::moments' centroid shifted by the offset, the box along γ
// at least one pixel wide each way and containing the centroid, its area at least F2, the aspect
// = height / width, F4 = the neck given; a polygon's area equals cv::contourArea (its net signed
// area); topology codes
// use only the four bits.

#include "fuzz_support.hpp"

#include <sensorimotor/bayes/blob_features.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

void check_box(const sm::BlobFeatures& f, const char* what, bool centroid_inside) {
  const sm::OrientedBox& b = f.box;
  fz::require(std::isfinite(b.width) && std::isfinite(b.height) && std::isfinite(b.angle), what, "box not finite");
  fz::require(std::abs(b.angle) <= 1.5707963267948966 + 1e-12, what, "γ outside [-π/2, π/2]: " + fz::text(b.angle));
  fz::require(f.aspect >= 0.0 && std::isfinite(f.aspect), what, "aspect " + fz::text(f.aspect));
  if (b.width > 0.0) fz::require(fz::near(f.aspect, b.height / b.width, 1e-12), what, "aspect is not height / width");
  // The centroid lies in the box (the box bounds the blob, whose hull holds its centroid; not so
  // for a self-intersecting polygon, whose lobes' signed areas cancel).
  if (!centroid_inside) return;
  const double c = std::cos(b.angle), s = std::sin(b.angle);
  const double dx = f.centroid.x - b.centre.x, dy = f.centroid.y - b.centre.y;
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  const double slack = 1e-6 * (1.0 + std::abs(b.centre.x) + std::abs(b.centre.y));
  fz::require(std::abs(u) <= b.width / 2 + slack && std::abs(v) <= b.height / 2 + slack, what,
              "centroid outside the box: u " + fz::text(u) + " v " + fz::text(v) + " box " + fz::text(b.width) + " x " + fz::text(b.height));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const int mode = in.integer(0, 2);
  if (mode < 2) {
    const cv::Size s(in.count_int(1, 48), in.count_int(1, 48));
    if (s.width < 0 || s.height < 0 || s.width > 256 || s.height > 256) return 0;
    const int type = in.image_type(CV_8UC1);
    cv::Mat mask = in.image(type, s);
    if (type == CV_8UC1 && in.boolean() && !mask.empty()) {  // a binary mask with a few blobs
      const int threshold = in.byte();
      cv::Mat binary;
      cv::threshold(mask, binary, threshold, 255, cv::THRESH_BINARY);
      binary.copyTo(mask);
    }
    const Eigen::Vector2d neck(in.number(-2.0, 2.0), in.number(-2.0, 2.0));
    const cv::Point offset(in.count_int(-100, 100), in.count_int(-100, 100));
    sm::BlobFeatures f;
    if (!fz::attempt([&] { f = sm::blob_features(mask, neck, offset); }, {"blob_features"})) return 0;
    fz::require(mask.type() == CV_8UC1 && std::isfinite(neck[0]) && std::isfinite(neck[1]), "blob_features accepted a bad mask or neck");
    const double pixels = cv::countNonZero(mask);
    fz::require(f.area == pixels, "F2 is the count of nonzero pixels", fz::text(f.area) + " vs " + fz::text(pixels));
    const cv::Moments m = cv::moments(mask, true);
    fz::require(fz::near(f.centroid.x, m.m10 / m.m00 + offset.x, 1e-9) && fz::near(f.centroid.y, m.m01 / m.m00 + offset.y, 1e-9),
                "F1 is cv::moments' centroid plus the offset");
    // μ_pq come from the raw moments about the frame origin: rounding leaves about ε m00 R² (R the
    // largest frame coordinate), documented on BlobMoments.
    const double R = std::max(std::abs(static_cast<double>(offset.x)) + s.width, std::abs(static_cast<double>(offset.y)) + s.height);
    const double slack = 1e-13 * f.area * R * R;
    fz::require(std::abs(f.moments.mu20() - m.mu20) <= slack + 1e-9 * m.mu20 && std::abs(f.moments.mu02() - m.mu02) <= slack + 1e-9 * m.mu02 &&
                    std::abs(f.moments.mu11() - m.mu11) <= slack + 1e-9 * (m.mu20 + m.mu02),
                "central moments equal cv::moments' within the rounding of raw moments",
                fz::text(f.moments.mu20()) + " " + fz::text(f.moments.mu02()) + " " + fz::text(f.moments.mu11()) + " vs " + fz::text(m.mu20) + " " +
                    fz::text(m.mu02) + " " + fz::text(m.mu11) + " offset " + std::to_string(offset.x) + "," + std::to_string(offset.y) +
                    " area " + fz::text(f.area));
    fz::require(f.neck == neck && f.topology == 0, "F4 is the neck given, F5 is left 0");
    check_box(f, "blob_features(mask)", true);
    fz::require(f.box.width >= 1.0 - 1e-9 && f.box.height >= 1.0 - 1e-9, "the box bounds whole pixels");
    fz::require(f.box.width * f.box.height >= pixels * (1.0 - 1e-9), "the box holds the blob's area");

    // F5 over the connected components of the mask.
    if (mode == 1) {
      cv::Mat labels;
      const int n = cv::connectedComponents(mask != 0, labels, 8, CV_32S);
      std::vector<sm::BlobFeatures> blobs;
      for (int k = 1; k < n && k < 12; ++k) blobs.push_back(sm::blob_features(labels == k, neck, offset));
      sm::TopologyParams tp;
      tp.radius_factor = in.number(0.0, 4.0);
      if (!fz::attempt([&] { sm::assign_topology(blobs, tp); }, {"assign_topology", "TopologyParams::validate", "vicinity_code"})) return 0;
      for (const sm::BlobFeatures& b : blobs) fz::require((b.topology & ~0xF) == 0, "F5 uses only the four topology bits");
    }
    return 0;
  }
  // A polygon, integer or sub-pixel.
  const int n = in.integer(0, 10);
  std::vector<cv::Point2d> poly;
  for (int i = 0; i < n; ++i) poly.emplace_back(in.number(-200.0, 200.0), in.number(-200.0, 200.0));
  const Eigen::Vector2d neck(in.number(-2.0, 2.0), in.number(-2.0, 2.0));
  sm::BlobFeatures f;
  if (!fz::attempt([&] { f = sm::blob_features(poly, neck); }, {"blob_features"})) return 0;
  fz::require(poly.size() >= 3 && f.area > 0.0 && std::isfinite(f.area), "a polygon's features have a positive area");
  std::vector<cv::Point2f> as_float(poly.begin(), poly.end());
  bool simple_scale = true;
  for (const cv::Point2d& p : poly) simple_scale = simple_scale && std::abs(p.x) <= 1e4 && std::abs(p.y) <= 1e4;
  if (simple_scale) {
    // cv::contourArea works on float vertices: rounding each coordinate to float and summing the
    // shoelace products in float costs up to a few float epsilons of sum |x_i y_j| + |x_j y_i|,
    // which cancellation can make far larger than the area itself.
    double products = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const cv::Point2d& a = poly[i];
      const cv::Point2d& b = poly[(i + 1) % poly.size()];
      products += std::abs(a.x * b.y) + std::abs(b.x * a.y);
    }
    const double area = cv::contourArea(as_float);
    const double slack = 1e-9 * (1.0 + area) + 8.0 * std::numeric_limits<float>::epsilon() * products;
    fz::require(std::abs(f.area - area) <= slack, "a polygon's F2 is cv::contourArea",
                fz::text(f.area) + " vs " + fz::text(area) + " (slack " + fz::text(slack) + ")");
  }
  fz::require(std::isfinite(f.centroid.x) && std::isfinite(f.centroid.y), "a polygon's centroid is finite");
  check_box(f, "blob_features(polygon)", false);
  return 0;
}
