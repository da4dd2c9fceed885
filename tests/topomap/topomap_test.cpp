// topomap: ssd against a naive double loop (plain and mean-removed, views), the map's nodes,
// links and duals, plan() against hand-made graphs and a brute-force shortest path, localize()
// against a brute-force scan, the valley rule on synthetic noisy SSD sequences (no premature and
// no missed switch), bad input.
#include <sensorimotor/topomap.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <vector>

namespace sm = sensorimotor;
namespace topo = sensorimotor::topomap;

namespace {

double naive_ssd(const cv::Mat& a, const cv::Mat& b, bool remove_mean) {
  double mean = 0.0;
  if (remove_mean) {
    for (int y = 0; y < a.rows; ++y) {
      for (int x = 0; x < a.cols; ++x) mean += static_cast<double>(a.at<uchar>(y, x)) - b.at<uchar>(y, x);
    }
    mean /= static_cast<double>(a.total());
  }
  double sum = 0.0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const double d = static_cast<double>(a.at<uchar>(y, x)) - b.at<uchar>(y, x) - mean;
      sum += d * d;
    }
  }
  return sum / (static_cast<double>(a.total()) * 255.0 * 255.0);
}

cv::Mat noise(cv::Size size, std::uint64_t seed) {
  cv::Mat m(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Breadth-first distances from `from` over the links, computed on an adjacency matrix.
std::vector<int> brute_distances(const topo::TopologicalMap& map, int from) {
  const int n = map.size();
  std::vector<std::vector<char>> adj(static_cast<std::size_t>(n), std::vector<char>(static_cast<std::size_t>(n), 0));
  for (const topo::Link& l : map.links()) adj[static_cast<std::size_t>(l.from)][static_cast<std::size_t>(l.to)] = 1;
  std::vector<int> d(static_cast<std::size_t>(n), -1);
  d[static_cast<std::size_t>(from)] = 0;
  for (int round = 0; round < n; ++round) {
    for (int a = 0; a < n; ++a) {
      if (d[static_cast<std::size_t>(a)] != round) continue;
      for (int b = 0; b < n; ++b) {
        if (adj[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] && d[static_cast<std::size_t>(b)] < 0) d[static_cast<std::size_t>(b)] = round + 1;
      }
    }
  }
  return d;
}

}  // namespace

TEST(Ssd, EqualsANaiveDoubleLoop) {
  for (const cv::Size size : {cv::Size(166, 166), cv::Size(1, 1), cv::Size(37, 5), cv::Size(1000, 3)}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const cv::Mat a = noise(size, seed), b = noise(size, seed + 10);
      EXPECT_NEAR(topo::ssd(a, b), naive_ssd(a, b, false), 1e-15) << size;
      EXPECT_NEAR(topo::ssd(a, b, true), naive_ssd(a, b, true), 1e-12) << size;
    }
  }
  // Extremes: all 0 against all 255 is 1; a uniform brightness change vanishes mean-removed.
  const cv::Mat black(20, 30, CV_8UC1, cv::Scalar(0)), white(20, 30, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(topo::ssd(black, white), 1.0);
  EXPECT_EQ(topo::ssd(black, white, true), 0.0);
  const cv::Mat a = noise({50, 40}, 4);
  cv::Mat brighter;
  cv::min(a, 200, brighter);
  cv::Mat lit = brighter + 30;
  EXPECT_GT(topo::ssd(brighter, lit), 0.01);
  EXPECT_NEAR(topo::ssd(brighter, lit, true), 0.0, 1e-15);
  EXPECT_EQ(topo::ssd(a, a), 0.0);
  // Non-contiguous views.
  const cv::Mat big = noise({200, 100}, 5), other = noise({200, 100}, 6);
  const cv::Mat va = big(cv::Rect(3, 7, 166, 80)), vb = other(cv::Rect(20, 1, 166, 80));
  EXPECT_NEAR(topo::ssd(va, vb), naive_ssd(va, vb, false), 1e-15);
}

TEST(TopologicalMap, NodesLinksAndDuals) {
  topo::TopologicalMap map({8, 6});
  cv::Mat img = noise({8, 6}, 1);
  EXPECT_EQ(map.add_node(img), 0);
  EXPECT_EQ(map.add_node(noise({8, 6}, 2)), 1);
  EXPECT_EQ(map.add_node(noise({8, 6}, 3)), 2);
  img.setTo(0);  // the node holds its own copy
  EXPECT_EQ(topo::ssd(map.node(0).image, noise({8, 6}, 1)), 0.0);
  const std::size_t l01 = map.add_link(0, 1, 7, 5);  // front, dual back
  EXPECT_EQ(map.links()[l01].word, 7);
  ASSERT_TRUE(map.find_link(1, 0).has_value());
  EXPECT_EQ(map.links()[*map.find_link(1, 0)].word, 5);
  EXPECT_TRUE(map.links()[*map.find_link(1, 0)].dual);
  map.add_link(1, 2, 3);  // no dual word: one way only
  EXPECT_FALSE(map.find_link(2, 1).has_value());
  // A learned link replaces a dual one, never the reverse.
  map.add_link(1, 0, 4, 9);
  EXPECT_EQ(map.links()[*map.find_link(1, 0)].word, 4);
  EXPECT_FALSE(map.links()[*map.find_link(1, 0)].dual);
  EXPECT_EQ(map.links()[*map.find_link(0, 1)].word, 7);
  EXPECT_EQ(map.links().size(), 3u);
  EXPECT_EQ(map.out_links(1).size(), 2u);
  const topo::TopologicalMap copy = map;
  map.add_node(noise({8, 6}, 4));
  EXPECT_EQ(copy.size(), 3);
  EXPECT_EQ(topo::ssd(copy.node(2).image, noise({8, 6}, 3)), 0.0);

  sm::test::expect_invalid_argument([&] { map.add_node(noise({6, 8}, 1)); }, {"TopologicalMap::add_node", "image"}, "other size");
  sm::test::expect_invalid_argument([&] { map.add_node(cv::Mat(6, 8, CV_8UC3)); }, {"TopologicalMap::add_node", "image"}, "other type");
  sm::test::expect_invalid_argument([&] { map.add_link(0, 9, 1); }, {"TopologicalMap::add_link", "to"}, "unknown to");
  sm::test::expect_invalid_argument([&] { map.add_link(-1, 1, 1); }, {"TopologicalMap::add_link", "from"}, "unknown from");
  sm::test::expect_invalid_argument([&] { map.add_link(1, 1, 1); }, {"TopologicalMap::add_link", "to"}, "self link");
  sm::test::expect_invalid_argument([&] { map.add_link(0, 1, -2); }, {"TopologicalMap::add_link", "word"}, "negative word");
  sm::test::expect_invalid_argument([&] { (void)map.node(4); }, {"TopologicalMap::node", "id"}, "unknown node");
  sm::test::expect_invalid_argument([] { topo::TopologicalMap({0, 5}); }, {"TopologicalMap", "image_size"}, "empty size");
}

TEST(Plan, HandMadeGraphs) {
  // 0 → 1 → 2 → 3, a shortcut 0 → 4 → 3, 5 isolated, 3 → 0 back.
  topo::TopologicalMap map({2, 2});
  for (int i = 0; i < 6; ++i) map.add_node(noise({2, 2}, static_cast<std::uint64_t>(i + 1)));
  map.add_link(0, 1, 10);
  map.add_link(1, 2, 11);
  map.add_link(2, 3, 12);
  map.add_link(0, 4, 13);
  map.add_link(4, 3, 14);
  map.add_link(3, 0, 15);
  const topo::Plan p = topo::plan(map, 0, 3);
  ASSERT_TRUE(p.reachable());
  EXPECT_EQ(p.nodes, (std::vector<int>{0, 4, 3}));
  ASSERT_EQ(p.links.size(), 2u);
  EXPECT_EQ(map.links()[p.links[0]].word, 13);
  EXPECT_EQ(map.links()[p.links[1]].word, 14);
  EXPECT_EQ(topo::plan(map, 2, 1).nodes, (std::vector<int>{2, 3, 0, 1}));
  const topo::Plan self = topo::plan(map, 2, 2);
  EXPECT_TRUE(self.reachable());
  EXPECT_EQ(self.nodes, (std::vector<int>{2}));
  EXPECT_TRUE(self.links.empty());
  const topo::Plan none = topo::plan(map, 0, 5);
  EXPECT_FALSE(none.reachable());
  EXPECT_EQ(none.status, topo::Plan::Status::unreachable);
  EXPECT_TRUE(none.nodes.empty());
  EXPECT_FALSE(topo::plan(map, 5, 0).reachable());
  // One-way: without duals 1 cannot go back to 0 except round the loop.
  EXPECT_EQ(topo::plan(map, 1, 0).nodes, (std::vector<int>{1, 2, 3, 0}));
  sm::test::expect_invalid_argument([&] { (void)topo::plan(map, 0, 6); }, {"topomap::plan", "to"}, "unknown goal");
  sm::test::expect_invalid_argument([&] { (void)topo::plan(map, -1, 0); }, {"topomap::plan", "from"}, "unknown start");
}

TEST(Plan, ShortestOnRandomGraphsAgainstBruteForce) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 20);
    topo::TopologicalMap map({1, 1});
    for (int i = 0; i < n; ++i) map.add_node(cv::Mat(1, 1, CV_8UC1, cv::Scalar(i)));
    const int links = static_cast<int>(rng() % static_cast<std::uint64_t>(2 * n));
    for (int l = 0; l < links; ++l) {
      const int a = static_cast<int>(rng() % static_cast<std::uint64_t>(n)), b = static_cast<int>(rng() % static_cast<std::uint64_t>(n));
      if (a != b) map.add_link(a, b, l, rng() % 2 ? std::optional<int>(l + 100) : std::nullopt);
    }
    for (int from = 0; from < n; ++from) {
      const std::vector<int> d = brute_distances(map, from);
      for (int to = 0; to < n; ++to) {
        const topo::Plan p = topo::plan(map, from, to);
        ASSERT_EQ(p.reachable(), d[static_cast<std::size_t>(to)] >= 0);
        if (!p.reachable()) continue;
        ASSERT_EQ(static_cast<int>(p.links.size()), d[static_cast<std::size_t>(to)]);
        ASSERT_EQ(p.nodes.front(), from);
        ASSERT_EQ(p.nodes.back(), to);
        for (std::size_t s = 0; s < p.links.size(); ++s) {
          EXPECT_EQ(map.links()[p.links[s]].from, p.nodes[s]);
          EXPECT_EQ(map.links()[p.links[s]].to, p.nodes[s + 1]);
        }
      }
    }
  }
}

TEST(Localize, PicksTheNearestNode) {
  topo::TopologicalMap map({40, 30});
  EXPECT_FALSE(topo::localize(map, noise({40, 30}, 1)).has_value());
  std::vector<cv::Mat> places;
  for (int i = 0; i < 12; ++i) {
    places.push_back(noise({40, 30}, static_cast<std::uint64_t>(100 + i)));
    map.add_node(places.back());
  }
  cv::RNG rng(7);
  for (int i = 0; i < 12; ++i) {
    // The place seen again with noise and a brightness change.
    cv::Mat n(30, 40, CV_16SC1);
    rng.fill(n, cv::RNG::NORMAL, 0, 20);
    cv::Mat seen;
    places[static_cast<std::size_t>(i)].convertTo(seen, CV_16SC1);
    seen = seen + n + 15;
    seen.convertTo(seen, CV_8UC1);
    const std::optional<topo::Localization> l = topo::localize(map, seen, true);
    ASSERT_TRUE(l.has_value());
    EXPECT_EQ(l->node, i);
    double best = std::numeric_limits<double>::infinity(), second = best;
    for (int k = 0; k < 12; ++k) {
      const double d = naive_ssd(seen, places[static_cast<std::size_t>(k)], true);
      if (d < best) {
        second = best;
        best = d;
      } else if (d < second) {
        second = d;
      }
    }
    EXPECT_NEAR(l->ssd, best, 1e-12);
    EXPECT_NEAR(l->second_ssd, second, 1e-12);
  }
  sm::test::expect_invalid_argument([&] { (void)topo::localize(map, noise({30, 40}, 1)); }, {"topomap::localize", "image"}, "other size");
}

// SSD to the next node as the robot drives past it: v(t) = base + slope |t − t0| + noise, its
// minimum at t0. The rule must not switch before t0 and must switch within a few frames after.
TEST(ValleyDetector, NoPrematureAndNoMissedSwitchOnNoisySequences) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  int switched = 0;
  int total = 0;
  for (const double sigma : {0.0, 0.0003, 0.0006}) {
    for (int trial = 0; trial < 200; ++trial, ++total) {
      topo::ValleyDetector v;  // depth 0.004, rise 0.002, persistence 3
      const int t0 = 15 + static_cast<int>(rng() % 30);
      const double slope = 0.002 + 0.004 * static_cast<double>(rng() % 1000) / 1000.0;
      const double base = 0.01 + 0.05 * static_cast<double>(rng() % 1000) / 1000.0;
      int when = -1;
      for (int t = 0; t < t0 + 40 && when < 0; ++t) {
        const double d = base + slope * std::abs(t - t0) + sigma * g(rng);
        if (v.push(d)) when = t;
      }
      ASSERT_GE(when, 0) << "missed: sigma " << sigma << " trial " << trial;
      EXPECT_GT(when, t0) << "premature: sigma " << sigma << " trial " << trial;
      EXPECT_LE(when, t0 + 6) << "late: sigma " << sigma << " trial " << trial;
      EXPECT_LE(std::abs(v.minimum_at() - 1 - t0), 2) << sigma;
      ++switched;
    }
  }
  EXPECT_EQ(switched, total);
}

TEST(ValleyDetector, NoSwitchWithoutADescentOrWithoutAPersistentRise) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.0005);
  // Flat noise (no place passed).
  topo::ValleyDetector flat;
  for (int t = 0; t < 500; ++t) EXPECT_FALSE(flat.push(0.05 + g(rng))) << t;
  // Moving away from the start (rise only, no descent first).
  topo::ValleyDetector away;
  for (int t = 0; t < 100; ++t) EXPECT_FALSE(away.push(0.01 + 0.003 * t + g(rng))) << t;
  // A descent with a single spike after the minimum (not persistent).
  topo::ValleyDetector spike;
  for (int t = 0; t < 20; ++t) EXPECT_FALSE(spike.push(0.05 - 0.002 * t));
  EXPECT_FALSE(spike.push(0.05));
  EXPECT_FALSE(spike.push(0.012));
  EXPECT_FALSE(spike.push(0.05));
  EXPECT_FALSE(spike.push(0.05));
  EXPECT_TRUE(spike.push(0.05));
  spike.reset();
  EXPECT_FALSE(spike.passed());
  sm::test::expect_invalid_argument([&] { spike.push(std::nan("")); }, {"ValleyDetector::push", "value"}, "NaN");
  topo::ValleyDetector::Params p;
  p.persistence = 0;
  sm::test::expect_invalid_argument([&] { topo::ValleyDetector{p}; }, {"ValleyDetector::Params::validate", "persistence"}, "persistence");
}

TEST(Ssd, BadInput) {
  const cv::Mat a = noise({10, 10}, 1);
  sm::test::expect_invalid_argument([&] { (void)topo::ssd(a, noise({11, 10}, 1)); }, {"topomap::ssd", "b"}, "size");
  sm::test::expect_invalid_argument([&] { (void)topo::ssd(cv::Mat(), a); }, {"topomap::ssd", "a"}, "empty");
  sm::test::expect_invalid_argument([&] { (void)topo::ssd(a, cv::Mat(10, 10, CV_32F)); }, {"topomap::ssd", "b"}, "type");
}
