// navigate: the navigator in the rendered arena against the testbed's true poses: a map of a
// short demonstration (forward 2 m, a quarter turn left, forward 1.5 m), then a robot with
// wheel slip and heading noise driven from node 0 to the last node and back (dual words) must
// stand where the goal node's image was taken; on a map made by hand from known poses, an
// unreachable goal, an ended stream and a timeout are statuses that leave the base stopped;
// word_velocities against the closed form v = speed · T_y, ω = ω_z; bad input.
#include <sensorimotor/navigate/map_image.hpp>
#include <sensorimotor/navigate/mapper.hpp>
#include <sensorimotor/navigate/navigator.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/omni_robot.hpp>
#include <sensorimotor/topomap/compass.hpp>
#include <sensorimotor/topomap/planner.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/topomap/topological_map.hpp>
#include <sensorimotor/vocabulary/motor_vocabulary.hpp>

#include <sensorimotor_test.hpp>
#include "allocation_counter.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace nav = sensorimotor::navigate;
namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;
namespace topo = sensorimotor::topomap;
namespace voc = sensorimotor::vocabulary;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.25;    // s between frames
constexpr double kSpeed = 0.2;  // m/s
constexpr double kTurn = 0.4;   // rad/s

using Leg = tb::DriveLeg;
using Demo = tb::RecordedRun;

// A noise-free robot from `start` driven leg by leg; frame 0 at rest, frame k after the k-th interval.
Demo demonstrate(const tb::OmniArena& arena, const tb::GroundPose& start, const std::vector<Leg>& legs) {
  tb::OmniRobot::Params rp;
  rp.dt = kDt;
  tb::OmniRobot robot(arena, start, rp);
  return tb::drive_legs(robot, legs);
}

void add_samples(const tb::OmniArena& arena, const Demo& demo, std::vector<Eigen::Vector2d>& samples) {
  nav::EgomotionSampler sampler(arena.camera(), nav::EgomotionSampler::Params{});
  for (const sm::robot::Frame& f : demo.frames) {
    if (const auto s = sampler.observe(f)) samples.push_back(*s);
  }
}

double distance(const tb::GroundPose& a, const tb::GroundPose& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// The robot's camera, which records the true pose of every frame and ends after `limit` frames.
class Tracked final : public sm::robot::Camera {
 public:
  explicit Tracked(tb::OmniRobot& robot, int limit = 1 << 30) : robot_(robot), limit_(limit) {}
  bool grab_into(sm::robot::Frame& frame) override {
    if (static_cast<int>(path.size()) >= limit_) return false;
    robot_.grab_into(frame);
    path.push_back(robot_.pose());
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return robot_.size(); }
  std::vector<tb::GroundPose> path;

 private:
  tb::OmniRobot& robot_;
  int limit_;
};

// The compass of example 07 for the small arena's camera (the map images are the camera's size).
topo::PanoramicCompass::Params compass_params(const tb::OmniArena& arena) {
  const sm::egomotion::UnifiedCamera::Params& c = arena.camera().params();
  topo::PanoramicCompass::Params cp;
  cp.image_size = nav::MapImageParams{}.size;
  cp.centre = {c.cx, c.cy};
  cp.r_min = c.ring_inner + 4.0;
  cp.r_max = c.ring_outer - 4.0;
  return cp;
}

const tb::OmniArena& arena() {
  static const tb::OmniArena a(tb::OmniArena::small());
  return a;
}

// The mapping demonstration, its vocabulary and map (built on first use).
struct World {
  Demo demo;
  std::optional<voc::MotorVocabulary> vocabulary;
  std::optional<nav::Mapper> mapper;
  [[nodiscard]] const topo::TopologicalMap& map() const { return mapper->map(); }
  [[nodiscard]] int last() const { return map().size() - 1; }
  // Where node n's image was taken.
  [[nodiscard]] const tb::GroundPose& pose(int n) const {
    return demo.poses[static_cast<std::size_t>(mapper->node_frames()[static_cast<std::size_t>(n)])];
  }
};

const World& world() {
  static const World w = [] {
    World out;
    // From (1.5, 1.5) facing +x: forward 2 m, a quarter turn left in place (16 frames, 92°),
    // forward 1.5 m; noise-free, as a robot following a demonstrator.
    out.demo =
        demonstrate(arena(), {1.5, 1.5, -kPi / 2}, {{kSpeed, 0.0, 40}, {0.0, kTurn, 16}, {kSpeed, 0.0, 30}});
    // The vocabulary learns from that run and a second one with the opposite motions (back
    // 1 m, a quarter turn right), so that every word has its dual.
    const Demo other = demonstrate(arena(), {5.0, 3.0, -kPi / 2}, {{-kSpeed, 0.0, 20}, {0.0, -kTurn, 16}});
    std::vector<Eigen::Vector2d> samples;
    add_samples(arena(), out.demo, samples);
    add_samples(arena(), other, samples);
    Eigen::MatrixXd data(static_cast<Eigen::Index>(samples.size()), 2);
    for (std::size_t i = 0; i < samples.size(); ++i)
      data.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
    out.vocabulary = voc::MotorVocabulary::learn(data, 4, 1);
    nav::Mapper::Params mp;
    mp.builder.ssd_threshold = 0.006;
    mp.compass = compass_params(arena());
    mp.compass->max_angle = kPi;
    out.mapper.emplace(arena().camera(), *out.vocabulary, mp);
    for (const sm::robot::Frame& f : out.demo.frames) out.mapper->observe(f);
    out.mapper->finish();
    return out;
  }();
  return w;
}

// Example 07's navigator: heading hold by the compass, whose angle is −Δθ for this camera.
nav::Navigator::Params params() {
  nav::Navigator::Params np;
  np.compass = compass_params(arena());
  np.heading_sign = -1.0;
  return np;
}

tb::OmniRobot::Params noise_free() {
  tb::OmniRobot::Params rp;
  rp.dt = kDt;
  return rp;
}

tb::OmniRobot::Params noisy(std::uint64_t seed) {
  tb::OmniRobot::Params rp = noise_free();
  rp.slip_sigma = 0.02;
  rp.heading_sigma = 0.2 * kDeg;
  rp.seed = seed;
  return rp;
}

// Node n's place, a few cm and a degree off.
tb::GroundPose near_node(int n) {
  tb::GroundPose p = world().pose(n);
  p.x += 0.03;
  p.y -= 0.02;
  p.theta += 1.0 * kDeg;
  return p;
}

std::string name(nav::NavigationStatus s) {
  switch (s) {
    case nav::NavigationStatus::arrived:
      return "arrived";
    case nav::NavigationStatus::unreachable:
      return "unreachable";
    case nav::NavigationStatus::lost:
      return "lost";
    case nav::NavigationStatus::timeout:
      return "timeout";
    case nav::NavigationStatus::stream_ended:
      return "stream_ended";
  }
  return "?";
}

double angle_between(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * kPi));
}

bool stopped(const tb::OmniRobot& robot) {
  return robot.command().v == 0.0 && robot.command().omega == 0.0;
}

std::vector<int> chain(int from, int to) {
  std::vector<int> out;
  for (int n = from; n != to; n += from < to ? 1 : -1) out.push_back(n);
  out.push_back(to);
  return out;
}

// A camera of uniform frames of `type`, stamped 0.1 s apart.
class Uniform final : public sm::robot::Camera {
 public:
  explicit Uniform(int type) : type_(type) {}
  bool grab_into(sm::robot::Frame& frame) override {
    frame.image.create(166, 166, type_);
    frame.image.setTo(cv::Scalar::all(100));
    frame.stamp = 0.1 * static_cast<double>(++frames_);
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return {166, 166}; }

 private:
  int type_;
  int frames_ = 0;
};

class Still final : public sm::robot::MobileBase {
 public:
  void command_velocity(const sm::robot::PlanarVelocity& v) override { last = v; }
  sm::robot::PlanarVelocity last;
};

}  // namespace

// The map of the demonstration: a chain of nodes in frame order, each link front or left turn
// with its dual (back, right turn) backwards, so both trips below are routes of the map.
TEST(Navigator, TheDemonstrationsMapIsAChainWithDualsBackwards) {
  const World& w = world();
  ASSERT_EQ(w.vocabulary->size(), 4);
  for (const char* label : {"front", "back", "left turn", "right turn"})
    EXPECT_TRUE(w.vocabulary->find(label)) << label;
  ASSERT_GE(w.map().size(), 4);
  EXPECT_EQ(w.map().links().size(), 2 * static_cast<std::size_t>(w.map().size() - 1));
  for (const topo::Link& l : w.map().links()) {
    const std::string label = w.vocabulary->word(l.word).label;
    if (l.dual) {
      EXPECT_EQ(l.to, l.from - 1);
      EXPECT_TRUE(label == "back" || label == "right turn") << label;
    } else {
      EXPECT_EQ(l.to, l.from + 1);
      EXPECT_TRUE(label == "front" || label == "left turn") << label;
    }
  }
}

// A robot with wheel slip and heading noise put near node 0 localises there, runs front, left
// turn, front, and stops within 0.4 m (and 10°) of the place the last node was recorded at,
// having reached every node of the chain in order.
TEST(Navigator, DrivesFromTheFirstNodeToTheLastAndStopsWhereItsImageWasTaken) {
  const World& w = world();
  nav::Navigator navigator(w.map(), nav::Navigator::word_velocities(*w.vocabulary, kSpeed), params());
  tb::OmniRobot robot(arena(), near_node(0), noisy(7));
  const nav::NavigationResult r = navigator.navigate(robot, robot, w.last());
  ASSERT_EQ(name(r.status), "arrived");
  EXPECT_TRUE(r.arrived());
  EXPECT_EQ(r.start_node, 0);
  EXPECT_EQ(r.reached, chain(0, w.last()));
  EXPECT_LT(distance(robot.pose(), w.pose(w.last())), 0.4);
  EXPECT_LT(angle_between(robot.pose().theta, w.pose(w.last()).theta), 10.0 * kDeg);
  EXPECT_TRUE(stopped(robot));
  // The demonstration took 86 intervals; the robot cannot have arrived much faster or slower.
  EXPECT_GT(r.frames, 70);
  EXPECT_LT(r.frames, 130);
}

// Back from the last node: the route's links are all duals (back, right turn, back), and the
// robot stops within 0.4 m of the demonstration's start, facing its heading.
TEST(Navigator, DrivesBackToTheFirstNodeWithTheDualWords) {
  const World& w = world();
  const topo::Plan route = topo::plan(w.map(), w.last(), 0);
  ASSERT_TRUE(route.reachable());
  for (const std::size_t l : route.links) EXPECT_TRUE(w.map().links()[l].dual);
  nav::Navigator navigator(w.map(), nav::Navigator::word_velocities(*w.vocabulary, kSpeed), params());
  tb::OmniRobot robot(arena(), near_node(w.last()), noisy(8));
  const nav::NavigationResult r = navigator.navigate(robot, robot, 0);
  ASSERT_EQ(name(r.status), "arrived");
  EXPECT_EQ(r.start_node, w.last());
  EXPECT_EQ(r.reached, chain(w.last(), 0));
  const tb::GroundPose start{1.5, 1.5, -kPi / 2};  // the demonstration's first pose
  EXPECT_LT(distance(robot.pose(), start), 0.4);
  EXPECT_LT(angle_between(robot.pose().theta, start.theta), 10.0 * kDeg);
  EXPECT_TRUE(stopped(robot));
}

// Set down 0.15 m to the side of the line the demonstrator drove (the first 2 m run), facing
// along it, a noise-free robot driven to the end of that run. Holding the heading alone it
// arrives more than 0.2 m off the line (the compass angle to a node seen from the side carries
// parallax, so the held heading drifts outward); with lateral_gain 3 (example 07's) it steers
// back, from either side, and arrives less than 0.09 m off (below 0.6 × the start's) and within
// 0.3 m of the node's place. With the wrong forward_bearing (turned by π) the correction
// steers away: the robot is lost or ends farther than 0.15 m off.
TEST(Navigator, TheLateralCorrectionSteersBackOntoTheDemonstratedLine) {
  const World& w = world();
  int end = -1;  // the node where the first run ends (the left turn starts)
  for (const topo::Link& l : w.map().links()) {
    if (!l.dual && w.vocabulary->word(l.word).label == "left turn") end = end < 0 ? l.from : std::min(end, l.from);
  }
  ASSERT_GE(end, 2);
  const double line_y = w.pose(0).y;  // the run is along +x at y = 1.5
  struct Outcome {
    bool arrived;
    tb::GroundPose pose;
  };
  const auto drive = [&](double gain, double side, double bearing) {
    nav::Navigator::Params np = params();
    np.lateral_gain = gain;
    np.forward_bearing = bearing;
    nav::Navigator navigator(w.map(), nav::Navigator::word_velocities(*w.vocabulary, kSpeed), np);
    tb::GroundPose start = w.pose(0);
    start.y += side;
    tb::OmniRobot robot(arena(), start, noise_free());
    const nav::NavigationResult r = navigator.navigate(robot, robot, end);
    return Outcome{r.arrived(), robot.pose()};
  };
  const Outcome held = drive(0.0, 0.15, kPi / 2);
  EXPECT_TRUE(held.arrived);
  EXPECT_GT(std::abs(held.pose.y - line_y), 0.2);
  for (const double side : {0.15, -0.15}) {
    const Outcome corrected = drive(3.0, side, kPi / 2);
    EXPECT_TRUE(corrected.arrived) << side;
    EXPECT_LT(std::abs(corrected.pose.y - line_y), 0.09) << side;
    EXPECT_LT(distance(corrected.pose, w.pose(end)), 0.3) << side;
  }
  const Outcome wrong = drive(3.0, 0.15, -kPi / 2);
  EXPECT_TRUE(!wrong.arrived || std::abs(wrong.pose.y - line_y) > 0.15);
}

// "A map saved by one process is navigated by another": the map and the vocabulary go through
// their files (YAML and JSON) and a navigator built only from what was loaded drives the same
// route, arriving within 0.4 m of the goal node's place.
TEST(Navigator, NavigatesAMapAndVocabularyLoadedFromFiles) {
  const World& w = world();
  const std::string dir = ::testing::TempDir();
  const std::string map_path = dir + "/navigator_test_map.yml", words_path = dir + "/navigator_test_words.json";
  w.map().save(map_path);
  w.vocabulary->save(words_path);
  const topo::TopologicalMap map = topo::TopologicalMap::load(map_path);
  const voc::MotorVocabulary vocabulary = voc::MotorVocabulary::load(words_path);
  ASSERT_EQ(map.size(), w.map().size());
  nav::Navigator navigator(map, nav::Navigator::word_velocities(vocabulary, kSpeed), params());
  tb::OmniRobot robot(arena(), near_node(0), noisy(7));
  const nav::NavigationResult r = navigator.navigate(robot, robot, map.size() - 1);
  ASSERT_EQ(name(r.status), "arrived");
  EXPECT_LT(distance(robot.pose(), w.pose(w.last())), 0.4);
  std::remove(map_path.c_str());
  std::remove(words_path.c_str());
}

// A map made by hand from the testbed's ground truth: the images at (1.5, 1.5), (2.5, 1.5) and
// (3.5, 1.5) facing +x, linked front (word 0, 0.2 m/s) and back (word 1, dual) between
// neighbours, and an image of a far corner linked to nothing.
struct Line {
  topo::TopologicalMap map{nav::MapImageParams{}.size};
  std::vector<tb::GroundPose> poses{
      {1.5, 1.5, -kPi / 2}, {2.5, 1.5, -kPi / 2}, {3.5, 1.5, -kPi / 2}, {6.5, 4.5, 0.3}};
  std::vector<sm::robot::PlanarVelocity> velocities{{kSpeed, 0.0, 0.0}, {-kSpeed, 0.0, 0.0}};
  int isolated = 3;
  Line() {
    nav::MapImager imager;
    for (std::size_t n = 0; n < poses.size(); ++n)
      map.add_node(imager.convert(arena().render(poses[n], {}, 50 + n)));
    map.add_link(0, 1, 0, 1);
    map.add_link(1, 2, 0, 1);
  }
};

TEST(Navigator, StartingAtTheGoalArrivesOnTheFirstFrame) {
  const Line line;
  nav::Navigator navigator(line.map, line.velocities, params());
  tb::OmniRobot robot(arena(), line.poses[2], noise_free());
  const nav::NavigationResult r = navigator.navigate(robot, robot, 2);
  EXPECT_EQ(name(r.status), "arrived");
  EXPECT_EQ(r.start_node, 2);
  EXPECT_EQ(r.frames, 1);
  EXPECT_EQ(r.reached, std::vector<int>{2});
  EXPECT_TRUE(stopped(robot));
}

// The corner node is unreachable from node 0, and node 0 from it. The navigator localises
// where the robot stands, reads one frame and leaves the base stopped there (a motion
// commanded before is cancelled: a further frame finds the robot in place).
TEST(Navigator, AnUnreachableGoalIsAStatusAndTheBaseDoesNotMove) {
  const Line line;
  nav::Navigator navigator(line.map, line.velocities, params());
  for (const auto& [start_node, goal] : {std::pair<int, int>{0, line.isolated}, {line.isolated, 0}}) {
    const tb::GroundPose& at = line.poses[static_cast<std::size_t>(start_node)];
    tb::OmniRobot robot(arena(), at, noise_free());
    robot.command_velocity({kSpeed, 0.0, kTurn});
    const nav::NavigationResult r = navigator.navigate(robot, robot, goal);
    EXPECT_EQ(name(r.status), "unreachable") << "goal " << goal;
    EXPECT_EQ(r.start_node, start_node);
    EXPECT_EQ(r.frames, 1);
    EXPECT_TRUE(stopped(robot));
    sm::robot::Frame frame;
    robot.grab_into(frame);
    EXPECT_EQ(robot.pose().x, at.x);
    EXPECT_EQ(robot.pose().y, at.y);
    EXPECT_EQ(robot.pose().theta, at.theta);
  }
}

// A stream that ends after 6 frames (25 cm of the 1 m to node 1): stream_ended, the base
// stopped; a stream that ends at once has not localised.
TEST(Navigator, AStreamThatEndsIsAStatus) {
  const Line line;
  nav::Navigator navigator(line.map, line.velocities, params());
  tb::OmniRobot robot(arena(), line.poses[0], noise_free());
  Tracked camera(robot, 6);
  const nav::NavigationResult r = navigator.navigate(camera, robot, 2);
  EXPECT_EQ(name(r.status), "stream_ended");
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(r.start_node, 0);
  EXPECT_EQ(r.reached, std::vector<int>{0});
  EXPECT_TRUE(stopped(robot));
  EXPECT_NEAR(distance(camera.path.back(), camera.path.front()), 5 * kSpeed * kDt, 0.02)
      << "it drove front meanwhile";
  Tracked none(robot, 0);
  const nav::NavigationResult e = navigator.navigate(none, robot, 2);
  EXPECT_EQ(name(e.status), "stream_ended");
  EXPECT_EQ(e.frames, 0);
  EXPECT_EQ(e.start_node, -1);
  EXPECT_TRUE(e.reached.empty());
}

// max_frames 8 on a route of 2 m (40 frames at 0.2 m/s): timeout, the base stopped.
TEST(Navigator, TooFewFramesIsATimeout) {
  const Line line;
  nav::Navigator::Params np = params();
  np.max_frames = 8;
  nav::Navigator navigator(line.map, line.velocities, np);
  tb::OmniRobot robot(arena(), line.poses[0], noise_free());
  const nav::NavigationResult r = navigator.navigate(robot, robot, 2);
  EXPECT_EQ(name(r.status), "timeout");
  EXPECT_EQ(r.frames, 8);
  EXPECT_TRUE(stopped(robot));
}

// v = speed · T_y (forward, vy = 0) and ω = ω_z of each centroid, in the vocabulary's order.
TEST(Navigator, WordVelocitiesAreTheCentroidsScaledBySpeed) {
  std::vector<voc::MotorWord> words(4);
  words[0] = {{0.98, 0.01}, "front", 3};
  words[1] = {{-1.0, -0.02}, "back", 3};
  words[2] = {{0.05, 0.4}, "left turn", 3};
  words[3] = {{0.7, -0.25}, "front right", 3};
  const voc::MotorVocabulary v(words, {0.1, 0.0}, {0.8, 0.3}, {0.25, 0.1}, 2.0);
  const std::vector<sm::robot::PlanarVelocity> out = nav::Navigator::word_velocities(v, 0.3);
  ASSERT_EQ(out.size(), 4u);
  const double expected[4][2] = {{0.294, 0.01}, {-0.3, -0.02}, {0.015, 0.4}, {0.21, -0.25}};
  for (std::size_t w = 0; w < 4; ++w) {
    EXPECT_NEAR(out[w].vx, expected[w][0], 1e-12) << w;
    EXPECT_EQ(out[w].vy, 0.0) << w;
    EXPECT_NEAR(out[w].omega, expected[w][1], 1e-12) << w;
  }
  for (const double speed : {0.0, -0.2, std::nan(""), std::numeric_limits<double>::infinity()}) {
    SM_EXPECT_INVALID((void)nav::Navigator::word_velocities(v, speed), "Navigator::word_velocities", "speed");
  }
}

namespace {

// A textured disc (Gaussian-blurred noise of σ 3 px inside radius 78 px of the centre, black
// outside like the rim of an omnidirectional image) that a rotation about the centre maps
// onto itself.
cv::Mat disc(std::uint64_t seed) {
  cv::Mat noise(166, 166, CV_32FC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(), 3.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(noise, mean, sd);
  cv::Mat out(166, 166, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 166; ++y) {
    for (int x = 0; x < 166; ++x) {
      if (std::hypot(x - 83.0, y - 83.0) <= 78.0) {
        out.at<unsigned char>(y, x) =
            cv::saturate_cast<unsigned char>(128.0 + 40.0 * noise.at<float>(y, x) / sd[0]);
      }
    }
  }
  return out;
}

cv::Mat rotated(const cv::Mat& image, double degrees) {
  cv::Mat out;
  cv::warpAffine(image, out, cv::getRotationMatrix2D(cv::Point2f(83.0f, 83.0f), degrees, 1.0), image.size(),
                 cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

// Plays a list of grey images as BGR frames, then ends.
class Script final : public sm::robot::Camera {
 public:
  explicit Script(std::vector<cv::Mat> images) : images_(std::move(images)) {}
  bool grab_into(sm::robot::Frame& frame) override {
    if (next_ >= images_.size()) return false;
    cv::cvtColor(images_[next_], frame.image, cv::COLOR_GRAY2BGR);
    frame.stamp = 0.25 * static_cast<double>(++next_);
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return {166, 166}; }

 private:
  std::vector<cv::Mat> images_;
  std::size_t next_ = 0;
};

}  // namespace

namespace {

// The chain 0 → 1 → 2 → 3 of four unrelated textures (word 0, no duals) and the navigator's
// params for frames that are the map's own images (no blur), lost after 3 frames far from both
// ends, with the default compass (166 × 166, centre (83, 83), radii 20-80 px).
struct TextureChain {
  topo::TopologicalMap map{cv::Size(166, 166)};
  std::vector<cv::Mat> nodes;
  nav::Navigator::Params params;
  TextureChain() {
    for (std::uint64_t n = 0; n < 4; ++n) nodes.push_back(disc(11 + n));
    for (const cv::Mat& m : nodes) map.add_node(m);
    for (int n = 0; n < 3; ++n) map.add_link(n, n + 1, 0, std::nullopt);
    params.image.blur_sigma = 0.0;
    params.follower.lost_frames = 3;
    params.compass = topo::PanoramicCompass::Params{};
  }
};

}  // namespace

// Both kinds of re-localisation count. On the chain 0 → 1 → 2 → 3 of four unrelated textures
// the robot sees node 0, then a blank wall (lost: the SSD to node 1 rises past the link's
// own), then node 1's image (the follower re-localises there: 1), the wall again (lost on
// 1 → 2), then node 2's image turned by 25°: too far from every node for the follower's plain
// SSD, but the navigator's compass undoes the turn and re-localises at node 2 (2). Two more
// frames there, then the stream ends: relocalizations must be 2 (RouteFollower::start zeroes
// the follower's count after the navigator's own re-localisation, and the loop takes that into
// account).
TEST(Navigator, CountsTheFollowersAndItsOwnRelocalisations) {
  const TextureChain chain;
  const topo::TopologicalMap& map = chain.map;
  const std::vector<cv::Mat>& nodes = chain.nodes;
  const nav::Navigator::Params& np = chain.params;
  ASSERT_GT(topo::ssd(nodes[2], rotated(nodes[2], 25.0), true), np.follower.relocalize_ssd)
      << "plain SSD cannot re-localise";
  const cv::Mat wall(166, 166, CV_8UC1, cv::Scalar(128));
  Script camera({nodes[0], wall, wall, wall, nodes[1], wall, wall, wall, rotated(nodes[2], 25.0),
                 rotated(nodes[2], 25.0), rotated(nodes[2], 25.0)});
  nav::Navigator navigator(map, {{kSpeed, 0.0, 0.0}}, np);
  Still base;
  const nav::NavigationResult r = navigator.navigate(camera, base, 3);
  EXPECT_EQ(name(r.status), "stream_ended");
  EXPECT_EQ(r.start_node, 0);
  EXPECT_EQ(r.reached, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(r.relocalizations, 2);
}

namespace {

class Recording final : public sm::robot::MobileBase {
 public:
  void command_velocity(const sm::robot::PlanarVelocity& v) override { commands.push_back(v); }
  std::vector<sm::robot::PlanarVelocity> commands;
};

}  // namespace

// A place found by the compass says nothing of heading. On the chain of four textures the robot
// sees node 0, then a blank wall (lost), then node 1's image turned by 25° counter-clockwise as
// displayed (α = −0.436 rad): the navigator re-localises at node 1 and, instead of running the
// word, turns in place at −heading_sign · sign(α) · min(steer_gain |α|, |search_omega|) = +0.2
// rad/s; on the image turned by 5° at +steer_gain |α| = 0.087 rad/s; once within align_angle
// (the image turned by 1°) it runs node 1's word again.
TEST(Navigator, AfterACompassRelocalisationTheBaseTurnsToTheNodesHeadingFirst) {
  TextureChain chain;
  const topo::TopologicalMap& map = chain.map;
  const std::vector<cv::Mat>& nodes = chain.nodes;
  nav::Navigator::Params& np = chain.params;
  np.compass->max_angle = kPi;
  const cv::Mat wall(166, 166, CV_8UC1, cv::Scalar(128));
  Script camera({nodes[0], wall, wall, wall, rotated(nodes[1], 25.0), rotated(nodes[1], 25.0), rotated(nodes[1], 5.0),
                 rotated(nodes[1], 1.0)});
  nav::Navigator navigator(map, {{kSpeed, 0.0, 0.0}}, np);
  Recording base;
  const nav::NavigationResult r = navigator.navigate(camera, base, 3);
  EXPECT_EQ(name(r.status), "stream_ended");
  EXPECT_EQ(r.relocalizations, 1);
  ASSERT_EQ(base.commands.size(), 9U);  // one a frame, then the stop
  for (std::size_t k : {4U, 5U}) {
    EXPECT_EQ(base.commands[k].vx, 0.0) << k;
    EXPECT_NEAR(base.commands[k].omega, 0.2, 1e-12) << k;
  }
  EXPECT_EQ(base.commands[6].vx, 0.0);
  EXPECT_NEAR(base.commands[6].omega, 5.0 * kDeg, 0.01);
  EXPECT_EQ(base.commands[7].vx, kSpeed);
  EXPECT_EQ(base.commands[8].vx, 0.0);
  EXPECT_EQ(base.commands[8].omega, 0.0);
}

// A turn in place is followed on the compass angle α to the link's end, d = 0.3 (1 − cos α):
// node 1 is node 0's texture turned by 90°, and the frames turn by 6° a frame from node 0's.
// d is least at the frame turned by 90° (k = 15) and rises by 0.3 (1 − cos 6°) = 0.0016 > rise
// on the next: the navigator arrives on frame 17 (k = 16), having sent the turn word until then.
// Mid-turn the plain SSD to both ends is saturated (above lost_ssd): it is not used.
TEST(Navigator, ATurnInPlaceIsFollowedOnTheCompassAngle) {
  topo::TopologicalMap map({166, 166});
  const cv::Mat place = disc(21);
  map.add_node(place);
  map.add_node(rotated(place, 90.0));
  map.add_link(0, 1, 0, std::nullopt);
  nav::Navigator::Params np;
  np.image.blur_sigma = 0.0;
  np.compass = topo::PanoramicCompass::Params{};
  np.compass->max_angle = kPi;
  ASSERT_GT(topo::ssd(place, rotated(place, 45.0), true), np.follower.lost_ssd);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 30; ++k) frames.push_back(rotated(place, 6.0 * k));
  Script camera(frames);
  nav::Navigator navigator(map, {{0.0, 0.0, 0.4}}, np);
  Recording base;
  const nav::NavigationResult r = navigator.navigate(camera, base, 1);
  EXPECT_EQ(name(r.status), "arrived");
  EXPECT_EQ(r.frames, 17);
  EXPECT_EQ(r.relocalizations, 0);
  EXPECT_EQ(r.reached, (std::vector<int>{0, 1}));
  ASSERT_EQ(base.commands.size(), 17U);
  for (std::size_t k = 0; k + 1 < base.commands.size(); ++k) EXPECT_EQ(base.commands[k].omega, 0.4) << k;
}

// The heading hold acts only near a node (hold_ssd). The robot sees node 0's texture turned by
// 10° (α = −0.175 rad): the base turns at −steer_gain · heading_sign · α = +0.175 rad/s. The same
// views under noise of σ 25 grey levels (SSD to node 0 about 0.01, above hold_ssd 0.003, while
// the compass still reads the 10°) get the word's own ω = 0: open-loop. The follower is kept on
// its link (no miss, no loss) so that every frame's command is the link's word.
TEST(Navigator, TheHeadingHoldActsOnlyWithinHoldSsdOfTheNearerNode) {
  topo::TopologicalMap map({166, 166});
  const cv::Mat place = disc(31);
  map.add_node(place);
  map.add_node(disc(32));
  map.add_link(0, 1, 0, std::nullopt);
  nav::Navigator::Params np;
  np.image.blur_sigma = 0.0;
  np.compass = topo::PanoramicCompass::Params{};
  np.follower.miss_rise = std::numeric_limits<double>::infinity();
  np.follower.lost_frames = 100;
  const auto noisy = [](const cv::Mat& image) {
    cv::Mat noise(image.size(), CV_16SC1), out;
    cv::RNG rng(5);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 25.0);
    cv::Mat wide;
    image.convertTo(wide, CV_16SC1);
    cv::add(wide, noise, wide);
    wide.convertTo(out, CV_8UC1);
    return out;
  };
  const cv::Mat turned = rotated(place, 10.0);
  ASSERT_GT(topo::ssd(noisy(place), place, true), 0.003);
  Script camera({place, turned, noisy(turned), noisy(place)});
  nav::Navigator navigator(map, {{kSpeed, 0.0, 0.0}}, np);
  Recording base;
  const nav::NavigationResult r = navigator.navigate(camera, base, 1);
  EXPECT_EQ(name(r.status), "stream_ended");
  ASSERT_EQ(base.commands.size(), 5U);
  EXPECT_NEAR(base.commands[1].omega, 10.0 * kDeg, 0.01);
  EXPECT_EQ(base.commands[2].omega, 0.0);
  EXPECT_EQ(base.commands[3].omega, 0.0);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(base.commands[k].vx, kSpeed) << k;
}

TEST(Navigator, BadInputThrowsNamingTheFunctionAndArgument) {
  topo::TopologicalMap map({166, 166});
  map.add_node(cv::Mat(166, 166, CV_8UC1, cv::Scalar(60)));
  map.add_node(cv::Mat(166, 166, CV_8UC1, cv::Scalar(160)));
  map.add_link(0, 1, 2, 1);  // words 2 and, backwards, 1
  const std::vector<sm::robot::PlanarVelocity> three{{0.2, 0.0, 0.0}, {-0.2, 0.0, 0.0}, {0.0, 0.0, 0.4}};
  nav::Navigator::Params np;  // 166 × 166 map images, no compass
  EXPECT_NO_THROW(nav::Navigator(map, three, np));
  SM_EXPECT_INVALID(nav::Navigator(map, {}, np), "Navigator: ", "word_velocities");
  std::vector<sm::robot::PlanarVelocity> bad = three;
  bad[1].omega = std::nan("");
  SM_EXPECT_INVALID(nav::Navigator(map, bad, np), "Navigator: ", "word_velocities[1]");
  bad = three;
  bad[2].vx = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID(nav::Navigator(map, bad, np), "Navigator: ", "word_velocities[2]");
  SM_EXPECT_INVALID(nav::Navigator(map, {three[0], three[1]}, np), "Navigator: ", "word_velocities",
                    "word 2");
  const topo::TopologicalMap small({100, 100});
  SM_EXPECT_INVALID(nav::Navigator(small, three, np), "Navigator: ", "map");
  nav::Navigator::Params p = np;
  p.compass = topo::PanoramicCompass::Params{};
  p.compass->image_size = {120, 120};
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "compass.image_size");
  p = np;
  p.heading_sign = 0.5;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "heading_sign");
  p = np;
  p.max_frames = 0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "max_frames");
  p = np;
  p.search_omega = std::nan("");
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "search_omega");
  p = np;
  p.turn_ssd_scale = 0.0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "turn_ssd_scale");
  p = np;
  p.align_angle = 0.0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "align_angle");
  p = np;
  p.lateral_gain = -1.0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "lateral_gain");
  p = np;
  p.max_lateral_angle = 2.0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "max_lateral_angle");
  p = np;
  p.hold_ssd = 0.0;
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "hold_ssd");
  p = np;
  p.forward_bearing = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID(nav::Navigator(map, three, p), "NavigatorParams::validate", "forward_bearing");

  nav::Navigator navigator(map, three, np);
  Uniform camera(CV_8UC3);
  Still base;
  SM_EXPECT_INVALID((void)navigator.navigate(camera, base, 2), "Navigator::navigate", "goal");
  SM_EXPECT_INVALID((void)navigator.navigate(camera, base, -1), "Navigator::navigate", "goal");
  Uniform floats(CV_32FC3);
  base.last = {0.3, 0.0, 0.2};  // moving when the bad frame comes
  SM_EXPECT_INVALID((void)navigator.navigate(floats, base, 1), "MapImager::convert", "frame");
  EXPECT_EQ(base.last.vx, 0.0);  // a frame that throws stops the base
  EXPECT_EQ(base.last.omega, 0.0);
}

namespace {

// The robot behind the interfaces allocates as it renders; its allocations are counted apart,
// and a step is the interval between two grabs.
class CountedRobot final : public sm::robot::Camera, public sm::robot::MobileBase {
 public:
  explicit CountedRobot(tb::OmniRobot& r) : r_(r) { steps.reserve(100000); }
  bool grab_into(sm::robot::Frame& frame) override {
    steps.push_back(sm::test::allocation_count() - inside_);
    const std::size_t before = sm::test::allocation_count();
    const bool ok = r_.grab_into(frame);
    inside_ += sm::test::allocation_count() - before;
    return ok;
  }
  [[nodiscard]] cv::Size size() const override { return r_.size(); }
  void command_velocity(const sm::robot::PlanarVelocity& v) override { r_.command_velocity(v); }
  std::vector<std::size_t> steps;  // allocations outside the robot up to each grab

 private:
  tb::OmniRobot& r_;
  std::size_t inside_ = 0;
};

}  // namespace

TEST(NavigatorAllocation, StepsAllocateNothingOnceRunning) {
  const World& w = world();
  nav::Navigator::Params np = params();
  np.lateral_gain = 3.0;  // the lateral correction's displacement() runs on the straight links
  nav::Navigator navigator(w.map(), nav::Navigator::word_velocities(*w.vocabulary, kSpeed), np);
  tb::OmniRobot robot(arena(), near_node(0), noisy(7));
  CountedRobot counted(robot);
  nav::NavigationResult r;
  r.reached.reserve(64);
  navigator.navigate(counted, counted, w.last(), r);
  ASSERT_EQ(name(r.status), "arrived");
  ASSERT_GE(r.reached.size(), 4U) << "the run must meet new nodes for the test to cover them";
  ASSERT_GE(counted.steps.size(), 20U);
  // Step 1 (the first frame) localises, plans and sizes the scratch images; every later step
  // allocates nothing outside the robot, those that reach a node too.
  for (std::size_t i = 2; i < counted.steps.size(); ++i) {
    EXPECT_EQ(counted.steps[i] - counted.steps[i - 1], 0U) << "step " << i;
  }
}

// MapImager::convert of frames that need the grey conversion, the area resize and the blur
// allocates nothing after the first.
TEST(MapImagerAllocation, ConvertAllocatesNothingAfterTheFirstFrame) {
  for (const cv::Size size : {cv::Size(320, 320), cv::Size(166, 166), cv::Size(500, 333)}) {
    cv::Mat frame(size, CV_8UC3);
    cv::randu(frame, 0, 256);
    nav::MapImager imager;
    cv::Mat out;
    imager.convert(frame, out);
    (void)imager.convert(frame);
    const std::size_t before = sm::test::allocation_count();
    for (int k = 0; k < 3; ++k) imager.convert(frame, out);
    (void)imager.convert(frame);
    (void)imager.convert(frame);
    EXPECT_EQ(sm::test::allocation_count() - before, 0U) << size;
  }
}
