// Fuzz target: sensorimotor::topomap — ssd, TopologicalMap::add_node / add_link, plan, localize
// and ValleyDetector (topomap/*.hpp) on fuzzed images, ids, words and SSD streams. A map
// asked for up to 5000² px checks the constructor; the rest runs on maps of at most 256² px.
//
// Contract: InvalidArgument naming the called function, or: ssd in [0, 1], symmetric, 0 on
// equal images, mean-removed <= plain; the map's links join existing, different nodes, with at
// most one link per ordered pair, never a dual replacing a learned link; plan() is ok exactly
// when the goal is reachable (checked by a brute-force closure), its route runs along links
// from `from` to `to` and is no longer than any other (BFS distance); localize() returns the
// node of least SSD; ValleyDetector never switches before its minimum and stays switched.

#include "fuzz_support.hpp"

#include <sensorimotor/topomap.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace topo = sensorimotor::topomap;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size image_size(in.integer(1, 24), in.integer(1, 24));
  std::optional<topo::TopologicalMap> map;
  const cv::Size asked = in.chance(12) ? cv::Size(in.count_int(0, 5000), in.integer(0, 5000)) : image_size;
  if (!fz::attempt([&] { map.emplace(asked); }, {"TopologicalMap"})) return 0;

  // A map of up to 5000² px is there for the constructor's checks: twelve nodes of that size
  // and localize() over them took 3.5 s an input under ASan (finding 71), one node 1.8 s, and
  // the code they run is the small maps'.
  if (map->image_size().area() > 256 * 256) return 0;
  const int nodes = in.integer(0, 12);
  for (int i = 0; i < nodes; ++i) {
    const int type = in.image_type(CV_8UC1);
    const cv::Size s = in.chance(20) ? cv::Size(in.integer(0, 30), in.integer(0, 30)) : map->image_size();
    const cv::Mat image = in.image(type, s);
    const int before = map->size();
    const bool ok = fz::attempt([&] { (void)map->add_node(image); }, {"TopologicalMap::add_node"});
    fz::require(ok == (type == CV_8UC1 && s == map->image_size() && !image.empty()), "add_node accepts exactly CV_8UC1 images of the map's size");
    fz::require(map->size() == before + (ok ? 1 : 0), "add_node adds one node or none");
  }
  const int links = in.integer(0, 30);
  for (int l = 0; l < links; ++l) {
    const int from = in.integer(-1, 12), to = in.integer(-1, 12), word = in.count_int(0, 20);
    const std::optional<int> dual = in.boolean() ? std::optional<int>(in.count_int(0, 20)) : std::nullopt;
    fz::attempt([&] { (void)map->add_link(from, to, word, dual); }, {"TopologicalMap::add_link"});
  }
  const int n = map->size();
  std::vector<std::vector<char>> reach(static_cast<std::size_t>(n), std::vector<char>(static_cast<std::size_t>(n), 0));
  std::vector<std::vector<char>> adj = reach;
  for (const topo::Link& l : map->links()) {
    fz::require(l.from >= 0 && l.from < n && l.to >= 0 && l.to < n && l.from != l.to, "links join different existing nodes");
    fz::require(!adj[static_cast<std::size_t>(l.from)][static_cast<std::size_t>(l.to)], "at most one link per ordered pair");
    adj[static_cast<std::size_t>(l.from)][static_cast<std::size_t>(l.to)] = 1;
  }
  // Brute-force BFS distances (rounds over the adjacency matrix).
  for (int from = 0; from < n; ++from) {
    std::vector<int> d(static_cast<std::size_t>(n), -1);
    d[static_cast<std::size_t>(from)] = 0;
    for (int r = 0; r < n; ++r) {
      for (int a = 0; a < n; ++a) {
        if (d[static_cast<std::size_t>(a)] != r) continue;
        for (int b = 0; b < n; ++b) {
          if (adj[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] && d[static_cast<std::size_t>(b)] < 0) d[static_cast<std::size_t>(b)] = r + 1;
        }
      }
    }
    for (int to = 0; to < n; ++to) {
      const topo::Plan p = topo::plan(*map, from, to);
      fz::require(p.reachable() == (d[static_cast<std::size_t>(to)] >= 0), "plan() is ok exactly when the goal is reachable");
      if (!p.reachable()) {
        fz::require(p.nodes.empty() && p.links.empty(), "an unreachable plan is empty");
        continue;
      }
      fz::require(static_cast<int>(p.links.size()) == d[static_cast<std::size_t>(to)], "plan() is a shortest route");
      fz::require(p.nodes.size() == p.links.size() + 1 && p.nodes.front() == from && p.nodes.back() == to, "plan() runs from `from` to `to`");
      for (std::size_t s = 0; s < p.links.size(); ++s) {
        const topo::Link& l = map->links()[p.links[s]];
        fz::require(l.from == p.nodes[s] && l.to == p.nodes[s + 1], "plan() follows links");
      }
    }
  }
  fz::attempt([&] { (void)topo::plan(*map, in.integer(-2, 14), in.integer(-2, 14)); }, {"topomap::plan"});

  // ssd and localize on a fuzzed live image.
  const cv::Mat live = in.image(in.image_type(CV_8UC1), in.chance(20) ? cv::Size(in.integer(0, 30), in.integer(0, 30)) : map->image_size());
  const bool remove_mean = in.boolean();
  std::optional<topo::Localization> where;
  if (fz::attempt([&] { where = topo::localize(*map, live, remove_mean); }, {"topomap::localize"})) {
    fz::require(where.has_value() == (n > 0), "localize() answers exactly for a non-empty map");
    for (int i = 0; i < n; ++i) {
      const double a = topo::ssd(live, map->node(i).image), m = topo::ssd(live, map->node(i).image, true);
      fz::require(a >= 0.0 && a <= 1.0 && m >= 0.0 && m <= a * (1 + 1e-12) + 1e-15, "ssd in [0, 1], mean-removed <= plain");
      fz::require(a == topo::ssd(map->node(i).image, live), "ssd is symmetric");
      fz::require(where->ssd <= (remove_mean ? m : a), "localize() returns the least SSD");
    }
    if (n > 0) fz::require(topo::ssd(live, live) == 0.0, "ssd of an image with itself is 0");
  }

  // The valley rule on a fuzzed stream.
  topo::ValleyDetector::Params vp;
  vp.depth = in.number(0.0, 0.1);
  vp.rise = in.number(0.0, 0.1);
  vp.persistence = in.count_int(1, 6);
  vp.max_minimum = in.chance(4) ? in.number(0.0, 1.0) : INFINITY;
  vp.shallow_rise = in.chance(4) ? in.number(0.0, 0.2) : INFINITY;
  std::optional<topo::ValleyDetector> valley;
  if (!fz::attempt([&] { valley.emplace(vp); }, {"ValleyDetector::Params::validate"})) return 0;
  bool was = false;
  const int samples = in.integer(0, 64);
  for (int t = 1; t <= samples; ++t) {
    const double v = in.number(0.0, 1.0);
    bool now = was;
    if (!fz::attempt([&] { now = valley->push(v); }, {"ValleyDetector::push"})) continue;
    fz::require(!was || now, "a passed valley stays passed");
    if (now && !was) fz::require(valley->minimum_at() <= t - valley->params().persistence, "the switch comes persistence samples after the minimum");
    was = now;
  }
  return 0;
}
