// MapBuilder (003 §4): nodes by the SSD rule checked frame by frame against a brute-force SSD,
// nodes at abrupt motion changes, the link's majority word, duals, outliers not voting, finish(),
// bad input.
#include <sensorimotor/topomap.hpp>
#include <sensorimotor/topomap/map_builder.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <optional>
#include <vector>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;

namespace {

// A 1-D world: frame t sees columns [t, t + 40) of a long random texture.
cv::Mat world_texture() {
  cv::Mat m(30, 600, CV_8UC1);
  cv::RNG rng(9);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  // Smooth, so that the SSD grows gradually with the shift.
  cv::GaussianBlur(m, m, cv::Size(0, 0), 4.0);
  cv::normalize(m, m, 0, 255, cv::NORM_MINMAX);
  return m;
}
cv::Mat view(const cv::Mat& world, int t) { return world(cv::Rect(t, 0, 40, 30)).clone(); }

// front = 0, back = 1, left turn = 2, right turn = 3.
const std::vector<std::optional<int>> kDuals{1, 0, 3, 2};

}  // namespace

TEST(MapBuilder, InsertsANodeExactlyWhenTheSsdToTheLastNodeExceedsTheThreshold) {
  const cv::Mat world = world_texture();
  topo::MapBuilder::Params p;
  p.ssd_threshold = 0.01;
  topo::MapBuilder b({40, 30}, kDuals, p);
  cv::Mat last;
  for (int t = 0; t < 300; ++t) {
    const cv::Mat img = view(world, t);
    const bool expected = t == 0 || topo::ssd(img, last, true) > 0.01;
    const std::optional<int> id = b.observe(img, 0);
    EXPECT_EQ(id.has_value(), expected) << t;
    if (id) last = img;
  }
  ASSERT_GT(b.map().size(), 10);
  EXPECT_LT(b.map().size(), 100);  // several frames between nodes: the threshold matters
  for (int i = 1; i < b.map().size(); ++i) {
    const std::optional<std::size_t> l = b.map().find_link(i - 1, i);
    ASSERT_TRUE(l.has_value());
    EXPECT_EQ(b.map().links()[*l].word, 0);
    const std::optional<std::size_t> back = b.map().find_link(i, i - 1);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(b.map().links()[*back].word, 1);
    EXPECT_TRUE(b.map().links()[*back].dual);
  }
}

TEST(MapBuilder, AbruptMotionChangeMakesANodeWithTheEarlierMajority) {
  const cv::Mat world = world_texture();
  topo::MapBuilder b({40, 30}, kDuals);  // threshold 0.02: the view below never changes
  const cv::Mat img = view(world, 0);
  EXPECT_EQ(b.observe(img, std::nullopt), 0);
  // 6 × front, one stray right turn, 2 outliers, then left turns: the node comes at the third left turn.
  for (int t = 0; t < 6; ++t) EXPECT_FALSE(b.observe(img, 0).has_value());
  EXPECT_FALSE(b.observe(img, 3).has_value());
  EXPECT_FALSE(b.observe(img, std::nullopt).has_value());
  EXPECT_FALSE(b.observe(img, std::nullopt).has_value());
  EXPECT_FALSE(b.observe(img, 2).has_value());
  EXPECT_FALSE(b.observe(img, 2).has_value());
  EXPECT_EQ(b.observe(img, 2), 1);
  EXPECT_EQ(b.map().links()[*b.map().find_link(0, 1)].word, 0);
  // The three left turns carry on into the next link: two more and a back make no change.
  EXPECT_FALSE(b.observe(img, 2).has_value());
  EXPECT_FALSE(b.observe(img, 1).has_value());
  EXPECT_EQ(b.finish(img), 2);
  EXPECT_EQ(b.map().links()[*b.map().find_link(1, 2)].word, 2);
  EXPECT_EQ(b.map().links()[*b.map().find_link(2, 1)].word, 3);
  EXPECT_FALSE(b.finish(img).has_value());  // nothing voted since
}

TEST(MapBuilder, NoNodeWithoutAVoteAndBadInput) {
  const cv::Mat world = world_texture();
  topo::MapBuilder b({40, 30}, {0, std::nullopt});
  EXPECT_EQ(b.observe(view(world, 0), std::nullopt), 0);
  for (int t = 1; t < 100; t += 10) EXPECT_FALSE(b.observe(view(world, t), std::nullopt).has_value()) << t;  // outliers only
  EXPECT_EQ(b.observe(view(world, 100), 1), 1);
  EXPECT_FALSE(b.map().find_link(1, 0).has_value());  // word 1 has no dual
  sm::test::expect_invalid_argument([&] { b.observe(view(world, 0), 2); }, {"MapBuilder::observe", "word"}, "unknown word");
  sm::test::expect_invalid_argument([&] { b.observe(cv::Mat(30, 41, CV_8UC1), 0); }, {"MapBuilder::observe", "image"}, "other size");
  sm::test::expect_invalid_argument([] { topo::MapBuilder({4, 4}, {}); }, {"MapBuilder", "duals"}, "no words");
  sm::test::expect_invalid_argument([] { topo::MapBuilder({4, 4}, {5}); }, {"MapBuilder", "duals[0]"}, "bad dual");
  topo::MapBuilder::Params p;
  p.ssd_threshold = 0.0;
  sm::test::expect_invalid_argument([&] { topo::MapBuilder({4, 4}, {0}, p); }, {"MapBuilder::Params::validate", "ssd_threshold"}, "threshold");
}
