#pragma once
/// \file
/// Global localisation on the topological map (003 §4: "the robot determines its initial
/// position"): the node whose image is nearest the current one in SSD.

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/topomap/topological_map.hpp>

#include <opencv2/core.hpp>

#include <limits>
#include <optional>

namespace sensorimotor::topomap {

/// The best node for an image, its SSD and the runner-up's (inf when the map has one node).
struct Localization {
  int node = 0;
  double ssd = 0.0;
  double second_ssd = std::numeric_limits<double>::infinity();
};

/// The node of least ssd(image, node image, remove_mean) (ties to the lower id), or nothing for an
/// empty map. O(nodes · pixels), no allocation.
/// \throws InvalidArgument when image is not CV_8UC1 of the map's image size.
[[nodiscard]] inline std::optional<Localization> localize(const TopologicalMap& map, const cv::Mat& image,
                                                          bool remove_mean = false) {
  check::image_type_size(image, CV_8UC1, map.image_size(), "topomap::localize", "image");
  if (map.size() == 0) return std::nullopt;
  Localization best{0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (const Node& n : map.nodes()) {
    const double d = ssd(image, n.image, remove_mean);
    if (d < best.ssd) {
      best.second_ssd = best.ssd;
      best.ssd = d;
      best.node = n.id;
    } else if (d < best.second_ssd) {
      best.second_ssd = d;
    }
  }
  return best;
}

}  // namespace sensorimotor::topomap
