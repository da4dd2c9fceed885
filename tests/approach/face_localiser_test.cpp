// FaceLocaliser (002 §3, Fig. 2): the trapezoid fit recovers exact boundary lines from column
// data; on frames rendered by the testbed (its own projection code, a noiseless camera) the
// localisation ζ of each can matches the world's ground truth over distances, bearings and
// face yaws; degenerate blobs give no answer; bad input.
#include <sensorimotor/approach/colour_blobs.hpp>
#include <sensorimotor/approach/face_localiser.hpp>
#include <sensorimotor/testbed/can_table.hpp>
#include <sensorimotor/testbed/clock.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <random>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;

sm::NeckCamera camera_of(const tb::CanTable::Params& p) {
  sm::NeckCamera c;
  c.fx = p.fx, c.fy = p.fy, c.cx = p.cx, c.cy = p.cy, c.size = p.size;
  c.pivot = p.neck_pivot;
  c.camera_in_head = p.camera_in_head;
  return c;
}

sm::FaceModel model_of(const tb::CanTable::Params& p) {
  return {p.can_width, p.can_height, p.table_height + p.can_height / 2};
}

}  // namespace

TEST(FaceLocaliser, FitRecoversTheCornersOfAQuadrilateral) {
  // A quadrilateral with slanted sides, rasterised by pixel centres: the fitted corners are the
  // true ones within a third of a pixel.
  const std::vector<cv::Point2d> q{{20.3, 30.6}, {70.8, 34.1}, {68.2, 120.4}, {22.9, 115.7}};  // TL, TR, BR, BL
  cv::Mat mask(160, 100, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      bool inside = true;
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d a = q[static_cast<std::size_t>(k)], b = q[static_cast<std::size_t>((k + 1) % 4)];
        inside = inside && (b.x - a.x) * (v - a.y) - (b.y - a.y) * (u - a.x) >= 0.0;  // clockwise on screen
      }
      if (inside) mask.at<std::uint8_t>(v, u) = 255;
    }
  }
  sm::FaceLocaliser localiser(sm::NeckCamera(), {});
  const std::optional<sm::FaceTrapezoid> t = localiser.fit(mask);
  ASSERT_TRUE(t);
  const auto near = [](cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); };
  EXPECT_LT(near(t->top_left, q[0]), 0.35);
  EXPECT_LT(near(t->top_right, q[1]), 0.35);
  EXPECT_LT(near(t->bottom_right, q[2]), 0.35);
  EXPECT_LT(near(t->bottom_left, q[3]), 0.35);
  // Too few columns or rows is no trapezoid.
  const std::vector<int> top{5, 5}, bottom{9, 9}, left{3, 3, 3, 3, 3}, right{4, 4, 4, 4, 4};
  EXPECT_FALSE(sm::FaceLocaliser::fit_extents(top.data(), bottom.data(), 3, 1, left.data(), right.data(), 5, 5).has_value());
  EXPECT_FALSE(sm::FaceLocaliser::fit_extents(top.data(), bottom.data(), 3, 2, left.data(), right.data(), 5, 0).has_value());
}

TEST(FaceLocaliser, LocalisesRenderedCansLikeTheGroundTruth) {
  tb::CanTable::Params p;
  p.cans = 3;
  p.pixel_noise = 0.0;
  p.miss_probability = 0.0;
  p.false_blob_probability = 0.0;
  p.delay_mean = 0.01;
  p.peak_probability = 0.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sm::ColourBlobDetector detector({});
  sm::FaceLocaliser localiser(camera_of(p), model_of(p));
  int localised = 0;
  std::vector<double> near_phi, far_phi;
  for (int trial = 0; trial < 60; ++trial) {
    const double distance = 0.35 + 0.6 * (u(rng) + 1) / 2;
    p.start = {-distance, 0.15 * u(rng), 0.3 * u(rng)};
    tb::DeterministicClock clock;
    tb::CanTable world(clock, p);
    // Look at the middle can.
    const auto mid = world.can_location(1);
    Eigen::VectorXd neck(2);
    neck << std::atan2(0.48 - mid[2], mid[0]), mid[1];
    world.neck().command_positions(neck);
    clock.advance(1.0);
    sm::robot::Frame frame;
    ASSERT_TRUE(world.camera().grab_into(frame));
    world.neck().read_positions(neck);
    const Eigen::Vector2d q(neck[0], neck[1]);
    const std::size_t n = detector.detect(frame.image, q);
    for (std::size_t b = 0; b < n; ++b) {
      const std::optional<int> can = world.can_at(detector.blob(b).centroid);
      if (!can || detector.touches_border(b)) continue;
      const std::optional<sm::FaceTrapezoid> t = detector.face(b);
      ASSERT_TRUE(t);
      const std::optional<sm::EgoLocation> z = localiser.localise(*t, q);
      ASSERT_TRUE(z) << "trial " << trial << " blob " << b;
      const auto truth = world.can_location(*can);
      SCOPED_TRACE(::testing::Message() << "trial " << trial << " can " << *can << " at " << truth[0] << " m");
      // Within a few mm at the goal's distance, a cm at 1 m (one pixel is ~3.5 mm there).
      EXPECT_NEAR(z->rho, truth[0], 0.004 + 0.01 * (truth[0] - 0.3));
      EXPECT_NEAR(z->theta, truth[1], 0.003);
      const double phi_error = std::abs(std::remainder(z->phi - truth[3], 2 * kPi));
      EXPECT_LT(phi_error, 0.1 + 0.4 * (truth[0] - 0.35));  // the face's yaw is the weak component far away
      (truth[0] < 0.5 ? near_phi : far_phi).push_back(phi_error);
      ++localised;
    }
  }
  // Near the goal's distance the yaw is within the stop rule's 0.1 rad by far.
  std::sort(near_phi.begin(), near_phi.end());
  std::sort(far_phi.begin(), far_phi.end());
  ASSERT_GT(near_phi.size(), 20u);
  ASSERT_GT(far_phi.size(), 20u);
  EXPECT_LT(near_phi[near_phi.size() / 2], 0.01);
  EXPECT_LT(near_phi[near_phi.size() * 95 / 100], 0.05);
  EXPECT_LT(far_phi[far_phi.size() / 2], 0.06);
  EXPECT_GT(localised, 80);
}

TEST(FaceLocaliser, MaskPathEqualsTheColumnPathAndRejectsDegenerateBlobs) {
  const sm::NeckCamera cam;
  sm::FaceLocaliser localiser(cam, {});
  cv::Mat mask(240, 320, CV_8UC1, cv::Scalar(0));
  const std::vector<cv::Point> quad{{140, 60}, {182, 63}, {181, 150}, {141, 146}};
  cv::fillConvexPoly(mask, quad, cv::Scalar(255));
  const std::optional<sm::FaceTrapezoid> whole = localiser.fit(mask);
  const cv::Rect roi(120, 40, 100, 140);
  const std::optional<sm::FaceTrapezoid> view = localiser.fit(mask(roi), roi.tl());
  ASSERT_TRUE(whole && view);
  EXPECT_NEAR(whole->top_left.x, view->top_left.x, 1e-12);
  EXPECT_NEAR(whole->bottom_right.y, view->bottom_right.y, 1e-12);
  // A face seen 0.4 m ahead at the camera's pitch gives a location; a sliver of 3 × 100 px does not
  // match a 6 cm face.
  const Eigen::Vector2d neck(0.35, 0.0);
  EXPECT_TRUE(localiser.localise(*whole, neck).has_value());
  cv::Mat sliver(240, 320, CV_8UC1, cv::Scalar(0));
  sliver(cv::Rect(160, 60, 3, 100)).setTo(255);
  EXPECT_FALSE(localiser.localise(sliver, {0, 0}, neck).has_value());
  // Looking up at the sky: the rays never meet the face's planes in front of the camera.
  EXPECT_FALSE(localiser.localise(*whole, Eigen::Vector2d(-1.2, 0.0)).has_value());
}

TEST(FaceLocaliser, BadInputThrows) {
  sm::FaceModel m;
  m.width = 0.0;
  SM_EXPECT_INVALID(sm::FaceLocaliser(sm::NeckCamera(), m), "FaceModel::validate", "width");
  sm::FaceLocaliser localiser(sm::NeckCamera(), {});
  SM_EXPECT_INVALID((void)localiser.fit(cv::Mat()), "FaceLocaliser::fit", "mask");
  SM_EXPECT_INVALID((void)localiser.fit(cv::Mat(4, 4, CV_16UC1)), "FaceLocaliser::fit", "mask", "CV_8UC1");
  SM_EXPECT_INVALID((void)localiser.fit(cv::Mat(4, 4, CV_8UC1), cv::Point(0, 20000000)), "FaceLocaliser::fit", "offset");
  SM_EXPECT_INVALID((void)sm::FaceLocaliser::fit_extents(nullptr, nullptr, 0, 3, nullptr, nullptr, 0, 0), "FaceLocaliser::fit_extents", "top, bottom");
  SM_EXPECT_INVALID((void)sm::FaceLocaliser::fit_extents(nullptr, nullptr, 0, 0, nullptr, nullptr, 0, 2), "FaceLocaliser::fit_extents", "left, right");
  SM_EXPECT_INVALID((void)sm::FaceLocaliser::fit_extents(nullptr, nullptr, 0, -1, nullptr, nullptr, 0, 0), "FaceLocaliser::fit_extents", "n_cols");
  sm::FaceTrapezoid t;
  t.top_left.x = std::nan("");
  SM_EXPECT_INVALID((void)localiser.localise(t, Eigen::Vector2d::Zero()), "FaceLocaliser::localise", "trapezoid");
}
