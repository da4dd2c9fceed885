// Fuzz target: sensorimotor::topomap::RouteFollower (topomap/route_follower.hpp): a fuzzed small
// map (images up to 12 × 12, up to 6 nodes, up to 12 links of fuzzed words and duals), fuzzed
// RouteFollower::Params (some invalid), start() with fuzzed ids (some unknown), then a sequence
// of update(image), update(image, ssd_node, ssd_next) with fuzzed distances (NaN, negative, Inf
// among them), update(image, out), advance() and start() again; the live images are node
// images, re-lit or noised copies of them, unrelated images, or of another type or size.
//
// Contract: InvalidArgument naming the function called (the constructor: RouteFollower::Params::
// validate or ValleyDetector::Params::validate), thrown exactly for an unknown id, a bad image or
// a bad distance, and changing nothing; or: the status is one of the enum's; a word exactly when
// following or relocalized, equal to the word of map.links()[step.link], which runs from
// step.node to step.next and lies on route(); lost and idle have no next node; arrived is at
// goal(); route() is a valid plan (consecutive links of the map ending at the goal) whenever the
// follower is not idle; relocalizations never decrease between starts; ssd_node and ssd_next are
// >= 0 or infinity, and the caller's own distances while a link runs.

#include "fuzz_support.hpp"

#include <sensorimotor/topomap/route_follower.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace topo = sensorimotor::topomap;
using Status = topo::RouteFollower::Status;

namespace {

bool same_step(const topo::RouteFollower::Step& a, const topo::RouteFollower::Step& b) {
  const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return a.status == b.status && a.word == b.word && a.node == b.node && a.next == b.next && (a.next < 0 || a.link == b.link) &&
         same(a.ssd_node, b.ssd_node) && same(a.ssd_next, b.ssd_next) && a.relocalizations == b.relocalizations;
}

void check_plan(const topo::TopologicalMap& map, const topo::Plan& p, int goal) {
  fz::require(p.reachable(), "a follower that is not idle has a reachable route");
  fz::require(!p.nodes.empty() && p.nodes.size() == p.links.size() + 1 && p.nodes.back() == goal, "route() runs to the goal");
  for (std::size_t s = 0; s < p.links.size(); ++s) {
    fz::require(p.links[s] < map.links().size(), "route() holds links of the map");
    const topo::Link& l = map.links()[p.links[s]];
    fz::require(l.from == p.nodes[s] && l.to == p.nodes[s + 1], "route() follows consecutive links");
  }
}

void check_step(const topo::TopologicalMap& map, const topo::RouteFollower& f, const topo::RouteFollower::Step& s) {
  const bool known = s.status == Status::idle || s.status == Status::following || s.status == Status::relocalized ||
                     s.status == Status::arrived || s.status == Status::lost;
  fz::require(known, "the status is one of the enum's values");
  const bool running = s.status == Status::following || s.status == Status::relocalized;
  fz::require(running == f.running(), "running() is following or relocalized");
  fz::require(s.word.has_value() == running, "a word exactly when following or relocalized");
  fz::require(!(s.ssd_node < 0.0) && !std::isnan(s.ssd_node), "ssd_node >= 0 or inf", fz::text(s.ssd_node));
  fz::require(!(s.ssd_next < 0.0) && !std::isnan(s.ssd_next), "ssd_next >= 0 or inf", fz::text(s.ssd_next));
  fz::require(s.relocalizations >= 0, "relocalizations >= 0");
  if (running) {
    fz::require(s.link < map.links().size(), "the running link is a link of the map");
    const topo::Link& l = map.links()[s.link];
    fz::require(l.from == s.node && l.to == s.next, "the running link runs from step.node to step.next");
    fz::require(*s.word == l.word, "the word is the running link's");
    bool on_route = false;
    for (const std::size_t k : f.route().links) on_route = on_route || k == s.link;
    fz::require(on_route, "the running link lies on route()");
  } else {
    fz::require(s.next == -1, "no next node unless a link runs");
  }
  if (s.status == Status::arrived) fz::require(s.node == f.goal(), "arrived at goal()");
  if (s.status != Status::idle) check_plan(map, f.route(), f.goal());
  if (s.status != Status::lost) {
    fz::require((s.node >= 0 && s.node < map.size()) || (s.status == Status::idle && s.node == -1), "step.node is a node id (-1 before start())");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size image_size(in.integer(1, 12), in.integer(1, 12));
  topo::TopologicalMap map(image_size);
  const int nodes = in.integer(1, 6);
  for (int i = 0; i < nodes; ++i) {
    cv::Mat image;
    if (i > 0 && in.chance(80)) {  // near another node: a re-lit copy
      cv::add(map.node(in.integer(0, i - 1)).image, cv::Scalar(in.integer(0, 30)), image);
    } else {
      image = in.image(CV_8UC1, image_size);
    }
    map.add_node(image);
  }
  const int links = in.integer(0, 12);
  for (int l = 0; l < links; ++l) {
    const int from = in.integer(0, nodes - 1), to = in.integer(0, nodes - 1), word = in.integer(0, 5);
    const std::optional<int> dual = in.boolean() ? std::optional<int>(in.integer(0, 5)) : std::nullopt;
    if (from != to) map.add_link(from, to, word, dual);
  }

  topo::RouteFollower::Params p;
  if (in.chance(200)) {
    p.valley.depth = in.finite(0.0, 0.05);
    p.valley.rise = in.finite(0.0, 0.02);
    p.valley.persistence = in.integer(1, 4);
    p.valley.max_minimum = in.boolean() ? in.finite(0.0, 0.1) : INFINITY;
    p.valley.shallow_rise = in.boolean() ? p.valley.rise + in.finite(0.0, 0.02) : INFINITY;
    p.remove_mean = in.boolean();
    p.lost_ssd = in.finite(1e-4, 0.2);
    p.relocalize_ssd = in.finite(1e-4, 0.2);
    p.lost_frames = in.integer(1, 10);
    p.max_link_frames = in.integer(1, 40);
    p.miss_rise = in.boolean() ? in.finite(0.0, 0.05) : INFINITY;
  } else {
    p.valley.depth = in.number(0.0, 0.05);
    p.valley.rise = in.number(0.0, 0.02);
    p.valley.persistence = in.count_int(1, 4);
    p.valley.max_minimum = in.number(0.0, 0.1);
    p.valley.shallow_rise = in.number(0.0, 0.04);
    p.remove_mean = in.boolean();
    p.lost_ssd = in.number(0.0, 1.0);
    p.relocalize_ssd = in.number(0.0, 1.0);
    p.lost_frames = in.count_int(1, 10);
    p.max_link_frames = in.count_int(1, 40);
    p.miss_rise = in.number(0.0, 0.05);
  }
  std::optional<topo::RouteFollower> follower;
  if (!fz::attempt([&] { follower.emplace(map, p); }, {"RouteFollower::Params::validate", "ValleyDetector::Params::validate"})) return 0;
  check_step(map, *follower, follower->step());
  fz::require(follower->step().status == Status::idle, "a new follower is idle");

  int last_relocalizations = 0;
  const int calls = in.integer(1, 80);
  for (int c = 0; c < calls; ++c) {
    const int op = in.integer(0, 9);
    const topo::RouteFollower::Step before = follower->step();
    if (op == 0 || c == 0) {  // start
      const int from = in.chance(20) ? in.integer(-2, nodes + 1) : in.integer(0, nodes - 1);
      const int goal = in.chance(20) ? in.integer(-2, nodes + 1) : in.integer(0, nodes - 1);
      const bool good = from >= 0 && from < nodes && goal >= 0 && goal < nodes;
      topo::Plan::Status status = topo::Plan::Status::unreachable;
      const bool ok = fz::attempt([&] { status = follower->start(from, goal); }, {"RouteFollower::start"});
      fz::require(ok == good, "start() throws exactly on an unknown node id");
      if (!ok) {
        fz::require(same_step(before, follower->step()), "a throwing start() changes nothing");
        continue;
      }
      const topo::Plan expected = topo::plan(map, from, goal);
      fz::require(status == expected.status, "start() returns plan()'s status");
      const topo::RouteFollower::Step& s = follower->step();
      fz::require(s.relocalizations == 0, "start() counts relocalizations afresh");
      if (!expected.reachable()) {
        fz::require(s.status == Status::idle && s.node == from, "an unreachable goal leaves the follower idle at from");
      } else if (from == goal) {
        fz::require(s.status == Status::arrived, "from == goal arrives at once");
      } else {
        fz::require(s.status == Status::following && s.node == from && s.link == expected.links.front(),
                    "start() runs the plan's first link");
        fz::require(follower->route().nodes == expected.nodes && follower->route().links == expected.links, "route() is plan()'s");
      }
      last_relocalizations = 0;
      check_step(map, *follower, s);
      continue;
    }
    if (op == 1) {  // advance
      const topo::RouteFollower::Step& s = follower->advance();
      fz::require(&s == &follower->step(), "advance() returns step()");
      if (before.status != Status::following && before.status != Status::relocalized) {
        fz::require(same_step(before, s), "advance() does nothing unless running");
      } else {
        fz::require(s.status == Status::arrived || (s.status == Status::following && s.node == before.next),
                    "advance() passes the running link");
      }
      check_step(map, *follower, s);
      fz::require(s.relocalizations >= last_relocalizations, "relocalizations never decrease");
      last_relocalizations = s.relocalizations;
      continue;
    }
    // A live image.
    cv::Mat live;
    const int kind = in.integer(0, 5);
    if (kind <= 1) {
      live = map.node(in.integer(0, nodes - 1)).image.clone();
    } else if (kind == 2) {
      cv::add(map.node(in.integer(0, nodes - 1)).image, cv::Scalar(in.integer(0, 40)), live);
    } else if (kind == 3) {
      live = map.node(in.integer(0, nodes - 1)).image.clone();
      cv::Mat noise(image_size, CV_8UC1);
      cv::randu(noise, 0, in.integer(1, 60));
      cv::add(live, noise, live);
    } else if (kind == 4) {
      live = in.image(CV_8UC1, image_size);
    } else {
      live = in.image(in.image_type(CV_8UC1), cv::Size(in.integer(0, 14), in.integer(0, 14)));
    }
    const bool good_image = !live.empty() && live.type() == CV_8UC1 && live.size() == image_size;
    const bool caller = op >= 6 && op <= 8;
    double d_node = 0.0, d_next = 0.0;
    if (caller) {
      d_node = in.number(0.0, 0.05);
      d_next = in.number(0.0, 0.05);
    }
    const bool good = good_image && (!caller || (std::isfinite(d_node) && d_node >= 0.0 && std::isfinite(d_next) && d_next >= 0.0));
    topo::RouteFollower::Step out;
    const bool into = op == 9;
    const bool ok = fz::attempt(
        [&] {
          if (caller) {
            (void)follower->update(live, d_node, d_next);
          } else if (into) {
            follower->update(live, out);
          } else {
            (void)follower->update(live);
          }
        },
        {"RouteFollower::update"});
    fz::require(ok == good, "update() throws exactly on a bad image or distance");
    if (!ok) {
      fz::require(same_step(before, follower->step()), "a throwing update() changes nothing");
      continue;
    }
    const topo::RouteFollower::Step& s = follower->step();
    if (into) fz::require(same_step(out, s), "update(image, out) writes step()");
    if (before.status == Status::idle || before.status == Status::arrived) {
      fz::require(same_step(before, s), "update() does nothing when idle or arrived");
    }
    const bool was_running = before.status == Status::following || before.status == Status::relocalized;
    if (caller && was_running && s.status == Status::following && s.link == before.link && s.relocalizations == before.relocalizations) {
      fz::require(s.ssd_node == d_node && s.ssd_next == d_next, "a running link reports the caller's distances");
    }
    if (!caller && was_running && s.status == Status::following && s.link == before.link && s.relocalizations == before.relocalizations) {
      const topo::Link& l = map.links()[s.link];
      fz::require(s.ssd_node == topo::ssd(live, map.node(l.from).image, p.remove_mean) &&
                      s.ssd_next == topo::ssd(live, map.node(l.to).image, p.remove_mean),
                  "a running link reports ssd() to its ends");
    }
    if (s.relocalizations > before.relocalizations) {
      const std::optional<topo::Localization> here = topo::localize(map, live, p.remove_mean);
      fz::require(s.relocalizations == before.relocalizations + 1, "one relocalization per frame at most");
      fz::require(here && here->ssd <= p.relocalize_ssd, "a relocalization is within relocalize_ssd");
      fz::require(s.status == Status::relocalized || s.status == Status::arrived || s.status == Status::idle,
                  "a relocalization runs a link, arrives or finds no route");
      fz::require(follower->route().nodes.empty() || follower->route().nodes.front() == here->node,
                  "the new route starts at the relocalized node");
    }
    check_step(map, *follower, s);
    fz::require(s.relocalizations >= last_relocalizations, "relocalizations never decrease");
    last_relocalizations = s.relocalizations;
  }
  return 0;
}
