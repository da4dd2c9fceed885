#pragma once
/// \file
/// Navigating the topological map with motor words (003 §4): localise, plan, and run the
/// route's words one link at a time through the robot's camera and base.

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/navigate/map_image.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/mobile_base.hpp>
#include <sensorimotor/topomap/compass.hpp>
#include <sensorimotor/topomap/route_follower.hpp>
#include <sensorimotor/topomap/topological_map.hpp>
#include <sensorimotor/vocabulary/motor_vocabulary.hpp>

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace sensorimotor::navigate {

/// Parameters of Navigator.
struct NavigatorParams {
  MapImageParams image{};                      ///< as the map was built with
  topomap::RouteFollowerParams follower = default_follower();
  /// Heading hold (an addition to 003, see PanoramicCompass): on a word with |ω| below
  /// straight_omega the base turns by −steer_gain · heading_sign · (α − α*), α the compass angle
  /// of the live image to the nearer end of the link, while that end's SSD is at most hold_ssd
  /// (farther, α carries the parallax of the offset from the node and the held heading ran away:
  /// the word then runs open-loop, as in 003). Nothing: words run open-loop throughout.
  std::optional<topomap::PanoramicCompass::Params> compass;
  double heading_sign = 1.0;     ///< ±1: the robot's heading change (rad, counter-clockwise) per compass radian
  double steer_gain = 1.0;       ///< 1/s, in [0, 100]
  double hold_max_angle = 0.6;   ///< rad, >= 0: a larger compass angle is not held (the wrong node, or aliasing)
  double hold_ssd = 0.003;       ///< in (0, 1]: about 0.7 m from a node at MapImageParams' σ = 4 px
  double straight_omega = 0.05;  ///< rad/s, >= 0
  /// Lateral correction (an addition to 003, for a held word): α* = sgn(v) · clamp(atan(
  /// lateral_gain · ℓ), ±max_lateral_angle), so that a robot to one side of the line the
  /// demonstrator drove is steered back onto it, forward or backward. ℓ = −d_x sin β_f +
  /// d_y cos β_f is the live place's offset across the node's heading over the scene's depth,
  /// (d_x, d_y) PanoramicCompass::displacement() of the live strip against the nearer end of the
  /// link (turned back by α), β_f = forward_bearing. 0: α* = 0, the heading hold alone.
  double lateral_gain = 0.0;        ///< per unit of ℓ, in [0, 1000]
  double max_lateral_angle = 0.35;  ///< rad, in [0, π/2]
  /// The image angle β_f (rad, atan2(y − c_y, x − c_x) as displayed) at which the robot's
  /// forward axis appears: π/2 when forward is straight down the image (example 07's camera).
  double forward_bearing = 1.5707963267948966;
  /// A turn in place (with the compass) is followed on d = turn_ssd_scale · (1 − cos α), α the
  /// compass angle to the link's end, in the follower's SSD units: 0.3 matches the plain SSD of
  /// MapImageParams' σ = 4 px images near a node's heading (0.0012 at 5°), which saturates and
  /// wanders beyond 10°. > 0, finite.
  double turn_ssd_scale = 0.3;
  double search_omega = 0.2;     ///< rad/s the base turns in place while lost, finite
  /// After a re-localisation by the compass (which finds the place at any heading) the base
  /// turns in place, at −steer_gain · heading_sign · α capped at |search_omega| (uncapped when 0),
  /// until the compass angle α to the node is at most align_angle, so that the next word runs
  /// from the node's heading; at most max_lost_frames frames. rad, in (0, π].
  double align_angle = 0.05;
  /// A word with |v_x| + |v_y| < still_speed (m/s) and |ω| < still_omega (rad/s) does not
  /// move the robot ("stopped"): its link is passed at once, as its ends are one place.
  double still_speed = 0.01;
  double still_omega = 0.01;
  int max_frames = 5000;         ///< frames of one navigate() call, in [1, 10^8]
  int max_lost_frames = 200;     ///< frames lost in a row that end navigate(), in [1, 10^8]
  void validate() const;
  /// The follower's thresholds for MapImageParams' default smoothing (σ = 4 px): the SSD to a
  /// node is about 0.0005 at 0.3 m and 0.004 at 1 m in an indoor scene.
  static topomap::RouteFollowerParams default_follower();
};

/// What navigate() ended with.
enum class NavigationStatus {
  arrived,       ///< the goal node was reached
  unreachable,   ///< no route from the node the robot localised at to the goal
  lost,          ///< no node within lost_ssd for max_lost_frames frames
  timeout,       ///< max_frames frames without arriving
  stream_ended,  ///< the camera's stream ended
};

/// The outcome of navigate().
struct NavigationResult {
  NavigationStatus status = NavigationStatus::stream_ended;
  int start_node = -1;        ///< where the robot localised first (−1 before any frame)
  int frames = 0;             ///< frames read
  int relocalizations = 0;    ///< times the follower was lost and found itself again
  std::vector<int> reached;   ///< nodes reached, in order, the start node first
  [[nodiscard]] bool arrived() const { return status == NavigationStatus::arrived; }
};

/// Runs a motor program on the map (003 §4): the first frame is localised (the node of least
/// SSD), the route to the goal planned (fewest links), and each link's word w executed as the
/// base velocity (v, ω) = word_velocities[w] until the RouteFollower sees the SSD to the
/// link's end pass its valley; a lost robot turns in place at search_omega until it localises
/// again, and plans anew from there. The base is stopped on return. With a compass (not in 003,
/// which runs words open-loop) a straight word holds the heading of the nearer end of its link
/// and, with lateral_gain, steers back onto the demonstrated line; after a re-localisation by
/// the compass the base first turns to the node's heading (NavigatorParams).
///
/// Keeps a reference to the map, which must outlive the navigator.
class Navigator {
 public:
  using Params = NavigatorParams;

  /// \throws InvalidArgument on invalid params, no word velocities, a non-finite velocity, or a
  ///         map whose links use words without a velocity or whose image size is not params.image.size.
  Navigator(const topomap::TopologicalMap& map, std::vector<robot::PlanarVelocity> word_velocities,
            const Params& params = Params());

  /// The velocity of each word of `vocabulary`: v = speed · T_y, ω = ω_z of its centroid
  /// (T_y is the forward part of a unit translation, so a word of pure translation runs at
  /// `speed` m/s and a turn in place at its learned rate).
  /// \throws InvalidArgument when speed is not finite or not positive.
  [[nodiscard]] static std::vector<robot::PlanarVelocity> word_velocities(const vocabulary::MotorVocabulary& vocabulary,
                                                                          double speed);

  [[nodiscard]] const Params& params() const { return p_; }

  /// Drives the base to node `goal`, reading frames from `camera`. The base is stopped on
  /// return and when a frame throws.
  /// \throws InvalidArgument on an unknown goal, or a frame that is empty or of another type
  ///         (named by MapImager::convert).
  NavigationResult navigate(robot::Camera& camera, robot::MobileBase& base, int goal);

  /// As above, into a caller-owned result whose `reached` keeps its capacity: after the first
  /// frame (which localises and plans) a frame allocates nothing while `reached` fits its
  /// capacity and the route is not planned anew (a re-localisation plans). The nodes' compass
  /// strips are unwrapped when the navigator is built.
  void navigate(robot::Camera& camera, robot::MobileBase& base, int goal, NavigationResult& out);

 private:
  void run(robot::Camera& camera, robot::MobileBase& base, int goal, NavigationResult& result);
  robot::PlanarVelocity command(const topomap::RouteFollower::Step& step, const cv::Mat& image);
  const topomap::RouteFollower::Step& follow(const cv::Mat& image);
  const std::optional<topomap::CompassReading>& compass_reading(const cv::Mat& image, int node);
  double aligned_ssd(const cv::Mat& image, int node);
  bool relocalize(const cv::Mat& image, int goal);
  bool align(const cv::Mat& image, robot::MobileBase& base);

  const topomap::TopologicalMap* map_;
  std::vector<robot::PlanarVelocity> velocities_;
  Params p_;
  MapImager imager_;
  topomap::RouteFollower follower_;
  std::optional<topomap::PanoramicCompass> compass_;
  std::vector<DeepMat> node_strips_;  // the compass strip of each node
  DeepMat live_strip_, rotated_;
  // The compass angle of the live frame against a node, computed once a frame.
  struct CachedReading {
    std::uint64_t frame = 0;  // frame_count_ when computed (0: never)
    std::optional<topomap::CompassReading> reading;
  };
  std::vector<CachedReading> readings_;  // of each node
  std::uint64_t frame_count_ = 0;        // frames of run(), from 1
  std::uint64_t live_frame_ = 0;         // the frame live_strip_ was unwrapped from
  int align_ = -1;               // the node whose heading the base turns to (−1: none)
  int align_frames_ = 0;
  robot::Frame frame_;
};

}  // namespace sensorimotor::navigate
