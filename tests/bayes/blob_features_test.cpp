// Blob features of 002 Table 1 against closed forms: moments, centroid, area, orientation γ,
// the box along γ and its aspect for axis-aligned and rotated rectangles and ellipses (drawn
// pixel by pixel here, not by OpenCV), polygon moments by Green's theorem, the run path
// against the mask path, cv::moments as a second reference, topology codes of hand-made
// layouts, and bad input.
#include <sensorimotor/bayes/blob_features.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace sm = sensorimotor;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Pixel (x, y) is in the blob when `inside(x, y)`.
template <typename Inside>
cv::Mat draw(cv::Size size, Inside&& inside) {
  cv::Mat m(size, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      if (inside(static_cast<double>(x), static_cast<double>(y))) m.at<std::uint8_t>(y, x) = 255;
    }
  }
  return m;
}

// Angles compared modulo π (an axis has no direction).
double axis_difference(double a, double b) {
  const double d = std::remainder(a - b, kPi);
  return std::abs(d);
}

}  // namespace

TEST(BlobFeatures, AxisAlignedRectangleMatchesTheDiscreteClosedForms) {
  const int x0 = 17, y0 = 9, w = 41, h = 12;
  cv::Mat mask(80, 100, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(x0, y0, w, h)).setTo(200);
  const sm::BlobFeatures f = sm::blob_features(mask);
  // Σ over a w × h grid of pixel centres: m00 = wh, x̄ = x0 + (w − 1)/2, μ20 = h w (w² − 1)/12.
  EXPECT_DOUBLE_EQ(f.area, w * h);
  EXPECT_DOUBLE_EQ(f.centroid.x, x0 + (w - 1) / 2.0);
  EXPECT_DOUBLE_EQ(f.centroid.y, y0 + (h - 1) / 2.0);
  EXPECT_NEAR(f.moments.mu20(), h * w * (w * w - 1.0) / 12.0, 1e-6);
  EXPECT_NEAR(f.moments.mu02(), w * h * (h * h - 1.0) / 12.0, 1e-6);
  EXPECT_NEAR(f.moments.mu11(), 0.0, 1e-6);
  double sx2 = 0.0;  // m20 by brute force
  for (int x = x0; x < x0 + w; ++x) sx2 += static_cast<double>(x) * x * h;
  EXPECT_DOUBLE_EQ(f.moments.m20, sx2);
  EXPECT_DOUBLE_EQ(f.moments.orientation(), 0.0);
  EXPECT_DOUBLE_EQ(f.box.width, w);  // the pixel squares' extent
  EXPECT_DOUBLE_EQ(f.box.height, h);
  EXPECT_DOUBLE_EQ(f.aspect, static_cast<double>(h) / w);
  EXPECT_NEAR(f.box.centre.x, f.centroid.x, 1e-12);
  EXPECT_NEAR(f.box.centre.y, f.centroid.y, 1e-12);

  // Taller than wide: the principal axis is the image y axis, γ = π/2.
  const sm::BlobFeatures t = sm::blob_features(mask.t());
  EXPECT_NEAR(axis_difference(t.moments.orientation(), kPi / 2), 0.0, 1e-12);
  EXPECT_NEAR(t.box.width, w, 1e-9);
  EXPECT_NEAR(t.box.height, h, 1e-9);
}

TEST(BlobFeatures, RotatedRectanglesMatchTheirClosedForms) {
  const double L = 120.0, W = 40.0;
  for (const double angle_deg : {-75.0, -30.0, 10.0, 30.0, 45.0, 60.0, 85.0}) {
    const double a = angle_deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    const cv::Point2d centre(160.3, 120.6);
    const cv::Mat mask = draw({320, 240}, [&](double x, double y) {
      const double u = (x - centre.x) * c + (y - centre.y) * s, v = -(x - centre.x) * s + (y - centre.y) * c;
      return std::abs(u) <= L / 2 && std::abs(v) <= W / 2;
    });
    const sm::BlobFeatures f = sm::blob_features(mask);
    SCOPED_TRACE(angle_deg);
    EXPECT_NEAR(f.area, L * W, 0.015 * L * W);
    EXPECT_NEAR(f.centroid.x, centre.x, 0.3);
    EXPECT_NEAR(f.centroid.y, centre.y, 0.3);
    EXPECT_LT(axis_difference(f.moments.orientation(), a), 0.5 * kPi / 180.0);  // x toward y, as the angle above
    EXPECT_NEAR(f.box.width, L, 2.0);
    EXPECT_NEAR(f.box.height, W, 2.0);
    EXPECT_NEAR(f.aspect, W / L, 0.02);
    EXPECT_NEAR(f.box.centre.x, centre.x, 1.0);
    EXPECT_NEAR(f.box.centre.y, centre.y, 1.0);
  }
}

TEST(BlobFeatures, EllipsesMatchTheirClosedForms) {
  const double A = 60.0, B = 25.0;  // semi-axes
  for (const double angle_deg : {0.0, 20.0, -50.0, 90.0, 135.0}) {
    const double a = angle_deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    const cv::Point2d centre(150.0, 110.5);
    const cv::Mat mask = draw({320, 240}, [&](double x, double y) {
      const double u = (x - centre.x) * c + (y - centre.y) * s, v = -(x - centre.x) * s + (y - centre.y) * c;
      return (u / A) * (u / A) + (v / B) * (v / B) <= 1.0;
    });
    const sm::BlobFeatures f = sm::blob_features(mask);
    SCOPED_TRACE(angle_deg);
    EXPECT_NEAR(f.area, kPi * A * B, 0.01 * kPi * A * B);
    EXPECT_NEAR(f.centroid.x, centre.x, 0.1);
    EXPECT_NEAR(f.centroid.y, centre.y, 0.1);
    // Second moments of an ellipse: π A³ B / 4 along the major axis, π A B³ / 4 across it.
    const double major = kPi * A * A * A * B / 4, minor = kPi * A * B * B * B / 4;
    const double mu20 = major * c * c + minor * s * s, mu02 = major * s * s + minor * c * c, mu11 = (major - minor) * s * c;
    EXPECT_NEAR(f.moments.mu20(), mu20, 0.02 * major);
    EXPECT_NEAR(f.moments.mu02(), mu02, 0.02 * major);
    EXPECT_NEAR(f.moments.mu11(), mu11, 0.02 * major);
    EXPECT_LT(axis_difference(f.moments.orientation(), a), 0.3 * kPi / 180.0);
    EXPECT_NEAR(f.box.width, 2 * A, 2.0);
    EXPECT_NEAR(f.box.height, 2 * B, 2.0);
    EXPECT_NEAR(f.aspect, B / A, 0.03);
  }
}

TEST(BlobFeatures, ContourMomentsAreTheExactIntegrals) {
  const double x0 = 10.5, y0 = -3.0, x1 = 50.0, y1 = 17.25;
  const std::vector<cv::Point2d> ccw{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  const std::vector<cv::Point2d> cw(ccw.rbegin(), ccw.rend());
  for (const auto& contour : {ccw, cw}) {
    const sm::BlobFeatures f = sm::blob_features(contour, Eigen::Vector2d(0.1, -0.2));
    const double w = x1 - x0, h = y1 - y0;
    EXPECT_NEAR(f.area, w * h, 1e-9);
    EXPECT_NEAR(f.moments.m10, (x1 * x1 - x0 * x0) / 2 * h, 1e-7);
    EXPECT_NEAR(f.moments.m01, (y1 * y1 - y0 * y0) / 2 * w, 1e-7);
    EXPECT_NEAR(f.moments.m20, (x1 * x1 * x1 - x0 * x0 * x0) / 3 * h, 1e-6);
    EXPECT_NEAR(f.moments.m02, (y1 * y1 * y1 - y0 * y0 * y0) / 3 * w, 1e-6);
    EXPECT_NEAR(f.moments.m11, (x1 * x1 - x0 * x0) / 2 * (y1 * y1 - y0 * y0) / 2, 1e-6);
    EXPECT_NEAR(f.box.width, w, 1e-9);
    EXPECT_NEAR(f.box.height, h, 1e-9);
    EXPECT_NEAR(f.aspect, h / w, 1e-12);
    EXPECT_EQ(f.neck, Eigen::Vector2d(0.1, -0.2));
  }
  // A triangle: centroid at the mean of the vertices, area by the cross product.
  const std::vector<cv::Point> tri{{0, 0}, {30, 0}, {6, 21}};
  const sm::BlobFeatures t = sm::blob_features(tri);
  EXPECT_NEAR(t.area, 30.0 * 21.0 / 2, 1e-9);
  EXPECT_NEAR(t.centroid.x, 12.0, 1e-9);
  EXPECT_NEAR(t.centroid.y, 7.0, 1e-9);
}

TEST(BlobFeatures, MatchesOpenCvMomentsOnRandomBlobs) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat mask(97, 131, CV_8UC1, cv::Scalar(0));
    for (int k = 0; k < 4; ++k) {
      const cv::Point c(static_cast<int>(rng() % 131), static_cast<int>(rng() % 97));
      cv::ellipse(mask, c, cv::Size(5 + static_cast<int>(rng() % 30), 3 + static_cast<int>(rng() % 20)),
                  static_cast<double>(rng() % 180), 0, 360, cv::Scalar(1 + static_cast<int>(rng() % 255)), cv::FILLED);
    }
    if (cv::countNonZero(mask) == 0) continue;
    const sm::BlobFeatures f = sm::blob_features(mask);
    const cv::Moments m = cv::moments(mask, true);
    EXPECT_NEAR(f.moments.m00, m.m00, 1e-9 * m.m00);
    EXPECT_NEAR(f.moments.m10, m.m10, 1e-9 * m.m10);
    EXPECT_NEAR(f.moments.m01, m.m01, 1e-9 * m.m01);
    EXPECT_NEAR(f.moments.m20, m.m20, 1e-9 * m.m20);
    EXPECT_NEAR(f.moments.m11, m.m11, 1e-9 * std::abs(m.m11) + 1e-6);
    EXPECT_NEAR(f.moments.m02, m.m02, 1e-9 * m.m02);
    EXPECT_NEAR(f.moments.mu20(), m.mu20, 1e-6 * m.mu20 + 1e-6);
    EXPECT_NEAR(f.moments.mu11(), m.mu11, 1e-6 * (m.mu20 + m.mu02) + 1e-6);
  }
}

TEST(BlobFeatures, RunsViewsAndOffsetsAgreeWithTheMaskPath) {
  cv::Mat big(120, 160, CV_8UC1, cv::Scalar(0));
  cv::ellipse(big, cv::Point(80, 60), cv::Size(40, 18), 33.0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::circle(big, cv::Point(60, 80), 9, cv::Scalar(7), cv::FILLED);
  const sm::BlobFeatures whole = sm::blob_features(big);

  // Runs: each row's maximal spans of nonzero pixels.
  sm::BlobMoments m;
  std::vector<std::array<int, 3>> runs;
  for (int y = 0; y < big.rows; ++y) {
    for (int x = 0; x < big.cols;) {
      if (big.at<std::uint8_t>(y, x) == 0) {
        ++x;
        continue;
      }
      int e = x;
      while (e + 1 < big.cols && big.at<std::uint8_t>(y, e + 1) != 0) ++e;
      m.add_run(y, x, e);
      runs.push_back({y, x, e});
      x = e + 1;
    }
  }
  sm::BoxExtents extents(m.orientation());
  for (const auto& r : runs) extents.add_run(r[0], r[1], r[2]);
  const sm::BlobFeatures from_runs = sm::blob_features(m, extents.box());
  EXPECT_DOUBLE_EQ(from_runs.area, whole.area);
  EXPECT_NEAR(from_runs.moments.m20, whole.moments.m20, 1e-9 * whole.moments.m20);
  EXPECT_NEAR(from_runs.moments.m11, whole.moments.m11, 1e-9 * whole.moments.m11);
  EXPECT_NEAR(from_runs.box.width, whole.box.width, 1e-9);
  EXPECT_NEAR(from_runs.box.height, whole.box.height, 1e-9);
  EXPECT_NEAR(from_runs.aspect, whole.aspect, 1e-12);

  // A view with its offset gives frame coordinates.
  const cv::Rect roi(20, 30, 110, 80);
  const sm::BlobFeatures view = sm::blob_features(big(roi), Eigen::Vector2d::Zero(), roi.tl());
  EXPECT_DOUBLE_EQ(view.area, whole.area);
  EXPECT_NEAR(view.centroid.x, whole.centroid.x, 1e-9);
  EXPECT_NEAR(view.centroid.y, whole.centroid.y, 1e-9);
  EXPECT_NEAR(view.box.width, whole.box.width, 1e-9);
  EXPECT_NEAR(view.moments.orientation(), whole.moments.orientation(), 1e-12);

  // Rows wider than one 1024-column chunk.
  cv::Mat wide(3, 2500, CV_8UC1, cv::Scalar(0));
  wide(cv::Rect(1000, 1, 1300, 2)).setTo(1);
  const sm::BlobFeatures w = sm::blob_features(wide);
  EXPECT_DOUBLE_EQ(w.area, 2600.0);
  EXPECT_DOUBLE_EQ(w.centroid.x, 1000 + 1299 / 2.0);
  double sx2 = 0.0;
  for (int x = 1000; x < 2300; ++x) sx2 += 2.0 * x * x;
  EXPECT_DOUBLE_EQ(w.moments.m20, sx2);
  EXPECT_DOUBLE_EQ(w.box.width, 1300.0);
}

TEST(BlobFeatures, TopologyCodesOfHandMadeLayouts) {
  const auto blob = [](double x, double y, double size) {
    sm::BlobFeatures f;
    f.centroid = {x, y};
    f.box.width = size;
    f.box.height = size / 2;
    return f;
  };
  // Three cans in a row, 40 px apart, 30 px tall boxes: radius 1.5 * 30 = 45 px.
  std::vector<sm::BlobFeatures> row{blob(100, 50, 30), blob(140, 52, 30), blob(180, 49, 30)};
  sm::assign_topology(row);
  EXPECT_EQ(row[0].topology, sm::topology_right);
  EXPECT_EQ(row[1].topology, sm::topology_left | sm::topology_right);
  EXPECT_EQ(row[2].topology, sm::topology_left);

  // A blob above (y smaller) and one below; a far one that is nobody's neighbour.
  std::vector<sm::BlobFeatures> column{blob(100, 100, 30), blob(105, 70, 30), blob(98, 130, 30), blob(300, 100, 30)};
  sm::assign_topology(column);
  EXPECT_EQ(column[0].topology, sm::topology_up | sm::topology_down);
  EXPECT_EQ(column[1].topology, sm::topology_down);
  EXPECT_EQ(column[2].topology, sm::topology_up);
  EXPECT_EQ(column[3].topology, 0);

  // The radius scales with the blob's own box: a small blob does not see a neighbour a large
  // one sees.
  std::vector<sm::BlobFeatures> sizes{blob(100, 100, 10), blob(140, 100, 40)};
  sm::assign_topology(sizes);
  EXPECT_EQ(sizes[0].topology, 0);
  EXPECT_EQ(sizes[1].topology, sm::topology_left);
  sm::TopologyParams wide;
  wide.radius_factor = 5.0;
  EXPECT_EQ(sm::vicinity_code(sizes.data(), sizes.size(), 0, wide), sm::topology_right);
  // A diagonal neighbour goes to its dominant axis; equal |Δx| and |Δy| count as left/right.
  std::vector<sm::BlobFeatures> diagonal{blob(100, 100, 40), blob(120, 130, 40), blob(80, 80, 40)};
  EXPECT_EQ(sm::vicinity_code(diagonal.data(), 3, 0), sm::topology_down | sm::topology_left);
}

TEST(BlobFeatures, BadInputThrows) {
  cv::Mat mask(10, 10, CV_8UC1, cv::Scalar(0));
  SM_EXPECT_INVALID(sm::blob_features(cv::Mat()), "blob_features", "mask");
  SM_EXPECT_INVALID(sm::blob_features(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1))), "blob_features", "mask", "CV_8UC1");
  SM_EXPECT_INVALID(sm::blob_features(mask), "blob_features", "mask", "blob pixel");
  mask.at<std::uint8_t>(3, 3) = 1;
  SM_EXPECT_INVALID(sm::blob_features(mask, Eigen::Vector2d(std::nan(""), 0.0)), "blob_features", "neck");
  SM_EXPECT_INVALID(sm::blob_features(mask, Eigen::Vector2d::Zero(), cv::Point(20000000, 0)), "blob_features", "offset");
  SM_EXPECT_INVALID(sm::blob_features(std::vector<cv::Point>{{0, 0}, {1, 1}}), "blob_features", "contour", "3 vertices");
  SM_EXPECT_INVALID(sm::blob_features(std::vector<cv::Point>{{0, 0}, {1, 1}, {2, 2}}), "blob_features", "contour", "area");
  SM_EXPECT_INVALID(sm::blob_features(std::vector<cv::Point2d>{{0, 0}, {1, 0}, {std::numeric_limits<double>::infinity(), 1}}),
                    "blob_features", "contour", "finite");
  sm::BlobMoments empty;
  SM_EXPECT_INVALID(sm::blob_features(empty, sm::OrientedBox{}), "blob_features", "moments.m00");
  std::vector<sm::BlobFeatures> two(2);
  SM_EXPECT_INVALID(sm::vicinity_code(two.data(), 2, 2), "vicinity_code", "self");
  sm::TopologyParams bad;
  bad.radius_factor = -1.0;
  SM_EXPECT_INVALID(sm::assign_topology(two, bad), "TopologyParams::validate", "radius_factor");
  SM_EXPECT_INVALID(sm::assign_topology(nullptr, 3), "assign_topology", "blobs");
}
