#pragma once
/// \file
/// Following a planned route on the topological map from live images (003 §4, navigation):
/// run each link's motor word until the SSD to the link's end node passes its valley.

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/topomap/localizer.hpp>
#include <sensorimotor/topomap/planner.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/topomap/topological_map.hpp>
#include <sensorimotor/topomap/valley_detector.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

namespace sensorimotor::topomap {

/// Parameters of RouteFollower.
struct RouteFollowerParams {
  ValleyDetector::Params valley{};  ///< the arrival rule on ssd(live, next node)
  bool remove_mean = true;          ///< the SSD without the mean difference (lighting)
  double lost_ssd = 0.01;           ///< "near a node": ssd below this, in (0, 1]
  double relocalize_ssd = 0.005;    ///< a re-localisation is kept when its node is within this, in (0, 1]
  int lost_frames = 8;              ///< frames far from both ends of the link that make the robot lost, in [1, 10^6]
  int max_link_frames = 400;        ///< frames on one link after which it is lost, in [1, 10^7]
  /// The next node is missed (the robot is lost) when the SSD to it rose this far above a
  /// minimum that stayed above valley.max_minimum: the robot went past it, too far off. >= 0,
  /// infinity: never.
  double miss_rise = std::numeric_limits<double>::infinity();
  void validate() const {
    constexpr const char* fn = "RouteFollower::Params::validate";
    valley.validate();
    if (!(lost_ssd > 0.0 && lost_ssd <= 1.0)) check::fail(fn, "lost_ssd", "must be in (0, 1]", check::to_text(lost_ssd));
    if (!(relocalize_ssd > 0.0 && relocalize_ssd <= 1.0)) {
      check::fail(fn, "relocalize_ssd", "must be in (0, 1]", check::to_text(relocalize_ssd));
    }
    check::in_range(lost_frames, 1, 1000000, fn, "lost_frames");
    check::in_range(max_link_frames, 1, 10000000, fn, "max_link_frames");
    if (!(miss_rise >= 0.0)) check::fail(fn, "miss_rise", "must be >= 0 (or infinity)", check::to_text(miss_rise));
  }
};

/// Runs a route of the map link by link from live images (003 §4: "the robot executes the motor
/// program; it compares the current image with the images of the graph").
///
/// On link l = (a → b, word w) the follower emits w and feeds d_t = ssd(live_t, I_b) to a
/// ValleyDetector primed with ssd(I_a, I_b) (the robot set out from a): the robot has reached b
/// when d_t passed a clear-cut minimum followed by a persistent increase; it then runs b's
/// outgoing link of the route. The robot is lost when,
/// for lost_frames frames in a row, both ssd(live, I_a) and d_t exceed lost_ssd, when it missed
/// b (d_t rose miss_rise above a minimum that was not below valley.max_minimum), or after
/// max_link_frames frames on one link; it then re-localises (localize(): the node of least
/// SSD) and, when that node is within relocalize_ssd, plans again from it to the goal
/// (Status::relocalized). Otherwise it stays lost and tries again on every later frame.
/// advance() passes a link at once (the caller's word for it does not move the robot, e.g.
/// "stopped").
///
/// Keeps a reference to the map: the map must outlive the follower and not change while a
/// route runs.
class RouteFollower {
 public:
  using Params = RouteFollowerParams;

  enum class Status {
    idle,         ///< no route: start() was not called, or the goal was unreachable
    following,    ///< running `word` from `node` toward `next`
    relocalized,  ///< was lost, found itself at `node` and planned again; running `word`
    arrived,      ///< the goal was reached
    lost,         ///< no node within lost_ssd: no word
  };

  /// One frame's outcome. ssd_node and ssd_next are those of the live image to the link's ends
  /// (infinity when there is no link).
  struct Step {
    Status status = Status::idle;
    std::optional<int> word;  ///< the motor word to run now (following, relocalized)
    int node = -1;            ///< the last node reached (or re-localised at); the goal once arrived
    int next = -1;            ///< the node the robot is heading for; −1 without a link
    std::size_t link = 0;     ///< index in map.links() of the link being run (when next >= 0)
    double ssd_node = std::numeric_limits<double>::infinity();
    double ssd_next = std::numeric_limits<double>::infinity();
    int relocalizations = 0;  ///< re-localisations since start()
  };

  explicit RouteFollower(const TopologicalMap& map, const Params& params = Params())
      : map_(&map), p_(params), valley_(params.valley) {
    p_.validate();
  }

  [[nodiscard]] const Params& params() const { return p_; }
  [[nodiscard]] const Plan& route() const { return plan_; }
  [[nodiscard]] int goal() const { return goal_; }
  /// The last step (as the last update(), advance() or start() left it).
  [[nodiscard]] const Step& step() const { return step_; }

  /// Starts the route from → goal (plan()); returns its status. An unreachable goal leaves the
  /// follower idle; from == goal arrives at once.
  /// \throws InvalidArgument on an unknown node id.
  Plan::Status start(int from, int goal) {
    map_->check_node(from, "RouteFollower::start", "from");
    map_->check_node(goal, "RouteFollower::start", "goal");
    goal_ = goal;
    step_ = Step{};
    return begin(from);
  }

  /// Feeds one live image (CV_8UC1 of the map's image size); returns what to do. The reference
  /// is valid until the next call to update() or start().
  /// \throws InvalidArgument on another type or size.
  const Step& update(const cv::Mat& image) {
    check::image_type_size(image, CV_8UC1, map_->image_size(), "RouteFollower::update", "image");
    if (!running()) return advance_with(image, 0.0, 0.0);
    const Link& l = map_->links()[step_.link];
    return advance_with(image, ssd(image, map_->node(l.from).image, p_.remove_mean), ssd(image, map_->node(l.to).image, p_.remove_mean));
  }

  /// As update(image), with the caller's distances from `image` to the current link's ends
  /// (step().node and step().next) in place of ssd(), in the same units (e.g. ssd() after
  /// undoing the rotation a PanoramicCompass measures, so that the valley is one of place,
  /// not heading). Ignored unless running() (re-localisation uses ssd()).
  /// \throws InvalidArgument on an image of another type or size, or a distance that is not
  ///         finite or negative.
  const Step& update(const cv::Mat& image, double ssd_node, double ssd_next) {
    constexpr const char* fn = "RouteFollower::update";
    check::image_type_size(image, CV_8UC1, map_->image_size(), fn, "image");
    check::non_negative(ssd_node, fn, "ssd_node");
    check::non_negative(ssd_next, fn, "ssd_next");
    return advance_with(image, ssd_node, ssd_next);
  }

  /// True while a link runs (following or relocalized): update() then compares with its ends.
  [[nodiscard]] bool running() const { return step_.status == Status::following || step_.status == Status::relocalized; }

  /// Counts the current link's end as reached without a valley (a link whose word does not
  /// move the robot); returns the new step as update() would. Does nothing unless following.
  const Step& advance() {
    if (!running()) return step_;
    reach_next();
    return step_;
  }

  /// As update(), into a caller-owned step (the follower's own is left as update() leaves it).
  void update(const cv::Mat& image, Step& out) { out = update(image); }

 private:
  const Step& advance_with(const cv::Mat& image, double ssd_node, double ssd_next) {
    if (step_.status == Status::idle || step_.status == Status::arrived) return step_;
    if (step_.status == Status::lost) return relocalize(image);
    step_.ssd_node = ssd_node;
    step_.ssd_next = ssd_next;
    ++link_frames_;
    if (valley_.push(step_.ssd_next)) {
      reach_next();
      return step_;
    }
    far_frames_ = (step_.ssd_node > p_.lost_ssd && step_.ssd_next > p_.lost_ssd) ? far_frames_ + 1 : 0;
    const bool missed = valley_.minimum() > p_.valley.max_minimum && ssd_next > valley_.minimum() + p_.miss_rise;
    if (missed || far_frames_ >= p_.lost_frames || link_frames_ > p_.max_link_frames) return relocalize(image);
    if (step_.status == Status::relocalized) step_.status = Status::following;
    return step_;
  }

  void reach_next() {
    ++at_;
    if (at_ + 1 >= plan_.nodes.size()) {
      step_.status = Status::arrived;
      step_.node = goal_;
      step_.next = -1;
      step_.word.reset();
      return;
    }
    enter_link();
    step_.status = Status::following;
  }

  Plan::Status begin(int from) {
    plan_ = plan(*map_, from, goal_);
    if (!plan_.reachable()) {
      step_.status = Status::idle;
      step_.node = from;
      step_.next = -1;
      step_.word.reset();
      return plan_.status;
    }
    at_ = 0;
    if (plan_.links.empty()) {
      step_.status = Status::arrived;
      step_.node = goal_;
      step_.next = -1;
      step_.word.reset();
      return plan_.status;
    }
    enter_link();
    step_.status = Status::following;
    return plan_.status;
  }

  void enter_link() {
    step_.link = plan_.links[at_];
    const Link& l = map_->links()[step_.link];
    step_.node = l.from;
    step_.next = l.to;
    step_.word = l.word;
    step_.ssd_node = step_.ssd_next = std::numeric_limits<double>::infinity();
    valley_.reset();
    // The robot set out from l.from: the descent into l.to's valley counts from there.
    valley_.prime(ssd(map_->node(l.from).image, map_->node(l.to).image, p_.remove_mean));
    link_frames_ = 0;
    far_frames_ = 0;
  }

  const Step& relocalize(const cv::Mat& image) {
    const std::optional<Localization> here = localize(*map_, image, p_.remove_mean);
    if (here && here->ssd <= p_.relocalize_ssd) {
      const int relocalizations = step_.relocalizations + 1;
      begin(here->node);
      step_.relocalizations = relocalizations;
      if (step_.status == Status::following) step_.status = Status::relocalized;
      return step_;
    }
    step_.status = Status::lost;
    step_.word.reset();
    step_.next = -1;
    step_.ssd_node = here ? here->ssd : std::numeric_limits<double>::infinity();
    step_.ssd_next = std::numeric_limits<double>::infinity();
    return step_;
  }

  const TopologicalMap* map_;
  Params p_;
  ValleyDetector valley_;
  Plan plan_;
  int goal_ = -1;
  std::size_t at_ = 0;  // index in plan_.nodes of the last node reached
  long long link_frames_ = 0;
  int far_frames_ = 0;
  Step step_;
};

}  // namespace sensorimotor::topomap
