// topomap: the route follower on a chain of uniform-grey places, where the SSD of a live grey
// level x to a place of grey g is (x − g)² / 255² (the switches are known in closed form); the
// valley rule's prime, max_minimum and shallow_rise; re-localisation when lost; bad input.
// The compass's tests are in compass_test.cpp.
#include <sensorimotor/topomap.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;

namespace {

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
  // A NaN rise is reported as rise, not as the shallow_rise compared with it.
  p.rise = std::numeric_limits<double>::quiet_NaN();
  sm::test::expect_invalid_argument([&] { topo::ValleyDetector{p}; }, {"ValleyDetector::Params::validate", "rise"}, "nan");
  try {
    topo::ValleyDetector{p};
  } catch (const sm::InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).find("shallow_rise"), std::string::npos) << e.what();
  }
}
