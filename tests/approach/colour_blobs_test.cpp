// ColourBlobDetector: components against hand-drawn layouts (8-connectivity, minimum area,
// order, the kept number), features equal to blob_features() of each component's own mask,
// topology, border contact, face() against FaceLocaliser::fit of the component's mask, a kept
// copy surviving the next detect(), bad input.
#include <sensorimotor/approach/colour_blobs.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace sm = sensorimotor;

namespace {

const cv::Scalar kRed(40, 40, 200), kGrey(120, 120, 120);

cv::Mat scene() {
  cv::Mat img(120, 160, CV_8UC3, kGrey);
  cv::rectangle(img, cv::Rect(10, 10, 20, 30), kRed, cv::FILLED);                           // A, 600 px
  cv::ellipse(img, cv::Point(80, 60), cv::Size(15, 9), 30.0, 0, 360, kRed, cv::FILLED);     // B
  img(cv::Rect(120, 20, 10, 10)).setTo(kRed);                                               // C1 and C2 touch only at a corner:
  img(cv::Rect(130, 30, 10, 10)).setTo(kRed);                                               // one 8-connected blob of 200 px
  img(cv::Rect(150, 100, 3, 3)).setTo(kRed);                                                // 9 px: below min_area
  img(cv::Rect(0, 100, 12, 20)).setTo(cv::Scalar(40, 40, 150));                            // D, at the border, within tolerance
  return img;
}

}  // namespace

TEST(ColourBlobDetector, FindsTheComponentsWithTheirFeatures) {
  sm::ColourBlobDetector d({});
  const cv::Mat img = scene();
  const std::size_t n = d.detect(img, Eigen::Vector2d(0.1, -0.2));
  ASSERT_EQ(n, 4u);
  // Reference masks, one per component, and their features.
  cv::Mat salient;
  cv::inRange(img, cv::Scalar(0, 0, 150), cv::Scalar(90, 90, 250), salient);
  EXPECT_EQ(cv::countNonZero(salient != d.mask()), 0);
  cv::Mat labels;
  const int k = cv::connectedComponents(salient, labels, 8, CV_32S);
  std::vector<sm::BlobFeatures> ref;
  for (int l = 1; l < k; ++l) {
    const cv::Mat m = labels == l;
    if (cv::countNonZero(m) >= 25) ref.push_back(sm::blob_features(m, Eigen::Vector2d(0.1, -0.2)));
  }
  ASSERT_EQ(ref.size(), 4u);
  double previous = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const sm::BlobFeatures& b = d.blob(i);
    EXPECT_LE(b.area, previous);  // largest first
    previous = b.area;
    const sm::BlobFeatures* match = nullptr;
    for (const auto& r : ref) {
      if (std::hypot(r.centroid.x - b.centroid.x, r.centroid.y - b.centroid.y) < 1e-9) match = &r;
    }
    ASSERT_NE(match, nullptr);
    EXPECT_DOUBLE_EQ(b.area, match->area);
    EXPECT_NEAR(b.moments.m20, match->moments.m20, 1e-9 * match->moments.m20);
    EXPECT_NEAR(b.box.width, match->box.width, 1e-9);
    EXPECT_NEAR(b.box.height, match->box.height, 1e-9);
    EXPECT_NEAR(b.aspect, match->aspect, 1e-12);
    EXPECT_EQ(b.neck, Eigen::Vector2d(0.1, -0.2));
  }
  EXPECT_DOUBLE_EQ(d.blob(0).area, 600.0);
  EXPECT_DOUBLE_EQ(d.blob(2).area, 240.0);  // D
  EXPECT_DOUBLE_EQ(d.blob(3).area, 200.0);  // the corner-touching pair
  EXPECT_TRUE(d.touches_border(2));
  EXPECT_FALSE(d.touches_border(0));
  EXPECT_EQ(d.bounding_box(3), cv::Rect(120, 20, 20, 20));

  // max_blobs keeps the largest; min_area drops small ones.
  sm::ColourBlobDetector::Params p;
  p.max_blobs = 2;
  sm::ColourBlobDetector two(p);
  ASSERT_EQ(two.detect(img, Eigen::Vector2d::Zero()), 2u);
  EXPECT_DOUBLE_EQ(two.blob(0).area, 600.0);
  p.max_blobs = 16;
  p.min_area = 5;
  EXPECT_EQ(sm::ColourBlobDetector(p).detect(img, Eigen::Vector2d::Zero()), 5u);
}

TEST(ColourBlobDetector, TopologyAndFaceOfTheKeptSet) {
  cv::Mat img(120, 200, CV_8UC3, kGrey);
  for (int i = 0; i < 3; ++i) cv::rectangle(img, cv::Rect(40 + 45 * i, 40, 25, 40), kRed, cv::FILLED);
  sm::ColourBlobDetector d({});
  ASSERT_EQ(d.detect(img, Eigen::Vector2d::Zero()), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const sm::BlobFeatures& b = d.blob(i);
    const int column = static_cast<int>(std::lround((b.centroid.x - 52) / 45));
    const std::uint8_t expected = column == 0 ? sm::topology_right : column == 1 ? (sm::topology_left | sm::topology_right) : sm::topology_left;
    EXPECT_EQ(b.topology, expected) << i;
    // face() uses only the blob's own pixels: the same as fitting its mask alone.
    cv::Mat own(img.size(), CV_8UC1, cv::Scalar(0));
    own(d.bounding_box(i)).setTo(255);
    sm::FaceLocaliser localiser(sm::NeckCamera(), {});
    const std::optional<sm::FaceTrapezoid> a = d.face(i), r = localiser.fit(own);
    ASSERT_TRUE(a && r);
    EXPECT_EQ(a->top_left, r->top_left);
    EXPECT_EQ(a->bottom_right, r->bottom_right);
  }
}

TEST(ColourBlobDetector, KeptCopiesSurviveTheNextDetect) {
  sm::ColourBlobDetector d({});
  ASSERT_EQ(d.detect(scene(), Eigen::Vector2d::Zero()), 4u);
  const sm::BlobFeatures kept = d.blob(0);
  const sm::ColourBlobDetector copy = d;
  cv::Mat other(120, 160, CV_8UC3, kGrey);
  cv::circle(other, cv::Point(50, 50), 10, kRed, cv::FILLED);
  ASSERT_EQ(d.detect(other, Eigen::Vector2d::Zero()), 1u);
  EXPECT_DOUBLE_EQ(kept.area, 600.0);
  ASSERT_EQ(copy.count(), 4u);
  EXPECT_DOUBLE_EQ(copy.blob(0).area, 600.0);
  EXPECT_NE(cv::countNonZero(copy.mask() != d.mask()), 0);
}

TEST(ColourBlobDetector, BadInputThrows) {
  sm::ColourBlobDetector::Params p;
  p.tolerance = 300;
  SM_EXPECT_INVALID(sm::ColourBlobDetector{p}, "ColourBlobDetector::Params::validate", "tolerance");
  p = {};
  p.max_blobs = 0;
  SM_EXPECT_INVALID(sm::ColourBlobDetector{p}, "ColourBlobDetector::Params::validate", "max_blobs");
  sm::ColourBlobDetector d({});
  SM_EXPECT_INVALID(d.detect(cv::Mat(), Eigen::Vector2d::Zero()), "ColourBlobDetector::detect", "bgr");
  SM_EXPECT_INVALID(d.detect(cv::Mat(10, 10, CV_8UC1), Eigen::Vector2d::Zero()), "ColourBlobDetector::detect", "bgr", "CV_8UC3");
  SM_EXPECT_INVALID(d.detect(cv::Mat(10, 10, CV_8UC3), Eigen::Vector2d(0, std::nan(""))), "ColourBlobDetector::detect", "neck");
  SM_EXPECT_INVALID((void)d.blob(0), "ColourBlobDetector::blob", "i");
}
