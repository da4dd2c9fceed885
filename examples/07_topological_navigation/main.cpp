// 07_topological_navigation: 003 §3-4 (Table 2, Fig. 12-14) in the rendered omnidirectional
// arena.
//
// For every seed (an arena with its own textures): the robot follows a demonstrator along a
// path of straight runs, turns in place, arcs, a stop and a reversal (its frames rendered
// noise-free of motion, as a robot following a person); the egomotion of each frame interval
// (EgomotionSampler) trains the motor vocabulary (MotorVocabulary::learn_auto), printed like
// Table 2; the Mapper builds the topological map from the same run. Then the lighting changes
// (gain and offset) and the robot, now with wheel slip and heading noise, navigates `routes`
// random start/goal pairs: it is put near the start node's place and the Navigator localises,
// plans and runs the words (duals on links taken backwards) until it arrives, is lost, or
// times out. A trial succeeds when the Navigator arrives at the goal node and the robot
// stands within success_radius_m of the place the goal node was recorded at.
//
//   07_topological_navigation [--seeds A-B] [--routes N] [--out DIR]
//
// Prints the vocabulary (`word …` lines), one `result seed=…` line per seed and the overall
// `result words=… nodes=… trials=… navigation_success=… mean_final_error_m=…` line; writes
// the map with the mapping path and nodes (navigation_fig12_map.png), the node images
// (navigation_fig13_nodes.png) and navigation runs (navigation_fig14_runs.png) into DIR.
#include <sensorimotor/navigate.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/omni_robot.hpp>
#include <sensorimotor/testbed/seeds.hpp>
#include <sensorimotor/topomap.hpp>
#include <sensorimotor/vocabulary.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace nav = sensorimotor::navigate;
namespace topo = sensorimotor::topomap;
namespace tb = sensorimotor::testbed;
namespace voc = sensorimotor::vocabulary;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
constexpr double kDt = 0.25;               // s between frames of the demonstration
constexpr double kSpeed = 0.2;             // m/s, the demonstrator's walking speed
constexpr double kTurn = 0.4;              // rad/s, turns in place
constexpr double kArc = 0.25;              // rad/s, arcs (0.8 m radius)
constexpr double kSuccessRadius = 0.5;     // m

// One leg of the demonstration: a velocity held for a duration.
struct Leg {
  double v, omega, seconds;
};

// The demonstrator's path from (1.2, 1.2) facing +x: straight runs, turns in place both ways,
// arcs both ways, a stop, a reversal and a backward arc.
std::vector<Leg> demonstration() {
  const double quarter_turn = (kPi / 2) / kTurn, quarter_arc = (kPi / 2) / kArc;
  return {
      {kSpeed, 0.0, 22.0},          // front, 4.4 m along +x
      {0.0, 0.0, 1.5},              // stopped
      {0.0, kTurn, quarter_turn},   // left turn, now facing +y
      {kSpeed, 0.0, 8.0},           // front 1.6 m
      {kSpeed, kArc, quarter_arc},  // front left, now facing −x
      {kSpeed, 0.0, 6.0},           // front 1.2 m
      {kSpeed, -kArc, quarter_arc}, // front right, now facing +y
      {kSpeed, 0.0, 2.0},           // front 0.4 m
      {-kSpeed, 0.0, 5.0},          // back 1.0 m (the reversal)
      {-kSpeed, kArc, quarter_arc}, // back left
      {0.0, -kTurn, quarter_turn},  // right turn
      {kSpeed, 0.0, 8.0},           // front 1.6 m
      {-kSpeed, -kArc, quarter_arc},// back right
      {kSpeed, 0.0, 5.0},           // front 1.0 m
  };
}

// The demonstration as the robot saw it: one frame and one true pose per frame.
tb::RecordedRun demonstrate(const tb::OmniArena& arena, const tb::GroundPose& start, std::uint64_t seed) {
  tb::OmniRobot::Params p;
  p.dt = kDt;
  p.seed = seed;
  tb::OmniRobot robot(arena, start, p);
  std::vector<tb::DriveLeg> legs;
  for (const Leg& leg : demonstration()) legs.push_back({leg.v, leg.omega, static_cast<int>(std::lround(leg.seconds / kDt))});
  return tb::drive_legs(robot, legs);
}

// A camera that records the true pose of every frame it passes on.
class Tracked final : public sensorimotor::robot::Camera {
 public:
  explicit Tracked(tb::OmniRobot& robot) : robot_(robot) {}
  bool grab_into(sensorimotor::robot::Frame& frame) override {
    const bool ok = robot_.grab_into(frame);
    if (ok) path.push_back(robot_.pose());
    return ok;
  }
  [[nodiscard]] cv::Size size() const override { return robot_.size(); }
  std::vector<tb::GroundPose> path;

 private:
  tb::OmniRobot& robot_;
};

double distance(const tb::GroundPose& a, const tb::GroundPose& b) { return std::hypot(a.x - b.x, a.y - b.y); }

const char* status_name(nav::NavigationStatus s) {
  switch (s) {
    case nav::NavigationStatus::arrived: return "arrived";
    case nav::NavigationStatus::unreachable: return "unreachable";
    case nav::NavigationStatus::lost: return "lost";
    case nav::NavigationStatus::timeout: return "timeout";
    case nav::NavigationStatus::stream_ended: return "stream_ended";
  }
  return "?";
}

// Top view of the arena, 100 px a metre, y up.
struct TopView {
  double scale = 100.0, width = 8.0, depth = 6.0;
  cv::Mat canvas() const {
    cv::Mat m(static_cast<int>(depth * scale) + 40, static_cast<int>(width * scale) + 40, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::rectangle(m, at(0, 0), at(width, depth), cv::Scalar(0, 0, 0), 2);
    return m;
  }
  cv::Point at(double x, double y) const {
    return {static_cast<int>(std::lround(20 + x * scale)), static_cast<int>(std::lround(20 + (depth - y) * scale))};
  }
};

void draw_path(cv::Mat& m, const TopView& view, const std::vector<tb::GroundPose>& path, const cv::Scalar& colour, int thickness) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    cv::line(m, view.at(path[i - 1].x, path[i - 1].y), view.at(path[i].x, path[i].y), colour, thickness, cv::LINE_AA);
  }
}

void draw_nodes(cv::Mat& m, const TopView& view, const std::vector<tb::GroundPose>& nodes) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const cv::Point c = view.at(nodes[i].x, nodes[i].y);
    cv::circle(m, c, 7, cv::Scalar(0, 0, 200), 2, cv::LINE_AA);
    cv::putText(m, std::to_string(i), c + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
  }
}

}  // namespace

int main(int argc, char** argv) {
  tb::SeedRange seeds{1, 3};
  int routes = 50;
  std::string out_dir = "07_topological_navigation_out";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      const auto r = tb::seeds_option("07_topological_navigation", argv[++i]);
      if (!r) return 2;
      seeds = *r;
    } else if (arg == "--routes" && i + 1 < argc) {
      routes = std::atoi(argv[++i]);
    } else if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: 07_topological_navigation [--seeds A-B] [--routes N] [--out DIR]\n");
      return 2;
    }
  }
  if (routes < 1 || routes > 100000) {
    std::fprintf(stderr, "07_topological_navigation: --routes must be in [1, 100000]\n");
    return 2;
  }
  std::filesystem::create_directories(out_dir);

  int total_trials = 0, total_successes = 0, total_dual = 0, total_relocalizations = 0;
  double total_error = 0.0;
  int min_words = 1 << 30, max_words = 0, min_nodes = 1 << 30, max_nodes = 0;
  for (long seed = seeds.first; seed <= seeds.last; ++seed) {
    tb::OmniArena::Params ap = tb::OmniArena::small();
    ap.seed = static_cast<std::uint64_t>(seed);
    const tb::OmniArena arena(ap);
    const tb::GroundPose start{1.2, 1.2, -kPi / 2};
    const tb::RecordedRun run = demonstrate(arena, start, static_cast<std::uint64_t>(seed));

    // Table 2: the vocabulary of the demonstration's egomotion.
    nav::EgomotionSampler sampler(arena.camera(), nav::EgomotionSampler::Params{});
    std::vector<Eigen::Vector2d> samples;
    for (const auto& f : run.frames) {
      if (const auto s = sampler.observe(f)) samples.push_back(*s);
    }
    Eigen::MatrixXd data(static_cast<Eigen::Index>(samples.size()), 2);
    for (std::size_t i = 0; i < samples.size(); ++i) data.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
    const voc::MotorVocabulary vocabulary = voc::MotorVocabulary::learn_auto(data, static_cast<std::uint64_t>(seed), 5);
    for (int w = 0; w < vocabulary.size(); ++w) {
      const voc::MotorWord& word = vocabulary.word(w);
      const std::optional<int> dual = vocabulary.dual(w);
      std::printf("word seed=%ld id=%d label=\"%s\" T_y=%.3f omega_z_deg_s=%.2f support=%zu dual=%s\n", seed, w, word.label.c_str(),
                  word.centroid.x(), word.centroid.y() * kDeg, word.support, dual ? vocabulary.word(*dual).label.c_str() : "none");
    }

    // Fig. 12-13: the map of the same run.
    topo::PanoramicCompass::Params cp;
    cp.image_size = nav::MapImageParams{}.size;
    cp.centre = {arena.camera().params().cx, arena.camera().params().cy};
    cp.r_min = arena.camera().params().ring_inner + 4.0;
    cp.r_max = arena.camera().params().ring_outer - 4.0;
    nav::Mapper::Params mp;
    mp.builder.ssd_threshold = 0.006;
    mp.compass = cp;
    mp.compass->max_angle = kPi;
    nav::Mapper mapper(arena.camera(), vocabulary, mp);
    for (const auto& f : run.frames) mapper.observe(f);
    mapper.finish();
    const topo::TopologicalMap& map = mapper.map();
    std::vector<tb::GroundPose> node_poses;  // where each node's image was taken
    for (const long long k : mapper.node_frames()) node_poses.push_back(run.poses[static_cast<std::size_t>(k)]);
    for (std::size_t n = 0; n < node_poses.size(); ++n) {
      std::printf("node seed=%ld id=%zu x=%.2f y=%.2f heading_deg=%.1f\n", seed, n, node_poses[n].x, node_poses[n].y,
                  node_poses[n].theta * kDeg);
    }
    for (const topo::Link& l : map.links()) {
      if (l.dual) continue;
      std::printf("link seed=%ld from=%d to=%d word=\"%s\" length_m=%.2f\n", seed, l.from, l.to, vocabulary.word(l.word).label.c_str(),
                  distance(node_poses[static_cast<std::size_t>(l.from)], node_poses[static_cast<std::size_t>(l.to)]));
    }

    // Navigation with changed lighting, slip and heading noise.
    nav::Navigator::Params np;
    np.image = mp.image;
    np.compass = cp;
    np.compass->max_angle = kPi;  // mid-arc both ends of a link can be 45° away in heading
    np.heading_sign = -1.0;  // this camera turns the image by −Δθ (tests: topomap.PanoramicCompass)
    np.lateral_gain = 3.0;                 // steer back onto the demonstrated line (PanoramicCompass::displacement)
    np.forward_bearing = kPi / 2;          // this camera shows the robot's forward axis straight down the image
    nav::Navigator navigator(map, nav::Navigator::word_velocities(vocabulary, kSpeed), np);
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 7919u);
    std::uniform_int_distribution<int> pick(0, map.size() - 1);
    std::normal_distribution<double> unit(0.0, 1.0);
    int successes = 0, dual_trials = 0, relocalizations = 0;
    double error_sum = 0.0;
    std::vector<std::vector<tb::GroundPose>> shown;
    for (int t = 0; t < routes; ++t) {
      int from = pick(rng), to = pick(rng);
      while (to == from) to = pick(rng);
      tb::GroundPose pose = node_poses[static_cast<std::size_t>(from)];
      pose.x += 0.05 * unit(rng);
      pose.y += 0.05 * unit(rng);
      pose.theta += 2.0 / kDeg * unit(rng);
      tb::OmniRobot::Params rp;
      rp.dt = kDt;
      rp.slip_bias = 0.05;
      rp.slip_sigma = 0.05;
      rp.heading_sigma = 0.3 / kDeg;
      rp.omega_bias = 0.5 / kDeg;
      rp.light_gain = 0.92;
      rp.light_offset = 12.0;
      rp.seed = static_cast<std::uint64_t>(seed) * 100000u + static_cast<std::uint64_t>(t);
      tb::OmniRobot robot(arena, pose, rp);
      Tracked camera(robot);
      const nav::NavigationResult r = navigator.navigate(camera, robot, to);
      const double error = distance(robot.pose(), node_poses[static_cast<std::size_t>(to)]);
      const bool ok = r.arrived() && error <= kSuccessRadius;
      successes += ok;
      if (ok) error_sum += error;
      bool dual = false;
      const topo::Plan p = topo::plan(map, r.start_node >= 0 ? r.start_node : from, to);
      for (const std::size_t l : p.links) dual = dual || map.links()[l].dual;
      dual_trials += dual;
      relocalizations += r.relocalizations;
      std::printf("trial seed=%ld trial=%d from=%d to=%d start_node=%d status=%s frames=%d relocalizations=%d final_error_m=%.3f "
                  "against_learned_direction=%d success=%d\n",
                  seed, t, from, to, r.start_node, status_name(r.status), r.frames, r.relocalizations, error, dual ? 1 : 0, ok ? 1 : 0);
      if (shown.size() < 6) shown.push_back(camera.path);
    }
    std::printf("result seed=%ld words=%d nodes=%d links=%zu trials=%d navigation_success=%.3f mean_final_error_m=%.3f "
                "against_learned_direction=%d relocalizations=%d\n",
                seed, vocabulary.size(), map.size(), map.links().size(), routes, static_cast<double>(successes) / routes,
                successes > 0 ? error_sum / successes : 0.0, dual_trials, relocalizations);
    std::fflush(stdout);
    total_trials += routes;
    total_successes += successes;
    total_error += error_sum;
    total_dual += dual_trials;
    total_relocalizations += relocalizations;
    min_words = std::min(min_words, vocabulary.size());
    max_words = std::max(max_words, vocabulary.size());
    min_nodes = std::min(min_nodes, map.size());
    max_nodes = std::max(max_nodes, map.size());

    if (seed == seeds.first) {
      const TopView view;
      cv::Mat fig12 = view.canvas();
      draw_path(fig12, view, run.poses, cv::Scalar(160, 160, 160), 2);
      draw_nodes(fig12, view, node_poses);
      cv::imwrite(out_dir + "/navigation_fig12_map.png", fig12);
      const int columns = 6, side = map.image_size().width;
      const int rows = (map.size() + columns - 1) / columns;
      cv::Mat fig13(rows * (side + 20), columns * side, CV_8UC1, cv::Scalar(255));
      for (int n = 0; n < map.size(); ++n) {
        const cv::Rect cell((n % columns) * side, (n / columns) * (side + 20) + 20, side, side);
        map.node(n).image.copyTo(fig13(cell));
        cv::putText(fig13, "node " + std::to_string(n), cv::Point(cell.x + 4, cell.y - 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    cv::Scalar(0), 1, cv::LINE_AA);
      }
      cv::imwrite(out_dir + "/navigation_fig13_nodes.png", fig13);
      cv::Mat fig14 = view.canvas();
      draw_path(fig14, view, run.poses, cv::Scalar(200, 200, 200), 6);
      draw_nodes(fig14, view, node_poses);
      const cv::Scalar colours[] = {{200, 0, 0}, {0, 150, 0}, {0, 120, 255}, {160, 0, 160}, {0, 160, 160}, {90, 90, 0}};
      for (std::size_t i = 0; i < shown.size(); ++i) draw_path(fig14, view, shown[i], colours[i % 6], 2);
      cv::imwrite(out_dir + "/navigation_fig14_runs.png", fig14);
    }
  }
  std::printf("result words=%d-%d nodes=%d-%d trials=%d navigation_success=%.3f mean_final_error_m=%.3f against_learned_direction=%d "
              "relocalizations=%d\n",
              min_words, max_words, min_nodes, max_nodes, total_trials, static_cast<double>(total_successes) / total_trials,
              total_successes > 0 ? total_error / total_successes : 0.0, total_dual, total_relocalizations);
  return 0;
}
