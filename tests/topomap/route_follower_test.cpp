// topomap: the route follower on a chain of uniform-grey places, where the SSD of a live grey
// level x to a place of grey g is (x − g)² / 255² (the switches are known in closed form); the
// valley rule's prime and max_minimum; re-localisation when lost; the compass against
// images rotated by a known angle (cv::warpAffine) and against the rendered arena (a robot
// turned by δ); bad input.
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/topomap.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Mat grey(int level) { return cv::Mat(8, 8, CV_8UC1, cv::Scalar(level)); }

// Places of grey 20, 120, 220 linked 0 → 1 → 2 with words 5 and 6, duals 7 and 8 backwards.
topo::TopologicalMap chain() {
  topo::TopologicalMap map({8, 8});
  for (int g : {20, 120, 220}) map.add_node(grey(g));
  map.add_link(0, 1, 5, 7);
  map.add_link(1, 2, 6, 8);
  return map;
}

topo::RouteFollower::Params plain() {
  topo::RouteFollower::Params p;
  p.remove_mean = false;  // uniform images differ only in their means
  p.valley.depth = 0.01;
  p.valley.rise = 0.0001;
  p.valley.persistence = 1;
  p.lost_ssd = 0.05;  // half-way between places is 0.038
  p.relocalize_ssd = 0.01;
  p.lost_frames = 3;
  return p;
}

}  // namespace

// A robot whose grey level rises 5 a frame from 20 runs word 5, then word 6 once past grey 120,
// then arrives once past 220. With rise 0.0001 (6.5 grey² of (x − g)²) and persistence 1, the
// switch comes on the first frame past the place: x = 125 (25 > 6.5), then x = 225.
TEST(RouteFollower, RunsEachLinksWordUntilItsValleyIsPassed) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  ASSERT_EQ(f.start(0, 2), topo::Plan::Status::ok);
  EXPECT_EQ(f.step().word, 5);
  int switched_at = -1, arrived_at = -1;
  for (int x = 20; x <= 255 && arrived_at < 0; x += 5) {
    const topo::RouteFollower::Step& s = f.update(grey(x));
    if (s.status == topo::RouteFollower::Status::arrived) {
      arrived_at = x;
      EXPECT_FALSE(s.word.has_value());
      EXPECT_EQ(s.node, 2);
    } else {
      ASSERT_EQ(s.status, topo::RouteFollower::Status::following) << x;
      if (switched_at < 0 && s.word == 6) {
        switched_at = x;
        EXPECT_EQ(s.node, 1);
        EXPECT_EQ(s.next, 2);
      }
      if (switched_at < 0) {
        EXPECT_EQ(s.word, 5) << x;
      }
    }
  }
  EXPECT_EQ(switched_at, 125);
  EXPECT_EQ(arrived_at, 225);
}

// Backwards the route runs the dual words 8 then 7.
TEST(RouteFollower, RunsLinksBackwardsWithTheirDualWords) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  ASSERT_EQ(f.start(2, 0), topo::Plan::Status::ok);
  std::vector<int> words;
  for (int x = 220; x >= 0; x -= 5) {
    const topo::RouteFollower::Step& s = f.update(grey(x));
    if (s.word && (words.empty() || words.back() != *s.word)) words.push_back(*s.word);
    if (s.status == topo::RouteFollower::Status::arrived) break;
  }
  EXPECT_EQ(words, (std::vector<int>{8, 7}));
  EXPECT_EQ(f.step().status, topo::RouteFollower::Status::arrived);
}

// A robot that sets out already at the next place (a short link entered late) still passes
// it: the valley is primed with ssd(I_a, I_b).
TEST(RouteFollower, ALinkEnteredInsideItsValleyIsStillPassed) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  ASSERT_EQ(f.start(1, 2), topo::Plan::Status::ok);
  EXPECT_EQ(f.update(grey(220)).status, topo::RouteFollower::Status::following);
  EXPECT_EQ(f.update(grey(225)).status, topo::RouteFollower::Status::arrived);
  // Without the prime the same values never show a descent.
  topo::ValleyDetector v(plain().valley);
  EXPECT_FALSE(v.push(0.0));
  EXPECT_FALSE(v.push(25.0 / (255.0 * 255.0)));
}

TEST(RouteFollower, UnreachableGoalsAreAStatusAndStartingAtTheGoalArrives) {
  topo::TopologicalMap map = chain();
  map.add_node(grey(250));  // node 3, not linked
  topo::RouteFollower f(map, plain());
  EXPECT_EQ(f.start(0, 3), topo::Plan::Status::unreachable);
  EXPECT_EQ(f.update(grey(20)).status, topo::RouteFollower::Status::idle);
  EXPECT_EQ(f.start(1, 1), topo::Plan::Status::ok);
  EXPECT_EQ(f.step().status, topo::RouteFollower::Status::arrived);
  EXPECT_EQ(f.update(grey(10)).status, topo::RouteFollower::Status::arrived);
}

// Far from both ends for lost_frames frames: lost (no word); an image near node 2 then
// re-localises there, and the route from 2 to the goal 0 runs the dual word 8.
TEST(RouteFollower, GetsLostAndRelocalisesAtTheNodeItSees) {
  topo::TopologicalMap map = chain();
  topo::RouteFollower::Params p = plain();
  p.lost_ssd = 0.02;
  topo::RouteFollower f(map, p);
  ASSERT_EQ(f.start(0, 1), topo::Plan::Status::ok);
  // Grey 70 is 0.038 from both ends (> lost_ssd 0.02), and 0.35 from node 2.
  EXPECT_EQ(f.update(grey(70)).status, topo::RouteFollower::Status::following);
  EXPECT_EQ(f.update(grey(70)).status, topo::RouteFollower::Status::following);
  const topo::RouteFollower::Step& lost = f.update(grey(70));
  EXPECT_EQ(lost.status, topo::RouteFollower::Status::lost);
  EXPECT_FALSE(lost.word.has_value());
  // Grey 75 is 0.031 from node 1, above relocalize_ssd 0.01: still lost.
  EXPECT_EQ(f.update(grey(75)).status, topo::RouteFollower::Status::lost);
  ASSERT_EQ(f.start(2, 0), topo::Plan::Status::ok);
  f.update(grey(70));
  f.update(grey(70));
  ASSERT_EQ(f.update(grey(70)).status, topo::RouteFollower::Status::lost);
  const topo::RouteFollower::Step& found = f.update(grey(218));
  EXPECT_EQ(found.status, topo::RouteFollower::Status::relocalized);
  EXPECT_EQ(found.node, 2);
  EXPECT_EQ(found.word, 8);
  EXPECT_EQ(found.relocalizations, 1);
  EXPECT_EQ(f.update(grey(215)).status, topo::RouteFollower::Status::following);
}

// The next place missed: the SSD to it bottoms out above max_minimum and rises by miss_rise.
TEST(RouteFollower, AMissedNodeCountsAsLost) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower::Params p = plain();
  p.valley.max_minimum = 0.001;  // within 8 grey levels
  p.miss_rise = 0.005;
  p.lost_ssd = 1.0;  // never far from both ends
  topo::RouteFollower f(map, p);
  ASSERT_EQ(f.start(0, 1), topo::Plan::Status::ok);
  // The robot comes within 30 grey of node 1 (0.0138 > max_minimum) and turns back.
  topo::RouteFollower::Status last = topo::RouteFollower::Status::following;
  int lost_at = -1;
  const std::vector<int> path{20, 40, 60, 80, 90, 80, 70, 60, 50};
  for (std::size_t i = 0; i < path.size() && lost_at < 0; ++i) {
    last = f.update(grey(path[i])).status;
    if (last == topo::RouteFollower::Status::lost || last == topo::RouteFollower::Status::relocalized) lost_at = path[i];
  }
  // Missed once (120 − x)² > 30² + 0.005 · 255² = 1225: on the way back, x = 80 (1600).
  EXPECT_EQ(lost_at, 80);
}

TEST(RouteFollower, AdvancePassesALinkWithoutAValley) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  ASSERT_EQ(f.start(0, 2), topo::Plan::Status::ok);
  EXPECT_EQ(f.advance().word, 6);
  EXPECT_EQ(f.step().node, 1);
  EXPECT_EQ(f.advance().status, topo::RouteFollower::Status::arrived);
  EXPECT_EQ(f.advance().status, topo::RouteFollower::Status::arrived);
}

TEST(RouteFollower, CallerDistancesReplaceTheSsd) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  ASSERT_EQ(f.start(0, 1), topo::Plan::Status::ok);
  // The image says nothing; the distances do: down to 0, then up.
  for (double d : {0.2, 0.1, 0.0}) EXPECT_EQ(f.update(grey(0), 0.0, d).status, topo::RouteFollower::Status::following);
  EXPECT_EQ(f.update(grey(0), 0.0, 0.01).status, topo::RouteFollower::Status::arrived);
}

TEST(RouteFollower, BadInput) {
  const topo::TopologicalMap map = chain();
  topo::RouteFollower f(map, plain());
  sm::test::expect_invalid_argument([&] { (void)f.start(0, 3); }, {"RouteFollower::start", "goal"}, "unknown goal");
  sm::test::expect_invalid_argument([&] { (void)f.start(-1, 1); }, {"RouteFollower::start", "from"}, "unknown start");
  ASSERT_EQ(f.start(0, 2), topo::Plan::Status::ok);
  sm::test::expect_invalid_argument([&] { (void)f.update(cv::Mat(9, 8, CV_8UC1)); }, {"RouteFollower::update", "image"}, "size");
  sm::test::expect_invalid_argument([&] { (void)f.update(cv::Mat(8, 8, CV_8UC3)); }, {"RouteFollower::update", "image"}, "type");
  sm::test::expect_invalid_argument([&] { (void)f.update(grey(0), std::nan(""), 0.0); }, {"RouteFollower::update", "ssd_node"}, "NaN");
  sm::test::expect_invalid_argument([&] { (void)f.update(grey(0), 0.0, -1.0); }, {"RouteFollower::update", "ssd_next"}, "negative");
  topo::RouteFollower::Params p = plain();
  p.lost_ssd = 0.0;
  sm::test::expect_invalid_argument([&] { topo::RouteFollower(map, p); }, {"RouteFollower::Params::validate", "lost_ssd"}, "lost_ssd");
  p = plain();
  p.miss_rise = -1.0;
  sm::test::expect_invalid_argument([&] { topo::RouteFollower(map, p); }, {"RouteFollower::Params::validate", "miss_rise"}, "miss_rise");
  p = plain();
  p.valley.max_minimum = std::nan("");
  sm::test::expect_invalid_argument([&] { topo::RouteFollower(map, p); }, {"ValleyDetector::Params::validate", "max_minimum"}, "NaN");
}

TEST(ValleyDetector, MaxMinimumIgnoresWanderingsFarFromEveryPlace) {
  topo::ValleyDetector::Params p;
  p.depth = 0.0003;
  p.rise = 0.0001;
  p.persistence = 1;
  p.max_minimum = 0.002;
  // A saturated SSD wandering by ±0.0005 around 0.005: the plain rule sees valleys in it.
  const std::vector<double> wander{0.0055, 0.0050, 0.0045, 0.0050, 0.0055, 0.0048, 0.0044, 0.0052};
  topo::ValleyDetector with(p);
  p.max_minimum = std::numeric_limits<double>::infinity();
  topo::ValleyDetector without(p);
  bool fired_without = false;
  for (double d : wander) {
    EXPECT_FALSE(with.push(d));
    fired_without = without.push(d) || fired_without;
  }
  EXPECT_TRUE(fired_without);
  // A true valley down to 0.0004 fires.
  for (double d : {0.004, 0.002, 0.0004}) EXPECT_FALSE(with.push(d));
  EXPECT_TRUE(with.push(0.0008));
  sm::test::expect_invalid_argument([&] { with.prime(std::nan("")); }, {"ValleyDetector::prime", "value"}, "NaN");
}

// A short link, or a place passed to the side: the SSD comes down from 0.0009 to 0.0007 only
// (shallower than depth 0.0003) and rises again. Without shallow_rise the place is never
// passed; with shallow_rise 0.0004 it is passed on the first sample above 0.0007 + 0.0004 (and
// not on the samples between rise and shallow_rise); a minimum above max_minimum is not.
TEST(ValleyDetector, ShallowRisePassesAMinimumShallowerThanDepth) {
  topo::ValleyDetector::Params p;
  p.depth = 0.0003;
  p.rise = 0.00005;
  p.persistence = 1;
  p.max_minimum = 0.002;
  topo::ValleyDetector plain(p);
  p.shallow_rise = 0.0004;
  topo::ValleyDetector shallow(p);
  const std::vector<double> ssd{0.0009, 0.0008, 0.0007, 0.0008, 0.0009, 0.00105, 0.0012, 0.0016, 0.0020, 0.0030};
  std::vector<bool> fired;
  for (double d : ssd) {
    EXPECT_FALSE(plain.push(d)) << d;
    fired.push_back(shallow.push(d));
  }
  EXPECT_EQ(fired, (std::vector<bool>{false, false, false, false, false, false, true, true, true, true}));
  topo::ValleyDetector far(p);
  for (double d : {0.0030, 0.0025, 0.0028, 0.0031, 0.0036}) EXPECT_FALSE(far.push(d)) << d;
  p.shallow_rise = 0.00001;  // below rise
  sm::test::expect_invalid_argument([&] { topo::ValleyDetector{p}; }, {"ValleyDetector::Params::validate", "shallow_rise"}, "rise");
}

// The strip is S(r_i, φ_j) = I(c + r_i (cos φ_j, sin φ_j)), bilinear, 0 outside the image:
// against cv::remap of the same points (which quantises them to 1/32 px and rounds to a grey
// level), within one grey level on a smooth image, for a ring inside the image and one that
// leaves it (r_max past the border).
TEST(PanoramicCompass, UnwrapSamplesTheRingsAsCvRemap) {
  cv::Mat image(120, 100, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(), 3.0);
  for (const double r_max : {40.0, 70.0}) {
    topo::PanoramicCompass::Params p;
    p.image_size = image.size();
    p.centre = {47.3, 61.8};
    p.r_min = 6.5;
    p.r_max = r_max;
    p.rings = 9;
    p.bins = 200;
    topo::PanoramicCompass compass(p);
    const cv::Mat strip = compass.unwrap(image);
    ASSERT_EQ(strip.type(), CV_32FC1);
    ASSERT_EQ(strip.size(), cv::Size(200, 9));
    cv::Mat map_x(9, 200, CV_32FC1), map_y(9, 200, CV_32FC1);
    for (int i = 0; i < 9; ++i) {
      const double r = p.r_min + (p.r_max - p.r_min) * i / 8.0;
      for (int j = 0; j < 200; ++j) {
        map_x.at<float>(i, j) = static_cast<float>(p.centre.x + r * std::cos(2.0 * kPi * j / 200));
        map_y.at<float>(i, j) = static_cast<float>(p.centre.y + r * std::sin(2.0 * kPi * j / 200));
      }
    }
    cv::Mat theirs;
    cv::remap(image, theirs, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    int outside = 0, compared = 0;
    double worst = 0.0;
    for (int i = 0; i < 9; ++i) {
      for (int j = 0; j < 200; ++j) {
        const double x = map_x.at<float>(i, j), y = map_y.at<float>(i, j);
        if (x <= -1.0 || y <= -1.0 || x >= image.cols || y >= image.rows) {
          ++outside;
          EXPECT_EQ(strip.at<float>(i, j), 0.0f) << i << ", " << j;
        } else if (x >= 0.0 && y >= 0.0 && x <= image.cols - 1.0 && y <= image.rows - 1.0) {
          ++compared;
          worst = std::max(worst, std::abs(strip.at<float>(i, j) - theirs.at<unsigned char>(i, j)) * 1.0);
        }
      }
    }
    EXPECT_LE(worst, 1.0) << r_max;
    EXPECT_GT(compared, 1000) << r_max;
    if (r_max > 60.0) {
      EXPECT_GT(outside, 50);
    }
  }
}

// A textured disc rotated by β about the centre (clockwise as displayed: +φ) reads α = β.
TEST(PanoramicCompass, RecoversAKnownRotationOfTheImage) {
  cv::Mat image(120, 120, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(), 2.0);
  topo::PanoramicCompass::Params p;
  p.image_size = image.size();
  p.centre = {60.0, 60.0};
  p.r_min = 10.0;
  p.r_max = 50.0;
  topo::PanoramicCompass compass(p);
  const cv::Mat reference = compass.unwrap(image);
  for (double beta_deg : {-25.0, -7.3, -0.4, 0.0, 2.6, 11.0, 30.0}) {
    cv::Mat rotated;
    // getRotationMatrix2D turns counter-clockwise as displayed for a positive angle.
    cv::warpAffine(image, rotated, cv::getRotationMatrix2D(cv::Point2f(60.0f, 60.0f), -beta_deg, 1.0), image.size(), cv::INTER_LINEAR);
    const std::optional<topo::CompassReading> r = compass.rotation(compass.unwrap(rotated), reference);
    ASSERT_TRUE(r.has_value()) << beta_deg;
    EXPECT_NEAR(r->angle * 180.0 / kPi, beta_deg, 0.25) << beta_deg;
    EXPECT_LE(r->ssd, r->unshifted_ssd + 1e-12);
  }
  // One bright bearing, φ = 0 (a Gaussian of 15° in φ), seen turned by 60°: the cost falls
  // all the way to the end of the ±34° range, so the rotation is beyond it: no answer.
  cv::Mat beacon(120, 120, CV_8UC1), turned(120, 120, CV_8UC1);
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 120; ++x) {
      const double phi = std::atan2(y - 60.0, x - 60.0);
      const auto lobe = [](double d) {
        const double w = std::remainder(d, 2.0 * kPi);
        return static_cast<unsigned char>(std::lround(255.0 * std::exp(-w * w / (2.0 * 0.26 * 0.26))));
      };
      beacon.at<unsigned char>(y, x) = lobe(phi);
      turned.at<unsigned char>(y, x) = lobe(phi - 60.0 * kPi / 180.0);
    }
  }
  const cv::Mat beacon_strip = compass.unwrap(beacon);
  EXPECT_FALSE(compass.rotation(compass.unwrap(turned), beacon_strip).has_value());
  const std::optional<topo::CompassReading> same = compass.rotation(beacon_strip, beacon_strip);
  ASSERT_TRUE(same.has_value());
  EXPECT_NEAR(same->angle, 0.0, 1e-9);
}

// The testbed's camera: a robot turned counter-clockwise by δ sees its image turned by α = −δ
// (the heading_sign of −1 example 07 gives the navigator).
TEST(PanoramicCompass, ARobotTurnedByDeltaReadsMinusDeltaInTheArena) {
  const tb::OmniArena arena(tb::OmniArena::small());
  topo::PanoramicCompass::Params p;
  p.image_size = arena.params().image_size;
  p.centre = {arena.camera().params().cx, arena.camera().params().cy};
  p.r_min = arena.camera().params().ring_inner + 4.0;
  p.r_max = arena.camera().params().ring_outer - 4.0;
  topo::PanoramicCompass compass(p);
  const tb::GroundPose pose{4.0, 3.0, 0.3};
  cv::Mat a, b;
  cv::GaussianBlur(arena.render(pose, {}, 1), a, cv::Size(), 4.0);
  const cv::Mat reference = compass.unwrap(a);
  for (double delta_deg : {-20.0, -3.0, 1.0, 10.0}) {
    tb::GroundPose turned = pose;
    turned.theta += delta_deg * kPi / 180.0;
    cv::GaussianBlur(arena.render(turned, {}, 2), b, cv::Size(), 4.0);
    const std::optional<topo::CompassReading> r = compass.rotation(compass.unwrap(b), reference);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->angle * 180.0 / kPi, -delta_deg, 0.3) << delta_deg;
  }
}

TEST(PanoramicCompass, BadInput) {
  topo::PanoramicCompass::Params p;
  topo::PanoramicCompass compass(p);
  sm::test::expect_invalid_argument([&] { (void)compass.unwrap(cv::Mat(10, 10, CV_8UC1)); }, {"PanoramicCompass::unwrap", "image"}, "size");
  const cv::Mat strip = compass.unwrap(cv::Mat(166, 166, CV_8UC1, cv::Scalar(9)));
  sm::test::expect_invalid_argument([&] { (void)compass.rotation(strip, cv::Mat(3, 3, CV_32FC1)); }, {"PanoramicCompass::rotation", "reference"}, "size");
  sm::test::expect_invalid_argument([&] { (void)compass.rotation(cv::Mat(), strip); }, {"PanoramicCompass::rotation", "live"}, "empty");
  p.r_max = p.r_min;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "r_max"}, "r_max");
  p = topo::PanoramicCompass::Params{};
  p.bins = 4;
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "bins"}, "bins");
  p = topo::PanoramicCompass::Params{};
  p.centre.x = std::nan("");
  sm::test::expect_invalid_argument([&] { topo::PanoramicCompass{p}; }, {"PanoramicCompass::Params::validate", "centre.x"}, "NaN");
}
