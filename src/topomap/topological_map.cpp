// TopologicalMap::save and ::load: the map as a cv::FileStorage file (docs/topomap.md, "Map file").
#include <sensorimotor/topomap/topological_map.hpp>

#include <sensorimotor/core/storage.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core/persistence.hpp>

#include <cstddef>
#include <cstring>
#include <string>
#include <utility>

namespace sensorimotor::topomap {
namespace {

constexpr const char* kFormat = "sensorimotor.TopologicalMap";
constexpr const char* kLoad = "TopologicalMap::load";

// --- FileStorage reading helpers: every missing or mistyped node is an InvalidArgument. ---

int read_int(const cv::FileNode& node, const std::string& name) {
  if (!node.isInt()) check::fail(kLoad, name, "must be an integer", detail::storage::node_kind(node));
  return static_cast<int>(node);
}

// The length of a sequence node (XML writes an empty sequence as a present NONE node).
std::size_t read_sequence(const cv::FileNode& node, const std::string& name, std::size_t max) {
  std::size_t n = 0;
  if (!(node.isNone() && !node.empty())) {
    if (!node.isSeq()) check::fail(kLoad, name, "must be a sequence", detail::storage::node_kind(node));
    n = node.size();
  }
  if (n > max) check::fail(kLoad, name, "must hold at most " + std::to_string(max) + " items", std::to_string(n));
  return n;
}

// A pixel: an integer in [0, 255] (cv::read would saturate 300 to 255 and round 1.5).
uchar read_pixel(const cv::FileNode& v, const std::string& name, std::size_t i) {
  const int p = v.isInt() ? static_cast<int>(v) : -1;
  if (!v.isInt() || p < 0 || p > 255) {
    check::fail(kLoad, name + ".data[" + std::to_string(i) + "]", "must be an integer in [0, 255]",
                v.isInt() ? std::to_string(p) : detail::storage::node_kind(v));
  }
  return static_cast<uchar>(p);
}

// A CV_8UC1 matrix node of exactly `size` (OpenCV's dt "u"), checked and read element by
// element, so that nothing is allocated for a size the data does not hold.
cv::Mat read_image(const cv::FileNode& node, cv::Size size, const std::string& name) {
  const std::string expected = "must be a " + std::to_string(size.height) + "x" + std::to_string(size.width) + " CV_8UC1 matrix";
  if (!node.isMap()) check::fail(kLoad, name, expected, detail::storage::node_kind(node));
  const cv::FileNode rows = node["rows"], cols = node["cols"], dt = node["dt"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !dt.isString()) check::fail(kLoad, name, expected, "a map without integer rows, cols and a dt");
  if (static_cast<int>(rows) != size.height || static_cast<int>(cols) != size.width || dt.string() != "u") {
    check::fail(kLoad, name, expected,
                std::to_string(static_cast<int>(rows)) + "x" + std::to_string(static_cast<int>(cols)) + " '" + dt.string() + "'");
  }
  const auto count = static_cast<std::size_t>(size.area());
  // XML writes the data of a 1x1 matrix as one number, not a sequence.
  const bool scalar = count == 1 && (data.isInt() || data.isReal());
  if (!scalar && (!data.isSeq() || data.size() != count)) {
    check::fail(kLoad, name + ".data", "must hold " + std::to_string(count) + " numbers",
                data.isSeq() ? std::to_string(data.size()) + " numbers" : detail::storage::node_kind(data));
  }
  cv::Mat m(size, CV_8UC1);
  uchar* out = m.ptr<uchar>();  // continuous: just allocated
  if (scalar) {
    out[0] = read_pixel(data, name, 0);
    return m;
  }
  std::size_t i = 0;
  for (cv::FileNodeIterator it = data.begin(); it != data.end(); ++it, ++i) out[i] = read_pixel(*it, name, i);
  return m;
}

}  // namespace

void TopologicalMap::save(const std::string& path) const {
  cv::FileStorage fs;
  detail::storage::open_for_writing(fs, path, "TopologicalMap::save");
  fs << "format" << kFormat << "version" << format_version;
  fs << "image_width" << size_.width << "image_height" << size_.height;
  fs << "nodes" << "[";
  for (const Node& n : nodes_) fs << "{" << "id" << n.id << "image" << static_cast<const cv::Mat&>(n.image) << "}";
  fs << "]";
  fs << "links" << "[";
  for (const Link& l : links_) fs << "{" << "from" << l.from << "to" << l.to << "word" << l.word << "dual" << (l.dual ? 1 : 0) << "}";
  fs << "]";
  fs.release();
}

TopologicalMap TopologicalMap::load(const std::string& path) {
  cv::FileStorage fs;
  detail::storage::open_for_reading(fs, path, kLoad);
  try {
    detail::storage::check_header(fs, kFormat, format_version, kLoad);
    const cv::Size size(read_int(fs["image_width"], "image_width"), read_int(fs["image_height"], "image_height"));
    for (const auto& [side, name] : {std::pair{size.width, "image_width"}, std::pair{size.height, "image_height"}}) {
      if (side < 1 || side > max_side) check::fail(kLoad, name, "must be in [1, 4096]", std::to_string(side));
    }
    TopologicalMap map(size);

    const cv::FileNode nodes = fs["nodes"];
    const std::size_t n = read_sequence(nodes, "nodes", static_cast<std::size_t>(max_nodes));
    // Iterators, not operator[](int): that walks the sequence from its start on every call.
    cv::FileNodeIterator node_it = nodes.begin();
    for (std::size_t i = 0; i < n; ++i, ++node_it) {
      const cv::FileNode item = *node_it;
      const std::string name = "nodes[" + std::to_string(i) + "]";
      if (!item.isMap()) check::fail(kLoad, name, "must be a map", detail::storage::node_kind(item));
      const int id = read_int(item["id"], name + ".id");
      if (id != static_cast<int>(i)) check::fail(kLoad, name + ".id", "must be " + std::to_string(i) + " (ids in order)", std::to_string(id));
      (void)map.add_node(read_image(item["image"], size, name + ".image"));
    }

    const cv::FileNode links = fs["links"];
    const std::size_t m = read_sequence(links, "links", static_cast<std::size_t>(-1));
    cv::FileNodeIterator link_it = links.begin();
    for (std::size_t i = 0; i < m; ++i, ++link_it) {
      const cv::FileNode item = *link_it;
      const std::string name = "links[" + std::to_string(i) + "]";
      if (!item.isMap()) check::fail(kLoad, name, "must be a map", detail::storage::node_kind(item));
      const int from = read_int(item["from"], name + ".from"), to = read_int(item["to"], name + ".to");
      map.check_node(from, kLoad, (name + ".from").c_str());
      map.check_node(to, kLoad, (name + ".to").c_str());
      if (from == to) check::fail(kLoad, name + ".to", "must differ from from", std::to_string(to));
      const int word = read_int(item["word"], name + ".word");
      check_word(word, kLoad, (name + ".word").c_str());
      const int dual = read_int(item["dual"], name + ".dual");
      if (dual != 0 && dual != 1) check::fail(kLoad, name + ".dual", "must be 0 or 1", std::to_string(dual));
      if (const auto earlier = map.find_link(from, to)) {
        check::fail(kLoad, name, "must be the only link " + std::to_string(from) + " -> " + std::to_string(to),
                    "a second one (links[" + std::to_string(*earlier) + "] is one)");
      }
      (void)map.put(from, to, word, dual == 1);
    }
    return map;
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    if (what.compare(0, std::strlen(kLoad), kLoad) == 0) throw;
    check::fail(kLoad, "path", "must describe a valid topological map", "'" + path + "' (" + what + ")");
  } catch (const cv::Exception& e) {
    check::fail(kLoad, "path", "must name a well-formed topological map file", "'" + path + "' (" + e.what() + ")");
  }
}

}  // namespace sensorimotor::topomap
