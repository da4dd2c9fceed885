// Fuzz target: sensorimotor::topomap::MapBuilder (topomap/map_builder.hpp): fuzzed sizes, duals
// and Params, then a sequence of observe() and finish() calls with fuzzed images (sometimes of
// another type or size, sometimes the last one again or a re-lit copy) and words (sometimes
// outside the vocabulary, sometimes nothing).
//
// Contract: InvalidArgument naming the function called (the constructor may name the
// TopologicalMap or MapBuilder::Params::validate it delegates to), thrown exactly for a bad image
// or word and changing nothing; or: a call returns a node exactly when it inserted one, every
// node is returned once, ids consecutive, the node holding the frame's pixels; each node after the
// first gets exactly one learned link, from the previous node, whose word was voted since the
// previous node (its own frame included: rule (ii) carries that frame's run into the next link),
// and a dual link back exactly when duals[word] holds one, with that word; observe() with no word
// inserts no node by the motion-change rule, and finish() none when nothing was voted; the map's
// invariants as in topomap_graph (links join different existing nodes, one per ordered pair).

#include "fuzz_support.hpp"

#include <sensorimotor/topomap/map_builder.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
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
  cv::Mat last = in.image(CV_8UC1, image_size);
  const int steps = in.integer(0, 64);
  int motion_nodes = 0;
  for (int s = 0; s < steps; ++s) {
    const bool finishing = in.chance(20);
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

    const topo::TopologicalMap& map = builder->map();
    const int nodes_before = map.size();
    const std::size_t links_before = map.links().size();
    bool any_voted = false;
    for (const char v : voted) any_voted = any_voted || v != 0;
    std::optional<int> id;
    const bool ok = finishing ? fz::attempt([&] { id = builder->finish(frame); }, {"MapBuilder::finish"})
                              : fz::attempt([&] { id = builder->observe(frame, word); }, {"MapBuilder::observe"});
    fz::require(ok == (good_frame && (finishing || good_word)), "observe/finish throw exactly on a bad image or word");
    if (!ok) {
      fz::require(map.size() == nodes_before && map.links().size() == links_before, "a throwing call changes nothing");
      continue;
    }
    // This frame's vote counts toward the link of a node it inserts.
    if (!finishing && word) voted[static_cast<std::size_t>(*word)] = 1;
    fz::require(map.size() == nodes_before + (id ? 1 : 0), "a call returns a node exactly when it inserts one");
    if (!id) {
      fz::require(map.links().size() == links_before, "no node, no link");
      continue;
    }
    fz::require(*id == nodes_before, "node ids are consecutive, each returned once");
    if (*id > 0 && fz::same_pixels(frame, last)) ++motion_nodes;  // SSD 0: only the motion-change rule
    fz::require(fz::same_pixels(map.node(*id).image, frame), "the node holds the frame's pixels");
    last = frame.clone();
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
  if (fz::verbose()) std::fprintf(stderr, "map_builder: %d steps, %d nodes (%d on an unchanged view), %zu links\n", steps,
                                 builder->map().size(), motion_nodes, builder->map().links().size());
  for (int i = 1; i < builder->map().size(); ++i) fz::require(builder->map().find_link(i - 1, i).has_value(), "the nodes form a chain");
  return 0;
}
