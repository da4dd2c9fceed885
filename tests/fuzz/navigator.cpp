// Fuzz target: sensorimotor::navigate::Navigator (navigate/navigator.hpp): a fuzzed map (up to 6
// nodes whose images are MapImager's of fuzzed "place" frames, up to 12 links), fuzzed word
// velocities (sometimes none, too few or not finite), fuzzed NavigatorParams (some invalid, an
// optional compass), then navigate(camera, base, goal) with a fuzzed goal, a camera that serves
// the places' frames, re-lit copies of them and unrelated frames (CV_8UC3 or CV_8UC1 of any size,
// sometimes empty or of another type, fuzzed stamps) and sometimes ends its stream, and a base that
// records every command. max_frames <= 50.
//
// Contract: InvalidArgument naming the constructor or a validate() it delegates to (Navigator,
// NavigatorParams::validate, MapImageParams::validate, RouteFollower::Params::validate,
// ValleyDetector::Params::validate, PanoramicCompass::Params::validate), thrown exactly for no or
// too few or non-finite velocities, a map of another image size, bad params; navigate() throws
// (Navigator::navigate, MapImager::convert) exactly on an unknown goal or when the frame it read
// last was empty or of another type; or: a result whose status is one of the enum's, frames <=
// max_frames and the frames the camera served, stream_ended exactly when the camera's stream
// ended, timeout exactly at max_frames, reached non-empty exactly when a frame was read and made
// of node ids, start_node its first (−1 before any frame), arrived ending at the goal,
// relocalizations >= 0; every command the base got finite, and the last one zero.

#include "fuzz_support.hpp"

#include <sensorimotor/navigate/navigator.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace nav = sensorimotor::navigate;
namespace topo = sensorimotor::topomap;
namespace robot = sensorimotor::robot;

namespace {

constexpr double kPi = 3.14159265358979323846;

class FuzzCamera final : public robot::Camera {
 public:
  FuzzCamera(fz::Input& in, const std::vector<cv::Mat>& places, cv::Size size) : in_(in), places_(places), size_(size) {}

  bool grab_into(robot::Frame& frame) override {
    if (ended_ || in_.chance(6)) {
      ended_ = true;
      return false;
    }
    const int kind = in_.integer(0, 7);
    cv::Mat image;
    if (kind <= 3) {
      image = places_[in_.index(places_.size())];
    } else if (kind == 4) {
      cv::add(places_[in_.index(places_.size())], cv::Scalar::all(in_.integer(0, 30)), image);
    } else if (kind == 5) {
      image = in_.image(in_.boolean() ? CV_8UC3 : CV_8UC1, cv::Size(in_.integer(1, 24), in_.integer(1, 24)));
    } else if (kind == 6 && in_.chance(128)) {
      image = in_.image(in_.image_type(CV_8UC3), cv::Size(in_.integer(0, 12), in_.integer(0, 12)));
    } else {
      image = places_[in_.index(places_.size())];
    }
    last_bad_ = image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1);
    image.copyTo(frame.image);
    if (image.empty()) frame.image.release();
    stamp_ += in_.chance(16) ? in_.number(-1.0, 1.0) : in_.finite(0.001, 0.2);
    frame.stamp = stamp_;
    ++served_;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return size_; }

  bool ended_ = false;
  bool last_bad_ = false;
  int served_ = 0;

 private:
  fz::Input& in_;
  const std::vector<cv::Mat>& places_;
  cv::Size size_;
  double stamp_ = 0.0;
};

class RecordingBase final : public robot::MobileBase {
 public:
  void command_velocity(const robot::PlanarVelocity& v) override {
    fz::require(std::isfinite(v.vx) && std::isfinite(v.vy) && std::isfinite(v.omega), "every base command is finite",
                fz::text(v.vx) + ", " + fz::text(v.vy) + ", " + fz::text(v.omega));
    commands.push_back(v);
  }
  std::vector<robot::PlanarVelocity> commands;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  nav::NavigatorParams p;
  p.image.size = cv::Size(in.integer(2, 12), in.integer(2, 12));
  p.image.blur_sigma = in.chance(12) ? in.number(-1.0, 70.0) : in.finite(0.0, 4.0);

  // The places and the map of their images.
  nav::MapImager imager(nav::MapImageParams{p.image.size, std::isfinite(p.image.blur_sigma) && p.image.blur_sigma >= 0.0 &&
                                                                  p.image.blur_sigma <= 64.0
                                                              ? p.image.blur_sigma
                                                              : 0.0});
  const cv::Size map_size = in.chance(8) ? cv::Size(in.integer(1, 12), in.integer(1, 12)) : p.image.size;
  topo::TopologicalMap map(map_size);
  const int nodes = in.integer(1, 6);
  std::vector<cv::Mat> places;
  for (int i = 0; i < nodes; ++i) {
    cv::Mat frame;
    if (i > 0 && in.chance(60)) {
      cv::add(places[in.index(places.size())], cv::Scalar::all(in.integer(0, 20)), frame);
    } else {
      frame = in.image(in.boolean() ? CV_8UC3 : CV_8UC1, cv::Size(in.integer(1, 24), in.integer(1, 24)));
    }
    places.push_back(frame);
    cv::Mat node = imager.convert(frame).clone();
    if (node.size() != map_size) cv::resize(node, node, map_size, 0, 0, cv::INTER_AREA);
    map.add_node(node);
  }
  const int links = in.integer(0, 12);
  int max_word = -1;
  for (int l = 0; l < links; ++l) {
    const int from = in.integer(0, nodes - 1), to = in.integer(0, nodes - 1), word = in.integer(0, 5);
    const std::optional<int> dual = in.boolean() ? std::optional<int>(in.integer(0, 5)) : std::nullopt;
    if (from == to) continue;
    map.add_link(from, to, word, dual);
  }
  for (const topo::Link& l : map.links()) max_word = std::max(max_word, l.word);

  // Word velocities: one per word of the map, sometimes too few, none, or not finite.
  std::size_t n_velocities = static_cast<std::size_t>(max_word + 1);
  if (in.chance(10)) n_velocities = in.index(7);
  if (n_velocities == 0 && !in.chance(10)) n_velocities = 1;
  std::vector<robot::PlanarVelocity> velocities(n_velocities);
  bool finite_velocities = true;
  for (robot::PlanarVelocity& v : velocities) {
    const int kind = in.integer(0, 3);
    if (kind == 0) {
      v = {0.0, 0.0, 0.0};  // a still word
    } else if (kind == 1) {
      v = {0.0, 0.0, in.finite(-1.0, 1.0)};  // a turn in place
    } else {
      v = {in.finite(-0.5, 0.5), in.chance(40) ? in.finite(-0.2, 0.2) : 0.0, in.finite(-0.1, 0.1)};
    }
    if (in.chance(6)) v.omega = in.number(-1.0, 1.0);
    finite_velocities = finite_velocities && std::isfinite(v.vx) && std::isfinite(v.vy) && std::isfinite(v.omega);
  }

  // Params: mostly valid, sometimes not.
  const bool wild = in.chance(24);
  topo::RouteFollowerParams& f = p.follower;
  if (in.boolean()) {
    f.valley.depth = wild ? in.number(0.0, 0.01) : in.finite(0.0, 0.01);
    f.valley.rise = in.finite(0.0, 0.005);
    f.valley.persistence = wild ? in.count_int(1, 3) : in.integer(1, 3);
    f.valley.max_minimum = in.boolean() ? in.finite(0.0, 0.05) : INFINITY;
    f.valley.shallow_rise = wild ? in.number(0.0, 0.01) : (in.boolean() ? f.valley.rise + in.finite(0.0, 0.005) : INFINITY);
    f.remove_mean = in.boolean();
    f.lost_ssd = wild ? in.number(0.0, 0.1) : in.finite(1e-4, 0.1);
    f.relocalize_ssd = in.finite(1e-4, 0.05);
    f.lost_frames = in.integer(1, 8);
    f.max_link_frames = wild ? in.count_int(1, 30) : in.integer(1, 30);
    f.miss_rise = in.boolean() ? in.finite(0.0, 0.01) : INFINITY;
  }
  if (in.chance(120)) {
    topo::PanoramicCompass::Params c;
    c.image_size = in.chance(8) ? cv::Size(in.integer(1, 12), in.integer(1, 12)) : p.image.size;
    c.centre = cv::Point2d(in.finite(0.0, p.image.size.width), in.finite(0.0, p.image.size.height));
    c.r_min = wild ? in.number(0.0, 4.0) : in.finite(0.1, 4.0);
    c.r_max = c.r_min + in.finite(0.1, 6.0);
    c.rings = in.integer(1, 4);
    c.bins = in.integer(8, 64);
    c.max_angle = in.finite(0.05, kPi);
    p.compass = c;
  }
  p.heading_sign = wild && in.chance(60) ? in.number(-1.0, 1.0) : (in.boolean() ? 1.0 : -1.0);
  p.steer_gain = wild ? in.number(0.0, 100.0) : in.finite(0.0, 100.0);
  p.straight_omega = wild ? in.number(0.0, 0.2) : in.finite(0.0, 0.2);
  p.lateral_gain = wild ? in.number(0.0, 1000.0) : (in.boolean() ? in.finite(0.0, 20.0) : 0.0);
  p.max_lateral_angle = wild ? in.number(0.0, 2.0) : in.finite(0.0, 1.5);
  p.hold_ssd = wild ? in.number(0.0, 1.0) : (in.boolean() ? in.finite(1e-4, 1.0) : 1.0);
  p.forward_bearing = wild ? in.number(-10.0, 10.0) : in.finite(-4.0, 4.0);
  p.turn_ssd_scale = wild ? in.number(0.0, 10.0) : in.finite(1e-3, 10.0);
  p.align_angle = wild ? in.number(0.0, 4.0) : in.finite(1e-3, kPi);
  p.search_omega = wild ? in.number(-1.0, 1.0) : in.finite(-1.0, 1.0);
  p.still_speed = wild ? in.number(0.0, 0.05) : in.finite(0.0, 0.05);
  p.still_omega = wild ? in.number(0.0, 0.05) : in.finite(0.0, 0.05);
  p.max_frames = wild ? static_cast<int>(std::min<long long>(in.count(1, 50), 50)) : in.integer(1, 50);
  p.max_lost_frames = wild ? in.count_int(1, 20) : in.integer(1, 20);

  std::optional<nav::Navigator> navigator;
  const bool built = fz::attempt([&] { navigator.emplace(map, velocities, p); },
                                 {"Navigator", "NavigatorParams::validate", "MapImageParams::validate", "RouteFollower::Params::validate",
                                  "ValleyDetector::Params::validate", "PanoramicCompass::Params::validate"});
  if (built) {
    fz::require(!velocities.empty() && finite_velocities && static_cast<int>(velocities.size()) > max_word && map_size == p.image.size,
                "the navigator accepts only a velocity per word, all finite, and a map of params.image.size");
  } else {
    return 0;
  }

  const int goal = in.chance(16) ? in.integer(-2, nodes + 1) : in.integer(0, nodes - 1);
  FuzzCamera camera(in, places, p.image.size);
  RecordingBase base;
  nav::NavigationResult result;
  const bool ok = fz::attempt([&] { result = navigator->navigate(camera, base, goal); }, {"Navigator::navigate", "MapImager::convert"});
  if (fz::verbose()) {
    std::fprintf(stderr, "navigator: %d nodes, %zu links, goal %d, %d frames served, %s\n", nodes, map.links().size(), goal, camera.served_,
                 ok ? "returned" : "threw");
  }
  const bool good_goal = goal >= 0 && goal < nodes;
  if (!ok) {
    fz::require(!good_goal ? camera.served_ == 0 : camera.last_bad_, "navigate() throws only on an unknown goal or a bad frame");
    return 0;
  }
  fz::require(good_goal && !camera.last_bad_, "navigate() throws on an unknown goal and a bad frame");
  const bool known = result.status == nav::NavigationStatus::arrived || result.status == nav::NavigationStatus::unreachable ||
                     result.status == nav::NavigationStatus::lost || result.status == nav::NavigationStatus::timeout ||
                     result.status == nav::NavigationStatus::stream_ended;
  fz::require(known, "the status is one of the enum's values");
  fz::require(result.frames >= 0 && result.frames <= p.max_frames, "frames <= max_frames");
  fz::require(result.frames == camera.served_, "frames counts the frames read");
  fz::require((result.status == nav::NavigationStatus::stream_ended) == camera.ended_, "stream_ended exactly when the stream ended");
  if (result.status == nav::NavigationStatus::timeout) fz::require(result.frames == p.max_frames, "timeout at max_frames");
  fz::require(result.reached.empty() == (result.frames == 0), "reached is non-empty exactly when a frame was read");
  fz::require(result.frames == 0 ? result.start_node == -1 : (result.start_node >= 0 && result.start_node < nodes && result.reached.front() == result.start_node),
              "start_node is a node id and reached's first");
  for (const int n : result.reached) fz::require(n >= 0 && n < nodes, "reached holds node ids");
  if (result.arrived()) fz::require(result.reached.back() == goal, "arrived ends at the goal");
  if (result.status == nav::NavigationStatus::lost) fz::require(result.frames >= p.max_lost_frames, "lost after max_lost_frames");
  fz::require(result.relocalizations >= 0, "relocalizations >= 0", std::to_string(result.relocalizations));
  fz::require(!base.commands.empty(), "navigate() commands the base (at least the stop)");
  const robot::PlanarVelocity& last = base.commands.back();
  fz::require(last.vx == 0.0 && last.vy == 0.0 && last.omega == 0.0, "the base is stopped on return");
  return 0;
}
