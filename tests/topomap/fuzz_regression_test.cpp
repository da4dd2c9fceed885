// Regression tests of what tests/fuzz found in the topomap module (docs/fuzzing.md).

#include <sensorimotor/core/error.hpp>
#include <sensorimotor/topomap.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace topo = sensorimotor::topomap;

// fuzz_map_builder (finding 58): with change_persistence 1 a motion change puts its node at the
// frame where the new word's run began, the current one; finish() then added a second node "at"
// that same frame (node_frames() 2, 2), a link of no length between two images of one place.
TEST(FuzzRegression, FinishAddsNoNodeAtTheFrameOfTheLastNode) {
  topo::MapBuilder::Params p;
  p.ssd_threshold = 1.0;  // rule (i) never fires
  p.change_persistence = 1;
  topo::MapBuilder builder(cv::Size(4, 4), std::vector<std::optional<int>>(2), p);
  const cv::Mat a(4, 4, CV_8UC1, cv::Scalar(10)), b(4, 4, CV_8UC1, cv::Scalar(20)), c(4, 4, CV_8UC1, cv::Scalar(30));
  EXPECT_EQ(builder.observe(a, std::nullopt), 0);
  EXPECT_EQ(builder.observe(b, 0), std::nullopt);
  EXPECT_EQ(builder.observe(c, 1), 1);  // word 1 after word 0: the node holds c, frame 2
  ASSERT_EQ(builder.node_frames(), (std::vector<long long>{0, 2}));
  EXPECT_EQ(builder.finish(c), std::nullopt);
  EXPECT_EQ(builder.map().size(), 2);
  EXPECT_EQ(builder.node_frames(), (std::vector<long long>{0, 2}));
  // One more frame of word 1: the run now ends past the node, and finish() adds one.
  EXPECT_EQ(builder.observe(a, 1), std::nullopt);
  EXPECT_EQ(builder.finish(a), 2);
  EXPECT_EQ(builder.node_frames(), (std::vector<long long>{0, 2, 3}));
}

// fuzz_panoramic_compass (finding 59): rotation() took strips of any values; one value of 3e4
// gave ssd 412 and unshifted_ssd 415 (documented in [0, 1]), one of 1e30 or NaN no reading at
// all (the costs cancelled to 0 or were NaN). Strips come from unwrap(), whose values are grey
// levels: others are refused.
TEST(FuzzRegression, CompassRotationRefusesStripsOutsideTheGreyLevels) {
  topo::PanoramicCompass::Params p;
  p.image_size = cv::Size(16, 16);
  p.centre = cv::Point2d(8.0, 8.0);
  p.r_min = 2.0;
  p.r_max = 7.0;
  p.rings = 2;
  p.bins = 16;
  topo::PanoramicCompass compass(p);
  cv::Mat image(16, 16, CV_8UC1);
  cv::randu(image, 0, 256);
  const cv::Mat reference = compass.unwrap(image);
  ASSERT_TRUE(compass.rotation(reference, reference).has_value());
  for (const float bad : {3e4f, 1e30f, -1.0f, 255.5f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    cv::Mat live = reference.clone();
    live.at<float>(1, 3) = bad;
    try {
      (void)compass.rotation(live, reference);
      ADD_FAILURE() << "rotation() accepted a strip holding " << bad;
    } catch (const sensorimotor::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("PanoramicCompass::rotation: live must hold grey levels"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)compass.rotation(reference, live), sensorimotor::InvalidArgument);
  }
}
