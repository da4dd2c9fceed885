#pragma once
/// \file
/// The topological map of 003 §4: nodes are omnidirectional images, directed links carry the
/// motor word that took the robot from one node to the next (and its dual backwards).

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace sensorimotor::topomap {

/// A place: its id (its index in the map) and its CV_8UC1 image (a deep copy).
struct Node {
  int id = 0;
  DeepMat image;
};

/// A directed link from → to, run by executing motor word `word`; `dual` when it was added as the
/// reverse of a link learned in the other direction.
struct Link {
  int from = 0;
  int to = 0;
  int word = 0;
  bool dual = false;
};

/// A graph of image nodes and word-labelled directed links. All node images share one size
/// (the map's). Node ids are 0, 1, … in insertion order. Copies are deep.
class TopologicalMap {
 public:
  static constexpr int max_nodes = 100000;
  static constexpr int max_words = 1 << 20;
  static constexpr int max_side = 4096;  ///< the largest image width or height, px
  /// Version written by save() and required by load().
  static constexpr int format_version = 1;

  /// An empty map for CV_8UC1 images of `image_size` (1 to 4096 px a side).
  /// \throws InvalidArgument on another size.
  explicit TopologicalMap(cv::Size image_size) : size_(image_size) {
    constexpr const char* fn = "TopologicalMap";
    if (size_.width < 1 || size_.height < 1 || size_.width > max_side || size_.height > max_side) {
      check::fail(fn, "image_size", "must be 1 to 4096 px a side", check::to_text(size_));
    }
  }

  /// Writes the map through cv::FileStorage (format "sensorimotor.TopologicalMap",
  /// format_version): image_width, image_height, the nodes in id order (id and CV_8UC1 image)
  /// and the links in links() order (from, to, word, dual as 0/1), so that load() rebuilds
  /// links() and every out_links() in the same order. The extension picks the format
  /// (.yml/.yaml, .json, .xml, optionally + .gz).
  /// \throws InvalidArgument when the file cannot be opened for writing.
  void save(const std::string& path) const;

  /// Reads a file written by save() (any format_version-1 file) and rebuilds exactly that map.
  /// \throws InvalidArgument, naming TopologicalMap::load and the field, when the file cannot
  /// be read, is not a topological map, has another format version, or holds an invalid field:
  /// a missing or mistyped key, a size outside 1 to 4096, more than max_nodes nodes, a node id
  /// out of order, an image that is not a CV_8UC1 matrix of the map's size with integer pixels
  /// in [0, 255], a link with an unknown node, from == to, a word outside [0, 2^20), a dual flag
  /// other than 0 or 1, or a second link for one ordered pair.
  [[nodiscard]] static TopologicalMap load(const std::string& path);

  [[nodiscard]] cv::Size image_size() const { return size_; }
  [[nodiscard]] int size() const { return static_cast<int>(nodes_.size()); }
  [[nodiscard]] const std::vector<Node>& nodes() const { return nodes_; }
  [[nodiscard]] const std::vector<Link>& links() const { return links_; }

  /// \throws InvalidArgument on an unknown id.
  [[nodiscard]] const Node& node(int id) const {
    check_node(id, "TopologicalMap::node", "id");
    return nodes_[static_cast<std::size_t>(id)];
  }

  /// Adds a node holding a copy of `image` (CV_8UC1 of image_size()); returns its id.
  /// \throws InvalidArgument on another type or size, or when the map holds max_nodes.
  int add_node(const cv::Mat& image) {
    constexpr const char* fn = "TopologicalMap::add_node";
    check::image_type_size(image, CV_8UC1, size_, fn, "image");
    if (size() >= max_nodes) check::fail(fn, "image", "must not exceed 100000 nodes", std::to_string(size()) + " nodes");
    nodes_.push_back(Node{size(), DeepMat(image.clone())});
    out_.emplace_back();
    return nodes_.back().id;
  }

  /// Adds the link from → to with `word` (a link from → to already there takes the new word), and
  /// to → from with `dual_word` when given, marked dual, unless a link to → from exists. Returns
  /// the index of from → to in links().
  /// \throws InvalidArgument on an unknown node id, from == to, or a word outside [0, 2^20).
  std::size_t add_link(int from, int to, int word, std::optional<int> dual_word = std::nullopt) {
    constexpr const char* fn = "TopologicalMap::add_link";
    check_node(from, fn, "from");
    check_node(to, fn, "to");
    if (from == to) check::fail(fn, "to", "must differ from from", std::to_string(to));
    check_word(word, fn, "word");
    if (dual_word) check_word(*dual_word, fn, "dual_word");
    const std::size_t forward = put(from, to, word, false);
    if (dual_word) put(to, from, *dual_word, true);
    return forward;
  }

  /// The link from → to, if any (its index in links()).
  /// \throws InvalidArgument on an unknown node id.
  [[nodiscard]] std::optional<std::size_t> find_link(int from, int to) const {
    check_node(from, "TopologicalMap::find_link", "from");
    check_node(to, "TopologicalMap::find_link", "to");
    for (const std::size_t l : out_[static_cast<std::size_t>(from)]) {
      if (links_[l].to == to) return l;
    }
    return std::nullopt;
  }

  /// Indices in links() of the links leaving `id`, in insertion order.
  /// \throws InvalidArgument on an unknown id.
  [[nodiscard]] const std::vector<std::size_t>& out_links(int id) const {
    check_node(id, "TopologicalMap::out_links", "id");
    return out_[static_cast<std::size_t>(id)];
  }

  void check_node(int id, const char* fn, const char* argument) const {
    if (id < 0 || id >= size()) check::fail(fn, argument, "must be a node id in [0, " + std::to_string(size()) + ")", std::to_string(id));
  }

 private:
  static void check_word(int word, const char* fn, const char* argument) {
    if (word < 0 || word >= max_words) check::fail(fn, argument, "must be a word id in [0, 2^20)", std::to_string(word));
  }

  // A learned link (dual = false) is added or relabelled; a dual one is added only where no link
  // from → to exists yet, so a learned link is never replaced by a dual.
  std::size_t put(int from, int to, int word, bool dual) {
    for (const std::size_t l : out_[static_cast<std::size_t>(from)]) {
      if (links_[l].to != to) continue;
      if (!dual) links_[l] = Link{from, to, word, false};
      return l;
    }
    links_.push_back(Link{from, to, word, dual});
    out_[static_cast<std::size_t>(from)].push_back(links_.size() - 1);
    return links_.size() - 1;
  }

  cv::Size size_;
  std::vector<Node> nodes_;
  std::vector<Link> links_;
  std::vector<std::vector<std::size_t>> out_;
};

}  // namespace sensorimotor::topomap
