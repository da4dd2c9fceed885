// Fuzz target: sensorimotor::topomap::MapBuilder (topomap/map_builder.hpp): fuzzed sizes, duals
// and Params, then a sequence of observe(), observe(image, word, distance) (fuzzed distances, NaN,
// Inf and negative among them) and finish() calls with fuzzed images (sometimes of another type or
// size, sometimes the last node's image again or a re-lit copy) and words (sometimes outside the
// vocabulary, sometimes nothing).
//
// Contract: InvalidArgument naming the function called (the constructor may name the
// TopologicalMap or MapBuilder::Params::validate it delegates to), thrown exactly for a bad image,
// word or distance and changing nothing; or: a call returns a node exactly when it inserted one,
// every node is returned once, ids consecutive; node_frames() holds one frame per node, strictly
// increasing, each at most the current frame index, and each node holds the pixels of the frame it
// names (finish(): its own image); rule (i) (votes since the last node and ssd(), or the caller's
// distance, above ssd_threshold) inserts a node at the current frame, and any other node is rule
// (ii)'s, at a frame with a word; each node after the first gets exactly one learned link, from
// the previous node, whose word was voted since the previous node (its own frame included: rule
// (ii) carries that run into the next link), and a dual link back exactly when duals[word] holds
// one, with that word; observe() with no word inserts no node by the motion-change rule, and
// finish() none when nothing was voted; the map's invariants as in topomap_graph (links join
// different existing nodes, one per ordered pair).

#include "fuzz_support.hpp"

#include <sensorimotor/topomap/map_builder.hpp>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace topo = sensorimotor::topomap;

namespace {

void check_graph(const topo::TopologicalMap& m) {
  std::set<std::pair<int, int>> pairs;
  for (const topo::Link& l : m.links()) {
    fz::require(l.from >= 0 && l.from < m.size() && l.to >= 0 && l.to < m.size() && l.from != l.to, "links join different existing nodes");
    fz::require(pairs.insert({l.from, l.to}).second, "at most one link per ordered pair");
    // The builder's map is a chain: learned links i − 1 → i, duals i → i − 1.
    fz::require(l.dual ? l.to == l.from - 1 : l.to == l.from + 1, "learned links run i - 1 -> i, duals back");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size image_size = in.chance(12) ? cv::Size(in.count_int(1, 16), in.count_int(1, 16)) : cv::Size(in.integer(1, 16), in.integer(1, 16));
  // A word count past 4096 is refused before anything is allocated per word: keep it at 4097.
  const long long asked_words = in.count(1, 6);
  const std::size_t words = asked_words < 0 ? 0 : static_cast<std::size_t>(std::min<long long>(asked_words, 4097));
  std::vector<std::optional<int>> duals(words);
  for (std::size_t w = 0; w < std::min<std::size_t>(words, 16); ++w) {
    if (in.boolean()) duals[w] = in.chance(16) ? in.integer(-2, static_cast<int>(words) + 1) : in.integer(0, static_cast<int>(words) - 1);
  }
  topo::MapBuilder::Params p;
  p.ssd_threshold = in.number(0.0, 0.1);
  p.remove_mean = in.boolean();
  p.change_persistence = in.count_int(1, 4);
  std::optional<topo::MapBuilder> builder;
  if (!fz::attempt([&] { builder.emplace(image_size, duals, p); }, {"MapBuilder", "TopologicalMap"})) return 0;
  const int n_words = static_cast<int>(words);

  std::vector<char> voted(words, 0);  // words voted since the previous node, its own frame included
  std::map<long long, cv::Mat> observed;  // the frames observe() accepted, by frame index
  long long frame_index = -1;           // the builder's current frame
  bool votes_pending = false;           // the builder holds votes since its last node (rule (ii) keeps the new run's)
  cv::Mat last = in.image(CV_8UC1, image_size);  // the last node's image (or a first guess)
  const int steps = in.integer(0, 64);
  int motion_nodes = 0;
  for (int s = 0; s < steps; ++s) {
    const bool finishing = in.chance(20);
    const bool with_distance = !finishing && in.chance(80);
    const double distance = with_distance ? in.number(0.0, 0.1) : 0.0;
    // The frame: usually CV_8UC1 of the map's size, sometimes another type or size.
    const int type = in.image_type(CV_8UC1);
    const cv::Size frame_size = in.chance(12) ? cv::Size(in.integer(0, 18), in.integer(0, 18)) : image_size;
    cv::Mat frame;
    const int mode = in.integer(0, 3);
    if (mode == 0 && type == CV_8UC1 && frame_size == image_size) {
      frame = last.clone();  // the same view again: no SSD change
    } else if (mode == 1 && type == CV_8UC1 && frame_size == image_size) {
      cv::add(last, cv::Scalar(in.integer(0, 40)), frame);  // re-lit
    } else {
      frame = in.image(type, frame_size);
    }
    std::optional<int> word;
    if (!in.chance(40)) word = in.chance(16) ? in.integer(-3, n_words + 3) : in.integer(0, n_words - 1);
    const bool good_frame = !frame.empty() && frame.type() == CV_8UC1 && frame.size() == image_size;
    const bool good_word = !word || (*word >= 0 && *word < n_words);
    const bool good_distance = !with_distance || (std::isfinite(distance) && distance >= 0.0);

    const topo::TopologicalMap& map = builder->map();
    const int nodes_before = map.size();
    const std::size_t links_before = map.links().size();
    bool any_voted = false;
    for (const char v : voted) any_voted = any_voted || v != 0;
    // Rule (i)'s distance to the last node, as the builder will measure it.
    const double rule_i_distance = nodes_before == 0 || !good_frame ? 0.0
                                   : with_distance                  ? distance
                                                                    : topo::ssd(frame, map.node(nodes_before - 1).image, p.remove_mean);
    const long long last_node_frame = nodes_before > 0 ? builder->node_frames().back() : -1;
    std::optional<int> id;
    const bool ok = finishing        ? fz::attempt([&] { id = builder->finish(frame); }, {"MapBuilder::finish"})
                    : with_distance ? fz::attempt([&] { id = builder->observe(frame, word, distance); }, {"MapBuilder::observe"})
                                    : fz::attempt([&] { id = builder->observe(frame, word); }, {"MapBuilder::observe"});
    fz::require(ok == (good_frame && (finishing || (good_word && good_distance))), "observe/finish throw exactly on a bad image, word or distance");
    if (!ok) {
      fz::require(map.size() == nodes_before && map.links().size() == links_before && builder->node_frames().size() == static_cast<std::size_t>(nodes_before),
                  "a throwing call changes nothing");
      continue;
    }
    if (finishing) {
      if (frame_index < 0) frame_index = 0;
    } else {
      observed[++frame_index] = frame.clone();
    }
    // This frame's vote counts toward the link of a node it inserts.
    if (!finishing && word) voted[static_cast<std::size_t>(*word)] = 1;
    if (!finishing && word && nodes_before > 0) votes_pending = true;
    fz::require(map.size() == nodes_before + (id ? 1 : 0), "a call returns a node exactly when it inserts one");
    const std::vector<long long>& frames = builder->node_frames();
    fz::require(frames.size() == static_cast<std::size_t>(map.size()), "node_frames() holds one frame per node");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      fz::require(frames[i] >= 0 && frames[i] <= frame_index, "a node's frame is at most the current one",
                  std::to_string(frames[i]) + " > " + std::to_string(frame_index));
      if (i > 0) fz::require(frames[i] > frames[i - 1], "node_frames() is strictly increasing",
                             std::to_string(frames[i - 1]) + ", " + std::to_string(frames[i]));
    }
    const bool rule_i = !finishing && nodes_before > 0 && votes_pending && rule_i_distance > p.ssd_threshold;
    if (rule_i) fz::require(id.has_value(), "rule (i): votes and a distance above ssd_threshold insert a node");
    if (finishing) {
      const bool at_last = nodes_before > 0 && last_node_frame == frame_index;
      fz::require(id.has_value() == (nodes_before == 0 || (votes_pending && !at_last)),
                  "finish() inserts a node exactly when votes are pending and the last node is not at the last frame");
    }
    if (!id) {
      fz::require(map.links().size() == links_before, "no node, no link");
      continue;
    }
    fz::require(*id == nodes_before, "node ids are consecutive, each returned once");
    const long long at = frames.back();
    if (finishing || nodes_before == 0 || rule_i) {
      fz::require(at == frame_index, "a node of rule (i), the first frame or finish() is at the current frame");
      fz::require(fz::same_pixels(map.node(*id).image, frame), "the node holds the frame's pixels");
    } else {
      // Rule (ii): the frame where the new word's run began.
      fz::require(word.has_value(), "rule (ii) fires only on a frame with a word");
      fz::require(observed.count(at) == 1 && fz::same_pixels(map.node(*id).image, observed[at]), "a rule (ii) node holds the image of its frame");
      if (fz::same_pixels(frame, last)) ++motion_nodes;
    }
    last = map.node(*id).image.clone();
    votes_pending = !(finishing || nodes_before == 0 || rule_i);  // rule (ii) keeps the new run's votes
    if (*id == 0) {
      fz::require(map.links().size() == links_before, "the first node has no link");
    } else {
      if (finishing) fz::require(any_voted, "finish() inserts a node only when a word was voted");
      if (!finishing && !word) fz::require(any_voted, "a frame without a word inserts a node only by the SSD rule, after votes");
      const std::optional<std::size_t> forward = map.find_link(*id - 1, *id);
      fz::require(forward.has_value() && *forward == links_before, "the new node gets a link from the previous node");
      const topo::Link& l = map.links()[*forward];
      fz::require(!l.dual, "that link is learned");
      fz::require(l.word >= 0 && l.word < n_words && voted[static_cast<std::size_t>(l.word)] != 0,
                  "the link's word was voted since the previous node", std::to_string(l.word));
      const std::optional<int> dual = duals[static_cast<std::size_t>(l.word)];
      fz::require(map.links().size() == links_before + (dual ? 2 : 1), "one learned link, and a dual exactly when the word has one");
      if (dual) {
        const topo::Link& back = map.links()[links_before + 1];
        fz::require(back.from == *id && back.to == *id - 1 && back.dual && back.word == *dual, "the dual link runs back with duals[word]");
      }
      for (int i = 0; i < *id; ++i) {
        for (const std::size_t k : map.out_links(i)) fz::require(k < links_before || i == *id - 1, "older nodes get no other new link");
      }
    }
    // Votes start afresh at the new node, but its own frame may carry into the next link.
    std::fill(voted.begin(), voted.end(), 0);
    if (!finishing && word) voted[static_cast<std::size_t>(*word)] = 1;
  }
  check_graph(builder->map());
  if (fz::verbose()) std::fprintf(stderr, "map_builder: %d steps, %d nodes (%d of rule (ii) on an unchanged view), %zu links\n", steps,
                                 builder->map().size(), motion_nodes, builder->map().links().size());
  for (int i = 1; i < builder->map().size(); ++i) fz::require(builder->map().find_link(i - 1, i).has_value(), "the nodes form a chain");
  return 0;
}
