// Fuzz target: sensorimotor::topomap::TopologicalMap::load (topomap/topological_map.hpp) on fuzzed
// file bytes. Built three times, with SENSORIMOTOR_FUZZ_EXTENSION ".yml", ".json" and ".xml",
// each with its own corpus of small files written by save() (tests/fuzz/corpus/topomap_load_<ext>/),
// since cv::FileStorage picks the parser from the extension.
//
// Contract: InvalidArgument naming TopologicalMap::load, or a valid map — a size of 1 to 4096 px a
// side, at most max_nodes nodes with ids 0, 1, … and CV_8UC1 images of the map's size, links that
// join different existing nodes with words in [0, 2^20), at most one per ordered pair, each listed
// once in its from-node's out_links() in links() order — and that map survives save() and load()
// again unchanged (images, links with their dual flags, out_links), in every format.

#include "fuzz_support.hpp"

#include <sensorimotor/topomap/topological_map.hpp>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#ifndef SENSORIMOTOR_FUZZ_EXTENSION
#error "define SENSORIMOTOR_FUZZ_EXTENSION (\".yml\", \".json\" or \".xml\")"
#endif

namespace fz = sensorimotor::fuzz;
using sensorimotor::topomap::Link;
using sensorimotor::topomap::TopologicalMap;

namespace {

const std::string& input_path() {
  static const std::string path = fz::scratch_path("topomap", "input", SENSORIMOTOR_FUZZ_EXTENSION);
  return path;
}

void check_map(const TopologicalMap& m) {
  const cv::Size size = m.image_size();
  fz::require(size.width >= 1 && size.height >= 1 && size.width <= 4096 && size.height <= 4096, "a loaded map is 1 to 4096 px a side");
  fz::require(m.size() <= TopologicalMap::max_nodes, "a loaded map holds at most max_nodes nodes");
  for (int i = 0; i < m.size(); ++i) {
    const auto& n = m.nodes()[static_cast<std::size_t>(i)];
    fz::require(n.id == i, "node ids are 0, 1, …");
    fz::require(n.image.type() == CV_8UC1 && n.image.size() == size, "node images are CV_8UC1 of the map's size");
  }
  std::set<std::pair<int, int>> pairs;
  std::vector<std::vector<std::size_t>> out(static_cast<std::size_t>(m.size()));
  for (std::size_t l = 0; l < m.links().size(); ++l) {
    const Link& k = m.links()[l];
    fz::require(k.from >= 0 && k.from < m.size() && k.to >= 0 && k.to < m.size() && k.from != k.to, "links join different existing nodes");
    fz::require(k.word >= 0 && k.word < TopologicalMap::max_words, "link words are in [0, 2^20)");
    fz::require(pairs.insert({k.from, k.to}).second, "at most one link per ordered pair");
    out[static_cast<std::size_t>(k.from)].push_back(l);
  }
  for (int i = 0; i < m.size(); ++i) fz::require(m.out_links(i) == out[static_cast<std::size_t>(i)], "out_links() lists each node's links in links() order");
}

bool same(const TopologicalMap& a, const TopologicalMap& b) {
  if (a.image_size() != b.image_size() || a.size() != b.size() || a.links().size() != b.links().size()) return false;
  for (int i = 0; i < a.size(); ++i) {
    if (b.node(i).id != i || !fz::same_pixels(a.node(i).image, b.node(i).image) || a.out_links(i) != b.out_links(i)) return false;
  }
  for (std::size_t l = 0; l < a.links().size(); ++l) {
    const Link &x = a.links()[l], &y = b.links()[l];
    if (x.from != y.from || x.to != y.to || x.word != y.word || x.dual != y.dual) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::write_input(input_path(), data, size);
  std::optional<TopologicalMap> map;
  if (!fz::attempt([&] { map.emplace(TopologicalMap::load(input_path())); }, {"TopologicalMap::load"})) return 0;
  check_map(*map);

  // What was loaded is a valid map: it saves and loads back unchanged, in every format.
  for (const char* extension : {".yml", ".json", ".xml"}) {
    const std::string path = fz::scratch_path("topomap", "round_trip", extension);
    fz::require(fz::attempt([&] { map->save(path); }), "a loaded map can be saved");
    std::optional<TopologicalMap> again;
    fz::require(fz::attempt([&] { again.emplace(TopologicalMap::load(path)); }), "a saved map loads");
    fz::require(same(*map, *again), "save() then load() gives the same map");
    std::remove(path.c_str());
  }
  return 0;
}
