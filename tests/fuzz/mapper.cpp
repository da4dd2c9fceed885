// Fuzz target: sensorimotor::navigate::Mapper and EgomotionSampler (navigate/mapper.hpp): a
// fuzzed UnifiedCamera (images 24 to 64 px a side), a MotorVocabulary learned from a few fuzzed
// samples, fuzzed MapperParams (flow tracker, estimator, map image, builder, an optional compass;
// some invalid), then a guided run of frames of a moving synthetic scene (CV_8UC3 or CV_8UC1,
// sometimes empty, of another type or size) with fuzzed stamps (sometimes not increasing, NaN,
// huge), fed to a Mapper and to a twin EgomotionSampler; finish() at the end.
//
// Contract: InvalidArgument naming the function called (the constructors may name the validate()
// or the constructor they delegate to), thrown by Mapper::observe exactly when the twin sampler
// throws, and changing nothing; or: a sample when present is finite with |T_y| <= 1 + 1e-9;
// Mapper::last_word() is the vocabulary's classify() of the sample (nothing without one); the
// map's invariants as in topomap_graph (links join different existing nodes, one per ordered
// pair, a chain of learned links i − 1 → i with duals back carrying the vocabulary's dual word);
// node_frames() one per node, strictly increasing, each at most the last observed frame, and
// each node holds the map image of the frame node_frames() names.

#include "fuzz_support.hpp"

#include <sensorimotor/navigate/mapper.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace nav = sensorimotor::navigate;
namespace ego = sensorimotor::egomotion;
namespace topo = sensorimotor::topomap;
namespace voc = sensorimotor::vocabulary;
namespace robot = sensorimotor::robot;

namespace {

constexpr double kPi = 3.14159265358979323846;

void check_map(const nav::Mapper& mapper, const std::vector<cv::Mat>& images) {
  const topo::TopologicalMap& m = mapper.map();
  std::set<std::pair<int, int>> pairs;
  for (const topo::Link& l : m.links()) {
    fz::require(l.from >= 0 && l.from < m.size() && l.to >= 0 && l.to < m.size() && l.from != l.to, "links join different existing nodes");
    fz::require(pairs.insert({l.from, l.to}).second, "at most one link per ordered pair");
    fz::require(l.dual ? l.to == l.from - 1 : l.to == l.from + 1, "learned links run i - 1 -> i, duals back");
    fz::require(l.word >= 0 && l.word < mapper.vocabulary().size(), "a link's word is a word of the vocabulary");
    if (l.dual) {
      const std::optional<std::size_t> forward = m.find_link(l.to, l.from);
      fz::require(forward.has_value() && mapper.vocabulary().dual(m.links()[*forward].word) == l.word, "a dual link carries the dual word");
    }
  }
  for (int i = 1; i < m.size(); ++i) fz::require(m.find_link(i - 1, i).has_value(), "the nodes form a chain");
  const std::vector<long long>& frames = mapper.node_frames();
  fz::require(frames.size() == static_cast<std::size_t>(m.size()), "node_frames() holds one frame per node");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    fz::require(frames[i] >= 0 && frames[i] < static_cast<long long>(images.size()), "a node's frame was observed",
                std::to_string(frames[i]) + " of " + std::to_string(images.size()));
    if (i > 0) fz::require(frames[i] > frames[i - 1], "node_frames() is strictly increasing",
                           std::to_string(frames[i - 1]) + ", " + std::to_string(frames[i]));
    fz::require(fz::same_pixels(m.node(static_cast<int>(i)).image, images[static_cast<std::size_t>(frames[i])]),
                "a node holds the map image of its frame");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const cv::Size frame_size(in.integer(24, 64), in.integer(24, 64));
  ego::UnifiedCamera::Params cp;
  cp.cx = frame_size.width / 2.0 + in.finite(-4.0, 4.0);
  cp.cy = frame_size.height / 2.0 + in.finite(-4.0, 4.0);
  cp.fx = cp.fy = in.finite(5.0, 40.0);
  cp.l = in.finite(0.0, 1.0);
  cp.m = in.finite(0.0, 1.0);
  cp.ring_inner = in.finite(0.0, 8.0);
  cp.ring_outer = cp.ring_inner + in.finite(2.0, 40.0);
  if (in.chance(8)) cp.ring_outer = in.number(-1.0, 40.0);
  std::optional<ego::UnifiedCamera> camera;
  if (!fz::attempt([&] { camera.emplace(cp); }, {"UnifiedCamera::Params::validate"})) return 0;

  // A vocabulary from a few samples (T_y, ω_z).
  const Eigen::Index n = in.integer(2, 24);
  Eigen::MatrixXd samples(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    samples(i, 0) = in.finite(-1.0, 1.0);
    samples(i, 1) = in.finite(-1.5, 1.5);
  }
  std::optional<voc::MotorVocabulary> vocabulary;
  if (!fz::attempt([&] { vocabulary.emplace(voc::MotorVocabulary::learn(samples, in.integer(1, 4), in.bits(4), 1)); },
                   {"MotorVocabulary::learn"})) {
    return 0;
  }

  nav::MapperParams p;
  ego::FlowTracker::Params& fl = p.egomotion.flow;
  fl.grid_step = in.integer(3, 12);
  fl.window = 2 * in.integer(2, 5) + 1;
  fl.levels = in.integer(0, 2);
  fl.max_count = in.integer(1, 20);
  fl.good_features = in.chance(40);
  fl.max_features = in.integer(1, 100);
  if (in.chance(12)) fl.window = in.count_int(5, 11);
  ego::EgomotionEstimator::Params& ep = p.egomotion.estimator;
  ep.max_iterations = in.integer(1, 20);
  ep.min_vectors = static_cast<std::size_t>(in.integer(5, 20));
  if (in.chance(40)) ep.mode = ego::EgomotionEstimator::Mode::general;
  if (in.chance(12)) ep.starts = in.count_int(1, 4);
  p.image.size = cv::Size(in.integer(2, 16), in.integer(2, 16));
  p.image.blur_sigma = in.chance(12) ? in.number(0.0, 4.0) : in.finite(0.0, 4.0);
  p.builder.ssd_threshold = in.chance(12) ? in.number(0.0, 0.1) : in.finite(1e-4, 0.1);
  p.builder.remove_mean = in.boolean();
  p.builder.change_persistence = in.chance(12) ? in.count_int(1, 4) : in.integer(1, 4);
  if (in.chance(80)) {
    topo::PanoramicCompass::Params c;
    c.image_size = in.chance(12) ? cv::Size(in.integer(1, 16), in.integer(1, 16)) : p.image.size;
    c.centre = cv::Point2d(p.image.size.width / 2.0, p.image.size.height / 2.0);
    c.r_min = in.finite(0.1, 3.0);
    c.r_max = c.r_min + in.finite(0.1, 6.0);
    c.rings = in.integer(1, 4);
    c.bins = in.integer(8, 64);
    c.max_angle = in.chance(12) ? in.number(0.0, kPi) : in.finite(0.05, kPi);
    p.compass = c;
  }
  std::optional<nav::Mapper> mapper;
  std::optional<nav::EgomotionSampler> twin;
  if (!fz::attempt(
          [&] {
            mapper.emplace(*camera, *vocabulary, p);
            twin.emplace(*camera, p.egomotion);
          },
          {"Mapper", "MapImageParams::validate", "MapBuilder", "TopologicalMap", "FlowTracker::Params::validate",
           "EgomotionEstimator::Params::validate", "PanoramicCompass::Params::validate"})) {
    return 0;
  }
  nav::MapImager imager(p.image);

  // The guided run.
  fz::Scene scene(in, frame_size);
  const int frames = in.integer(1, 12);
  std::vector<cv::Mat> images;  // the map image of every observed frame
  double stamp = in.finite(0.0, 10.0);
  cv::Point2d view(0.0, 0.0);
  const cv::Point2d speed(in.finite(-3.0, 3.0), in.finite(-3.0, 3.0));
  for (int k = 0; k < frames; ++k) {
    robot::Frame frame;
    cv::Mat rendered;
    view += speed + cv::Point2d(in.finite(-1.0, 1.0), in.finite(-1.0, 1.0));
    scene.render(k, view, 0.0, rendered);
    const int kind = in.integer(0, 15);
    if (kind == 0) {
      cv::cvtColor(rendered, rendered, cv::COLOR_BGR2GRAY);
    } else if (kind == 1) {
      rendered = in.image(in.image_type(CV_8UC3), in.chance(128) ? cv::Size(in.integer(0, 70), in.integer(0, 70)) : frame_size);
    }
    frame.image = rendered;
    if (in.chance(24)) {
      const int bad = in.integer(0, 2);
      stamp = bad == 0 ? in.number(-1.0, 1e9) : bad == 1 ? stamp - in.finite(0.0, 0.1) : stamp + std::abs(in.number(0.0, 1e-6));
    } else {
      stamp += in.finite(1e-3, 0.2);
    }
    frame.stamp = stamp;

    std::optional<Eigen::Vector2d> sample;
    const bool twin_ok = fz::attempt([&] { sample = twin->observe(frame); }, {"EgomotionSampler::observe"});
    const int nodes_before = mapper->map().size();
    std::optional<int> id;
    const bool ok = fz::attempt([&] { id = mapper->observe(frame); }, {"EgomotionSampler::observe"});
    fz::require(ok == twin_ok, "Mapper::observe throws exactly when EgomotionSampler::observe does");
    if (!ok) {
      fz::require(mapper->map().size() == nodes_before, "a throwing observe() inserts no node");
      continue;
    }
    images.push_back(imager.convert(frame.image).clone());
    if (sample) {
      fz::require(fz::all_finite(*sample) && std::abs(sample->x()) <= 1.0 + 1e-9, "a sample is finite with |T_y| <= 1",
                  fz::text(sample->x()) + ", " + fz::text(sample->y()));
      fz::require(mapper->last_word() == vocabulary->classify(*sample), "last_word() is the sample's word");
    } else {
      fz::require(!mapper->last_word().has_value(), "no sample, no word");
    }
    fz::require(mapper->map().size() == nodes_before + (id ? 1 : 0) && (!id || *id == nodes_before), "observe() returns the node it inserts");
    check_map(*mapper, images);
  }
  const int nodes_before = mapper->map().size();
  std::optional<int> id;
  fz::attempt([&] { id = mapper->finish(); }, {"Mapper::finish"});
  fz::require(mapper->map().size() == nodes_before + (id ? 1 : 0), "finish() returns the node it inserts");
  if (images.empty()) fz::require(!id.has_value(), "finish() without a frame inserts nothing");
  check_map(*mapper, images);
  if (fz::verbose()) std::fprintf(stderr, "mapper: %d frames, %zu observed, %d nodes\n", frames, images.size(), mapper->map().size());
  return 0;
}
