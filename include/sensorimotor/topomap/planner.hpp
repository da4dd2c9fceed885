#pragma once
/// \file
/// Route planning on the topological map (003 §4: "the robot searches a path in the graph
/// leading from the initial position to the goal destination").

#include <sensorimotor/topomap/topological_map.hpp>

#include <algorithm>
#include <cstddef>
#include <deque>
#include <vector>

namespace sensorimotor::topomap {

/// The outcome of plan(): a route when the goal is reachable.
struct Plan {
  enum class Status { ok, unreachable };
  Status status = Status::unreachable;
  std::vector<int> nodes;          ///< from, …, to (just `from` when from == to); empty when unreachable
  std::vector<std::size_t> links;  ///< indices in map.links(), one per step
  [[nodiscard]] bool reachable() const { return status == Status::ok; }
};

/// The route from → to of fewest links (breadth-first search over the directed links; among
/// equally short routes, the one whose links come first in each node's out_links()). An
/// unreachable goal is Status::unreachable, not an exception. O(nodes + links).
/// \throws InvalidArgument on an unknown node id.
[[nodiscard]] inline Plan plan(const TopologicalMap& map, int from, int to) {
  map.check_node(from, "topomap::plan", "from");
  map.check_node(to, "topomap::plan", "to");
  Plan out;
  const auto n = static_cast<std::size_t>(map.size());
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::vector<std::size_t> via(n, none);  // the link that reached each node
  std::vector<char> seen(n, 0);
  std::deque<int> queue{from};
  seen[static_cast<std::size_t>(from)] = 1;
  while (!queue.empty() && !seen[static_cast<std::size_t>(to)]) {
    const int at = queue.front();
    queue.pop_front();
    for (const std::size_t l : map.out_links(at)) {
      const int next = map.links()[l].to;
      if (seen[static_cast<std::size_t>(next)]) continue;
      seen[static_cast<std::size_t>(next)] = 1;
      via[static_cast<std::size_t>(next)] = l;
      queue.push_back(next);
    }
  }
  if (!seen[static_cast<std::size_t>(to)]) return out;
  out.status = Plan::Status::ok;
  for (int at = to; at != from; at = map.links()[via[static_cast<std::size_t>(at)]].from) {
    out.links.push_back(via[static_cast<std::size_t>(at)]);
  }
  std::reverse(out.links.begin(), out.links.end());
  out.nodes.push_back(from);
  for (const std::size_t l : out.links) out.nodes.push_back(map.links()[l].to);
  return out;
}

}  // namespace sensorimotor::topomap
