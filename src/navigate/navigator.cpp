// The navigation loop of 003 §4: localise, plan, run the route's motor words.
#include <sensorimotor/navigate/navigator.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/core/image.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace sensorimotor::navigate {

topomap::RouteFollowerParams NavigatorParams::default_follower() {
  topomap::RouteFollowerParams p;
  p.valley.depth = 0.0003;
  p.valley.rise = 0.00005;
  p.valley.max_minimum = 0.002;
  p.valley.persistence = 1;
  p.valley.shallow_rise = 0.0004;
  p.lost_ssd = 0.004;
  p.relocalize_ssd = 0.0015;
  p.miss_rise = 0.002;
  p.lost_frames = 12;
  p.max_link_frames = 600;
  return p;
}

void NavigatorParams::validate() const {
  constexpr const char* fn = "NavigatorParams::validate";
  image.validate();
  follower.validate();
  if (compass) compass->validate();
  if (heading_sign != 1.0 && heading_sign != -1.0) check::fail(fn, "heading_sign", "must be 1 or -1", check::to_text(heading_sign));
  check::finite(hold_max_angle, fn, "hold_max_angle");
  check::non_negative(hold_max_angle, fn, "hold_max_angle");
  check::finite(steer_gain, fn, "steer_gain");
  check::in_range(steer_gain, 0.0, 100.0, fn, "steer_gain");
  check::finite(straight_omega, fn, "straight_omega");
  check::non_negative(straight_omega, fn, "straight_omega");
  check::finite(lateral_gain, fn, "lateral_gain");
  check::in_range(lateral_gain, 0.0, 1000.0, fn, "lateral_gain");
  check::finite(max_lateral_angle, fn, "max_lateral_angle");
  check::in_range(max_lateral_angle, 0.0, 1.5707963267948966, fn, "max_lateral_angle");
  check::finite(hold_ssd, fn, "hold_ssd");
  if (!(hold_ssd > 0.0 && hold_ssd <= 1.0)) check::fail(fn, "hold_ssd", "must be in (0, 1]", check::to_text(hold_ssd));
  check::finite(forward_bearing, fn, "forward_bearing");
  check::finite(search_omega, fn, "search_omega");
  check::finite(turn_ssd_scale, fn, "turn_ssd_scale");
  check::positive(turn_ssd_scale, fn, "turn_ssd_scale");
  check::finite(align_angle, fn, "align_angle");
  if (!(align_angle > 0.0 && align_angle <= 3.14159265358979323846)) check::fail(fn, "align_angle", "must be in (0, pi]", check::to_text(align_angle));
  check::finite(still_speed, fn, "still_speed");
  check::non_negative(still_speed, fn, "still_speed");
  check::finite(still_omega, fn, "still_omega");
  check::non_negative(still_omega, fn, "still_omega");
  check::in_range(max_frames, 1, 100000000, fn, "max_frames");
  check::in_range(max_lost_frames, 1, 100000000, fn, "max_lost_frames");
  if (compass && compass->image_size != image.size) {
    check::fail(fn, "compass.image_size", "must equal image.size (" + check::to_text(image.size) + ")",
                check::to_text(compass->image_size));
  }
}

Navigator::Navigator(const topomap::TopologicalMap& map, std::vector<robot::PlanarVelocity> word_velocities, const Params& params)
    : map_(&map), velocities_(std::move(word_velocities)), p_(params), imager_(params.image), follower_(map, params.follower) {
  constexpr const char* fn = "Navigator";
  p_.validate();
  if (velocities_.empty()) check::fail(fn, "word_velocities", "must hold at least one word", "none");
  for (std::size_t w = 0; w < velocities_.size(); ++w) {
    const robot::PlanarVelocity& v = velocities_[w];
    if (!std::isfinite(v.vx) || !std::isfinite(v.vy) || !std::isfinite(v.omega)) {
      check::fail(fn, "word_velocities[" + std::to_string(w) + "]", "must be finite", "a non-finite velocity");
    }
  }
  if (map.image_size() != p_.image.size) {
    check::fail(fn, "map", "must hold images of params.image.size (" + check::to_text(p_.image.size) + ")",
                check::to_text(map.image_size()));
  }
  for (const topomap::Link& l : map.links()) {
    if (l.word >= static_cast<int>(velocities_.size())) {
      check::fail(fn, "word_velocities", "must hold a velocity for every word of the map's links (word " + std::to_string(l.word) + ")",
                  std::to_string(velocities_.size()) + " velocities");
    }
  }
  if (p_.compass) {
    compass_.emplace(*p_.compass);
    // Every node's strip now, so that a step allocates nothing when it meets a new node.
    node_strips_.resize(static_cast<std::size_t>(map.size()));
    readings_.resize(static_cast<std::size_t>(map.size()));
    for (int n = 0; n < map.size(); ++n) compass_->unwrap(map.node(n).image, node_strips_[static_cast<std::size_t>(n)]);
  }
}

std::vector<robot::PlanarVelocity> Navigator::word_velocities(const vocabulary::MotorVocabulary& vocabulary, double speed) {
  constexpr const char* fn = "Navigator::word_velocities";
  check::finite(speed, fn, "speed");
  check::positive(speed, fn, "speed");
  std::vector<robot::PlanarVelocity> out;
  out.reserve(static_cast<std::size_t>(vocabulary.size()));
  for (const vocabulary::MotorWord& w : vocabulary.words()) out.push_back({speed * w.centroid.x(), 0.0, w.centroid.y()});
  return out;
}

const std::optional<topomap::CompassReading>& Navigator::compass_reading(const cv::Mat& image, int node) {
  // A node added to the map after construction gets its strip on first use.
  if (node_strips_.size() < static_cast<std::size_t>(map_->size())) {
    node_strips_.resize(static_cast<std::size_t>(map_->size()));
    readings_.resize(static_cast<std::size_t>(map_->size()));
  }
  cv::Mat& strip = node_strips_[static_cast<std::size_t>(node)];
  if (strip.empty()) compass_->unwrap(map_->node(node).image, strip);
  if (live_frame_ != frame_count_) {
    compass_->unwrap(image, live_strip_);
    live_frame_ = frame_count_;
  }
  // follow(), relocalize(), align() and command() ask for the same node on one frame.
  CachedReading& cached = readings_[static_cast<std::size_t>(node)];
  if (cached.frame != frame_count_) {
    cached.reading = compass_->rotation(live_strip_, strip);
    cached.frame = frame_count_;
  }
  return cached.reading;
}

double Navigator::aligned_ssd(const cv::Mat& image, int node) {
  const cv::Mat& reference = map_->node(node).image;
  const std::optional<topomap::CompassReading> r = compass_reading(image, node);
  if (!r) return topomap::ssd(image, reference, p_.follower.remove_mean);
  // live(φ) = node(φ − α), φ clockwise as displayed: turn the live image back by α, which
  // rotate_gray counts counter-clockwise as displayed.
  rotate_gray(image, p_.compass->centre, r->angle, rotated_);
  return topomap::ssd(rotated_, reference, p_.follower.remove_mean);
}

bool Navigator::relocalize(const cv::Mat& image, int goal) {
  int best = -1;
  double best_ssd = std::numeric_limits<double>::infinity();
  for (int n = 0; n < map_->size(); ++n) {
    const double d = aligned_ssd(image, n);
    if (d < best_ssd) {
      best_ssd = d;
      best = n;
    }
  }
  if (best < 0 || best_ssd > p_.follower.relocalize_ssd) return false;
  return follower_.start(best, goal) == topomap::Plan::Status::ok;
}

const topomap::RouteFollower::Step& Navigator::follow(const cv::Mat& image) {
  const topomap::RouteFollower::Step& now = follower_.step();
  if (!compass_ || !follower_.running()) return follower_.update(image);
  const robot::PlanarVelocity& v = velocities_[static_cast<std::size_t>(*now.word)];
  const int node = now.node, next = now.next;
  if (std::abs(v.vx) + std::abs(v.vy) < p_.still_speed) {
    // A turn in place reaches its node by heading: the valley of turn_ssd_scale (1 − cos α), α
    // the compass angle to the node, and the place's SSD to the start (so the robot is not
    // lost mid-turn, where the plain SSD to both ends saturates and wanders).
    const std::optional<topomap::CompassReading> r = compass_reading(image, next);
    if (!r) return follower_.update(image);
    const double heading = p_.turn_ssd_scale * (1.0 - std::cos(r->angle));
    return follower_.update(image, aligned_ssd(image, node), heading);
  }
  return follower_.update(image, aligned_ssd(image, node), aligned_ssd(image, next));
}

robot::PlanarVelocity Navigator::command(const topomap::RouteFollower::Step& step, const cv::Mat& image) {
  robot::PlanarVelocity v = velocities_[static_cast<std::size_t>(*step.word)];
  if (!compass_ || std::abs(v.omega) >= p_.straight_omega || step.next < 0) return v;
  const bool to_node = step.ssd_node <= step.ssd_next;
  const int reference = to_node ? step.node : step.next;
  const std::optional<topomap::CompassReading> r = compass_reading(image, reference);
  if (!r || std::abs(r->angle) > p_.hold_max_angle) return v;
  // Farther from both ends the compass angle carries the parallax of the offset: open-loop.
  const double reference_ssd = to_node ? step.ssd_node : step.ssd_next;
  if (reference_ssd > p_.hold_ssd) return v;
  double target = 0.0;
  if (p_.lateral_gain > 0.0 && std::abs(v.vx) >= p_.still_speed) {
    const std::optional<topomap::DisplacementReading> d =
        compass_->displacement(live_strip_, node_strips_[static_cast<std::size_t>(reference)], r->angle);
    if (d) {
      const double across = -d->x * std::sin(p_.forward_bearing) + d->y * std::cos(p_.forward_bearing);
      const double turn = std::clamp(std::atan(p_.lateral_gain * across), -p_.max_lateral_angle, p_.max_lateral_angle);
      target = v.vx > 0.0 ? turn : -turn;
    }
  }
  v.omega -= p_.steer_gain * p_.heading_sign * (r->angle - target);
  return v;
}

bool Navigator::align(const cv::Mat& image, robot::MobileBase& base) {
  if (align_ < 0) return false;
  const std::optional<topomap::CompassReading> r = compass_reading(image, align_);
  const double rate = r ? p_.steer_gain * std::abs(r->angle) : 0.0;
  if (!r || std::abs(r->angle) <= p_.align_angle || !(rate > 0.0) || ++align_frames_ > p_.max_lost_frames) {
    align_ = -1;
    return false;
  }
  const double cap = std::abs(p_.search_omega) > 0.0 ? std::abs(p_.search_omega) : rate;
  base.command_velocity({0.0, 0.0, -p_.heading_sign * (r->angle > 0.0 ? 1.0 : -1.0) * std::min(rate, cap)});
  return true;
}

NavigationResult Navigator::navigate(robot::Camera& camera, robot::MobileBase& base, int goal) {
  NavigationResult result;
  navigate(camera, base, goal, result);
  return result;
}

void Navigator::navigate(robot::Camera& camera, robot::MobileBase& base, int goal, NavigationResult& out) {
  map_->check_node(goal, "Navigator::navigate", "goal");
  out.status = NavigationStatus::stream_ended;
  out.start_node = -1;
  out.frames = 0;
  out.relocalizations = 0;
  out.reached.clear();
  align_ = -1;
  try {
    run(camera, base, goal, out);
  } catch (...) {
    base.stop();  // a bad frame ends the run: the base must not keep its last command
    throw;
  }
}

void Navigator::run(robot::Camera& camera, robot::MobileBase& base, int goal, NavigationResult& result) {
  int lost_frames = 0, follower_relocalizations = 0;
  bool started = false;
  while (result.frames < p_.max_frames) {
    if (!camera.grab_into(frame_)) {
      result.status = NavigationStatus::stream_ended;
      base.stop();
      return;
    }
    ++result.frames;
    const cv::Mat& image = imager_.convert(frame_.image);
    ++frame_count_;  // a new frame: the compass strip and readings of the last are stale
    if (!started) {
      // The map is not empty (goal is one of its nodes), so localize() has an answer.
      const std::optional<topomap::Localization> here = topomap::localize(*map_, image, p_.follower.remove_mean);
      result.start_node = here->node;
      result.reached.push_back(here->node);
      started = true;
      if (follower_.start(here->node, goal) != topomap::Plan::Status::ok) {
        result.status = NavigationStatus::unreachable;
        base.stop();
        return;
      }
      if (here->node == goal) {
        result.status = NavigationStatus::arrived;
        base.stop();
        return;
      }
    }
    if (align(image, base)) continue;
    const int last_node = result.reached.back();
    const topomap::RouteFollower::Step& step = follow(image);
    result.relocalizations += step.relocalizations - follower_relocalizations;
    follower_relocalizations = step.relocalizations;
    if (step.status != topomap::RouteFollower::Status::lost && step.node != last_node) result.reached.push_back(step.node);
    switch (step.status) {
      case topomap::RouteFollower::Status::arrived:
        result.status = NavigationStatus::arrived;
        base.stop();
        return;
      case topomap::RouteFollower::Status::idle:
        result.status = NavigationStatus::unreachable;
        base.stop();
        return;
      case topomap::RouteFollower::Status::lost:
        if (compass_ && relocalize(image, goal)) {
          ++result.relocalizations;
          const topomap::RouteFollower::Step& again = follower_.step();
          if (again.node != result.reached.back()) result.reached.push_back(again.node);
          if (again.status == topomap::RouteFollower::Status::arrived) {
            result.status = NavigationStatus::arrived;
            base.stop();
            return;
          }
          lost_frames = 0;
          follower_relocalizations = again.relocalizations;  // start() counted the follower's anew
          // The place was found at any heading: turn to the node's before its word runs.
          align_ = again.node;
          align_frames_ = 0;
          if (!align(image, base)) base.command_velocity(command(again, image));
          break;
        }
        if (++lost_frames >= p_.max_lost_frames) {
          result.status = NavigationStatus::lost;
          base.stop();
          return;
        }
        base.command_velocity({0.0, 0.0, p_.search_omega});
        break;
      case topomap::RouteFollower::Status::following:
      case topomap::RouteFollower::Status::relocalized: {
        lost_frames = 0;
        const robot::PlanarVelocity& v = velocities_[static_cast<std::size_t>(*step.word)];
        if (std::abs(v.vx) + std::abs(v.vy) < p_.still_speed && std::abs(v.omega) < p_.still_omega) {
          // A word that does not move the robot ("stopped"): its link's ends are one place.
          const topomap::RouteFollower::Step& passed = follower_.advance();
          if (passed.status == topomap::RouteFollower::Status::arrived) {
            result.reached.push_back(passed.node);
            result.status = NavigationStatus::arrived;
            base.stop();
            return;
          }
          result.reached.push_back(passed.node);
        }
        base.command_velocity(command(follower_.step(), image));
        break;
      }
    }
  }
  result.status = NavigationStatus::timeout;
  base.stop();
}

}  // namespace sensorimotor::navigate
