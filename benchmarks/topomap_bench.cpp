// topomap: the normalised SSD of two 166 × 166 grey images (003 §5's node size) against
// cv::norm(a, b, NORM_L2SQR), a memcpy of both images as the floor; and localisation of one
// image among 1000 nodes (1000 SSDs), against the same scan with cv::norm.
#include "bench_common.hpp"

#include <sensorimotor/topomap.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace sensorimotor::bench {
namespace {

cv::Mat grey(cv::Size size, std::uint64_t seed) {
  cv::Mat m(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

constexpr int kNodes = 1000;
const cv::Size kSize(166, 166);

const topomap::TopologicalMap& thousand_nodes() {
  static const topomap::TopologicalMap map = [] {
    topomap::TopologicalMap m(kSize);
    for (int i = 0; i < kNodes; ++i) m.add_node(grey(kSize, static_cast<std::uint64_t>(i + 1)));
    return m;
  }();
  return map;
}

const bool registered = [] {
  add("BM_Ssd/166x166", [](benchmark::State& state) {
    const cv::Mat a = grey(kSize, 1), b = grey(kSize, 2);
    const double expected = cv::norm(a, b, cv::NORM_L2SQR) / (static_cast<double>(a.total()) * 255.0 * 255.0);
    if (!check(state, std::abs(topomap::ssd(a, b) - expected) < 1e-12, "ssd differs from cv::norm")) return;
    for (auto _ : state) {
      double d = topomap::ssd(a, b);
      benchmark::DoNotOptimize(d);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * static_cast<std::int64_t>(a.total()));
  });
  // Peer: cv::norm(a, b, NORM_L2SQR), OpenCV's sum of squared differences.
  add("BM_Ssd_Peer/166x166", [](benchmark::State& state) {
    const cv::Mat a = grey(kSize, 1), b = grey(kSize, 2);
    if (!check(state, cv::norm(a, b, cv::NORM_L2SQR) > 0.0, "cv::norm returned 0 on different images")) return;
    for (auto _ : state) {
      double d = cv::norm(a, b, cv::NORM_L2SQR) / (static_cast<double>(a.total()) * 255.0 * 255.0);
      benchmark::DoNotOptimize(d);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * static_cast<std::int64_t>(a.total()));
  });
  add("BM_Ssd_Floor/166x166", [](benchmark::State& state) { memcpy_floor(state, 2 * static_cast<std::size_t>(kSize.area())); });

  add("BM_Localize/1000nodes", [](benchmark::State& state) {
    const topomap::TopologicalMap& map = thousand_nodes();
    const cv::Mat live = map.node(617).image.clone();
    const std::optional<topomap::Localization> l = topomap::localize(map, live);
    if (!check(state, l && l->node == 617 && l->ssd == 0.0, "localize did not find the node")) return;
    for (auto _ : state) {
      std::optional<topomap::Localization> r = topomap::localize(map, live);
      benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kNodes);
  });
  // Peer: the same scan over the nodes with cv::norm(NORM_L2SQR).
  add("BM_Localize_Peer/1000nodes", [](benchmark::State& state) {
    const topomap::TopologicalMap& map = thousand_nodes();
    const cv::Mat live = map.node(617).image.clone();
    const auto scan = [&] {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (const topomap::Node& n : map.nodes()) {
        const double d = cv::norm(live, n.image, cv::NORM_L2SQR);
        if (d < best_d) {
          best_d = d;
          best = n.id;
        }
      }
      return best;
    };
    if (!check(state, scan() == 617, "the cv::norm scan did not find the node")) return;
    for (auto _ : state) {
      int r = scan();
      benchmark::DoNotOptimize(r);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kNodes);
  });
  add("BM_Localize_Floor/1000nodes", [](benchmark::State& state) {
    memcpy_floor(state, static_cast<std::size_t>(kNodes) * static_cast<std::size_t>(kSize.area()));
  });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
