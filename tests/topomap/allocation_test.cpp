// ssd(), localize() and ValleyDetector::push() — the per-frame calls of navigation — allocate
// nothing. Counted by the heap-allocation counter (support/allocation_counter.cpp).
#include "allocation_counter.hpp"

#include <sensorimotor/topomap.hpp>

#include <gtest/gtest.h>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;

TEST(TopomapAllocation, SsdLocalizeAndValleyAllocateNothing) {
  topo::TopologicalMap map({166, 166});
  cv::RNG rng(3);
  for (int i = 0; i < 16; ++i) {
    cv::Mat m(166, 166, CV_8UC1);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    map.add_node(m);
  }
  const cv::Mat live = map.node(5).image.clone();
  topo::ValleyDetector valley;
  double total = 0.0;
  int node = 0;
  const std::size_t before = sm::test::allocation_count();
  for (int n = 0; n < 20; ++n) {
    total += topo::ssd(live, map.node(n % 16).image, n % 2 == 0);
    node += topo::localize(map, live, true).value().node;
    valley.push(total);
  }
  EXPECT_EQ(sm::test::allocation_count() - before, 0u);
  EXPECT_EQ(node, 5 * 20);
  EXPECT_GT(total, 0.0);
}

// The compass's per-frame calls: unwrap() into a strip of its size, rotation() and
// displacement(), the first calls included (the cost scratch is sized at construction).
TEST(TopomapAllocation, CompassUnwrapRotationAndDisplacementAllocateNothing) {
  topo::PanoramicCompass compass(topo::PanoramicCompass::Params{});
  cv::Mat image(166, 166, CV_8UC1);
  cv::RNG rng(4);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat reference = compass.unwrap(image);
  cv::Mat strip;
  compass.unwrap(image, strip);
  const std::size_t before = sm::test::allocation_count();
  double angles = 0.0;
  int readings = 0;
  for (int n = 0; n < 5; ++n) {
    compass.unwrap(image, strip);
    angles += compass.displacement(strip, reference, 0.0).has_value() ? 0.0 : 1.0;
    angles += compass.rotation(strip, reference).value().angle;
    readings += compass.displacement(strip, reference, 0.0).has_value();
  }
  EXPECT_EQ(sm::test::allocation_count() - before, 0u);
  EXPECT_EQ(angles, 0.0);
  EXPECT_EQ(readings, 5);
}
