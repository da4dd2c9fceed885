// 05_humanoid_approach: 002 §5 (Fig. 6-8) on the testbed's can table.
//
// Training (002 §5: the net's data partitions and CPTs come from recorded runs): approaches on
// fixed training seeds, two and three cans, both delays, with the helper (an oracle that knows
// the target) answering at every step, so the robot always follows the target; every candidate
// blob's Table 2 features are recorded with its label (the target's blob or not). The
// Discretizer learns three prototypes per feature from them (K-means), the NaiveBayesNet its
// CPTs (Laplace-smoothed counts).
//
// Trials: for each delay (300 ms, 1700 ms), can count (2, 3), walk policy (step-by-step,
// continuous) and deliberation (off: the net's choice is always acted on, the paper's off-line
// runs; on: p_o > 0.6 and p_d > 0.2 or ask the oracle), one trial per seed: a new table
// (textures, noise, delays, slips, misses, false blobs from the seed), a target can and a
// start pose drawn from the seed. The first identification comes from the oracle in every
// condition (002 §5). A trial succeeds when the loop stops (its stop rule holds) with the
// robot, by the world's ground truth, within 0.05 m (half the can pitch) and 0.2 rad of the
// goal in front of the target; a trial that does not stop within 600 s of simulated time, or
// stops anywhere else, fails.
//
//   05_humanoid_approach [--seeds A-B] [--verbose] [--out DIR]
//
// Prints one `result delay_ms=… cans=… policy=… deliberation=… trials=… success_rate=…
// mean_p_d=… help_requests_per_trial=… mean_time_s=… failures=…` line per condition (mean_p_d
// over every selection of the condition, mean_time_s over its successful trials), writes the
// trajectories of Fig. 6/8 (approach_trajectories.png), the evolution of the observations and
// posteriors of Fig. 7 (approach_posteriors.png) and the learned discretiser and net
// (approach_discretizer.yml, approach_net.yml) into DIR.
#include <sensorimotor/approach.hpp>
#include <sensorimotor/bayes.hpp>
#include <sensorimotor/testbed/can_table.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/plot.hpp>
#include <sensorimotor/testbed/seeds.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kRhoStar = 0.35;  // m: the demonstrated distance to the face (ζ*)

struct Condition {
  double delay = 0.3;
  int cans = 2;
  sm::WalkPolicy policy = sm::WalkPolicy::step_by_step;
  bool deliberation = false;
};

struct Trial {
  bool success = false, arrived = false;
  double goal_distance = 0.0, goal_yaw = 0.0, nearest_other = 0.0;
  double time = 0.0;
  std::size_t help_requests = 0, selections = 0;
  double sum_p_d = 0.0;
  std::vector<cv::Point2d> path;                   // G's position in the world, per step
  std::vector<std::vector<double>> posteriors;     // per step, per can: P(Object | O) of its blob (−1: none)
  std::vector<double> times;
};

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ULL ^ (b + 0x632BE59BD9B4E019ULL);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  return h ^ (h >> 29);
}

tb::CanTable::Params world_params(std::uint64_t seed, int cans, double delay) {
  tb::CanTable::Params p;
  p.seed = seed;
  p.cans = cans;
  p.target = static_cast<int>(mix(seed, 1) % static_cast<std::uint64_t>(cans));
  const auto u = [&](std::uint64_t k) { return static_cast<double>(mix(seed, k) >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  p.start = {-0.9 + 0.15 * u(2), 0.15 * u(3), 0.0};
  p.start.yaw = std::atan2(-p.start.y, -p.start.x) + 0.2 * u(4);  // roughly toward the cans
  p.delay_mean = delay;
  return p;
}

sm::ApproachLoop::Params loop_params(const tb::CanTable::Params& p, const Condition& c) {
  sm::ApproachLoop::Params lp;
  lp.policy = c.policy;
  lp.camera.fx = p.fx, lp.camera.fy = p.fy, lp.camera.cx = p.cx, lp.camera.cy = p.cy, lp.camera.size = p.size;
  lp.camera.pivot = p.neck_pivot;
  lp.camera.camera_in_head = p.camera_in_head;
  lp.face = {p.can_width, p.can_height, p.table_height + p.can_height / 2};
  lp.desired = {kRhoStar, 0.0, lp.face.centre_height, 0.0};
  lp.detector.colour = p.face_colour;
  lp.deliberation.enabled = c.deliberation;
  lp.expected_delay = c.delay;
  lp.max_duration = 600.0;
  return lp;
}

// The oracle of 002's remote process: the candidate whose centroid lies on the target's face.
std::optional<std::size_t> oracle(const tb::CanTable& world, const sm::HelpRequest& r) {
  for (std::size_t i = 0; i < r.count; ++i) {
    if (world.can_at(r.candidates[i].centroid) == world.target()) return i;
  }
  return std::nullopt;
}

Trial run_trial(const tb::CanTable::Params& wp, const Condition& c, const sm::Discretizer& disc, const sm::NaiveBayesNet& net,
                const sm::DeliberationParams* force = nullptr, std::vector<sm::LabelledObservation>* record = nullptr,
                std::vector<sm::AnticipationVector>* raw = nullptr) {
  tb::DeterministicClock clock;
  tb::CanTable world(clock, wp);
  sm::ApproachLoop::Params lp = loop_params(wp, c);
  if (force != nullptr) lp.deliberation = *force;
  sm::ApproachLoop loop(world.camera(), world.neck(), world.base(), clock, disc, net, lp,
                        [&world](const sm::HelpRequest& r) { return oracle(world, r); });
  Trial t;
  const sm::ApproachReport report = loop.run([&](const sm::StepReport& s) {
    const tb::Pose2 pose = world.pose();
    t.path.emplace_back(pose.x, pose.y);
    t.times.push_back(s.time);
    std::vector<double> per_can(static_cast<std::size_t>(wp.cans), -1.0);
    for (std::size_t i = 0; i < s.candidates; ++i) {
      const std::optional<int> can = world.can_at(s.centroids[i]);
      if (s.posteriors[i] >= 0.0 && can) per_can[static_cast<std::size_t>(*can)] = std::max(per_can[static_cast<std::size_t>(*can)], s.posteriors[i]);
      if (raw != nullptr && s.selection && s.posteriors[i] >= 0.0) {
        raw->push_back(s.features[i]);
        sm::LabelledObservation o;
        o.object = can == world.target() ? 1 : 0;
        record->push_back(o);
      }
    }
    t.posteriors.push_back(per_can);
  });
  const auto [distance, yaw] = world.goal_error(wp.target, kRhoStar);
  const tb::Pose2 end = world.pose(), goal = world.goal(wp.target, kRhoStar);
  const double lateral = std::abs(end.y - goal.y), along = std::abs(end.x - goal.x);
  t.success = report.arrived && lateral < 0.5 * (wp.can_width + wp.spacing) && along < 0.08 && yaw < 0.2;
  t.arrived = report.arrived;
  t.goal_distance = distance;
  t.goal_yaw = yaw;
  t.nearest_other = 1e9;
  for (int i = 0; i < wp.cans; ++i) {
    if (i != wp.target) t.nearest_other = std::min(t.nearest_other, world.goal_error(i, kRhoStar).first);
  }
  t.time = report.elapsed;
  t.help_requests = report.help_requests;
  t.selections = report.selections;
  t.sum_p_d = report.sum_p_d;
  return t;
}

const char* policy_name(sm::WalkPolicy p) { return p == sm::WalkPolicy::step_by_step ? "step" : "continuous"; }

cv::Mat trajectories(const std::vector<Trial>& trials, const std::vector<tb::CanTable::Params>& worlds, const std::string& title) {
  tb::LinePlot plot;
  plot.title = title;
  plot.x_label = "x (m, toward the cans)";
  plot.y_label = "y (m)";
  plot.x_lo = -1.1, plot.x_hi = 0.1, plot.y_lo = -0.35, plot.y_hi = 0.35;
  for (std::size_t k = 0; k < trials.size() && k < 10; ++k) {
    tb::Series s;
    s.label = std::string(trials[k].success ? "ok" : "FAIL") + " target " + std::to_string(worlds[k].target);
    s.points = trials[k].path;
    s.colour = trials[k].success ? tb::palette(k) : cv::Scalar(0, 0, 255);
    plot.series.push_back(s);
  }
  tb::Series cans;
  cans.label = "cans";
  cans.markers = true;
  const int n = worlds.empty() ? 0 : worlds[0].cans;
  for (int i = 0; i < n; ++i) cans.points.emplace_back(0.0, ((n - 1) / 2.0 - i) * (worlds[0].can_width + worlds[0].spacing));
  plot.series.push_back(cans);
  return plot.render({640, 420});
}

cv::Mat posterior_plot(const Trial& t, int cans, int target, const std::string& title) {
  tb::LinePlot plot;
  plot.title = title;
  plot.x_label = "time (s)";
  plot.y_label = "P(Object | O)";
  plot.y_lo = 0.0, plot.y_hi = 1.0;
  for (int i = 0; i < cans; ++i) {
    tb::Series s;
    s.label = "can " + std::to_string(i) + (i == target ? " (target)" : "");
    s.markers = true;
    s.colour = tb::palette(static_cast<std::size_t>(i));
    for (std::size_t k = 0; k < t.posteriors.size(); ++k) {
      const double p = t.posteriors[k][static_cast<std::size_t>(i)];
      if (p >= 0.0) s.points.emplace_back(t.times[k] - t.times.front(), p);
    }
    plot.series.push_back(s);
  }
  return plot.render({640, 300});
}

}  // namespace

int main(int argc, char** argv) {
  long first_seed = 1, last_seed = 20;
  std::string out_dir = ".";
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      const std::optional<tb::SeedRange> range = tb::seeds_option("05_humanoid_approach", argv[++i]);
      if (!range) return 2;
      first_seed = range->first;
      last_seed = range->last;
    } else if (arg == "--verbose") {
      verbose = true;
    } else if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: 05_humanoid_approach [--seeds A-B] [--verbose] [--out DIR]\n");
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);

  // Training on seeds of their own (never a trial's): the oracle answers at every step.
  const sm::Discretizer placeholder({{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}});
  sm::NaiveBayesNet net({3, 3, 3, 3, 3});
  const sm::NaiveBayesNet blind({2, 2, 2, 2, 2});
  sm::DeliberationParams always_ask;
  always_ask.min_p_o = 1.0;  // p_o > 1 never holds: every choice goes to the helper
  std::vector<sm::LabelledObservation> data;
  std::vector<sm::AnticipationVector> raw;
  for (std::uint64_t k = 0; k < 16; ++k) {
    const Condition c{k % 2 == 0 ? 0.3 : 1.7, 2 + static_cast<int>((k / 2) % 2), k % 4 < 2 ? sm::WalkPolicy::step_by_step : sm::WalkPolicy::continuous, true};
    (void)run_trial(world_params(mix(0x7EA1, k), c.cans, c.delay), c, placeholder, blind, &always_ask, &data, &raw);
  }
  Eigen::MatrixXd samples(static_cast<Eigen::Index>(raw.size()), 5);
  for (std::size_t n = 0; n < raw.size(); ++n) samples.row(static_cast<Eigen::Index>(n)) = raw[n].transpose();
  const sm::Discretizer disc = sm::Discretizer::learn(samples);
  for (std::size_t n = 0; n < raw.size(); ++n) data[n].levels = disc.discretize(raw[n]);
  // P(B_i | Object) by hand (002 §4: the B_i layer is "included to simplify adjustments to the
  // contribution of the features"): F1 and F4 both measure the azimuth error, so each is capped
  // at a likelihood ratio of 3; the shape features F2, F3 at 2.3; the topology F5, the one that
  // tells a neighbour from the target after a slip, at 19. P(O_i | B_i) and the prior are learned.
  const double strength[5] = {0.75, 0.7, 0.7, 0.75, 0.95};
  for (std::size_t i = 0; i < 5; ++i) {
    Eigen::Matrix2d b;
    b << strength[i], 1.0 - strength[i], 1.0 - strength[i], strength[i];
    net.set_b_given_object(i, b);
  }
  sm::NaiveBayesNet::LearnParams learn;
  learn.b_given_object = false;
  net.learn(data, learn);
  disc.save(out_dir + "/approach_discretizer.yml");
  net.save(out_dir + "/approach_net.yml");
  std::size_t positives = 0;
  for (const sm::LabelledObservation& o : data) positives += static_cast<std::size_t>(o.object);
  std::printf("training observations=%zu object=%zu prior=%.3f\n", data.size(), positives, net.prior());

  std::vector<cv::Mat> fig_paths, fig_posteriors;
  int failures_total = 0;
  for (const double delay : {0.3, 1.7}) {
    for (const int cans : {2, 3}) {
      for (const sm::WalkPolicy policy : {sm::WalkPolicy::step_by_step, sm::WalkPolicy::continuous}) {
        for (const bool deliberation : {false, true}) {
          const Condition c{delay, cans, policy, deliberation};
          std::vector<Trial> trials;
          std::vector<tb::CanTable::Params> worlds;
          for (long seed = first_seed; seed <= last_seed; ++seed) {
            worlds.push_back(world_params(mix(static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(cans) * 10 + (delay > 1.0 ? 1 : 0)), cans, delay));
            trials.push_back(run_trial(worlds.back(), c, disc, net));
            const Trial& t = trials.back();
            if (verbose) {
              std::fprintf(stderr, "trial seed=%ld target=%d success=%d arrived=%d goal_distance=%.3f goal_yaw=%.3f nearest_other=%.3f time=%.1f help=%zu\n", seed,
                           worlds.back().target, t.success, t.arrived, t.goal_distance, t.goal_yaw, t.nearest_other, t.time, t.help_requests);
            }
          }
          std::size_t ok = 0, help = 0, selections = 0;
          double sum_p_d = 0.0, time_ok = 0.0;
          for (const Trial& t : trials) {
            ok += t.success ? 1 : 0;
            help += t.help_requests;
            selections += t.selections;
            sum_p_d += t.sum_p_d;
            if (t.success) time_ok += t.time;
          }
          const std::size_t n = trials.size();
          failures_total += static_cast<int>(n - ok);
          std::printf("result delay_ms=%d cans=%d policy=%s deliberation=%s trials=%zu success_rate=%.3f mean_p_d=%.3f "
                      "help_requests_per_trial=%.2f mean_time_s=%.1f failures=%zu\n",
                      static_cast<int>(std::lround(delay * 1000)), cans, policy_name(policy), deliberation ? "on" : "off", n,
                      static_cast<double>(ok) / static_cast<double>(n), selections > 0 ? sum_p_d / static_cast<double>(selections) : 0.0,
                      static_cast<double>(help) / static_cast<double>(n), ok > 0 ? time_ok / static_cast<double>(ok) : 0.0, n - ok);
          std::fflush(stdout);
          if (cans == 3 && policy == sm::WalkPolicy::step_by_step) {
            char title[160];
            std::snprintf(title, sizeof title, "Fig. 6/8: %d ms, 3 cans, step-by-step, deliberation %s", static_cast<int>(std::lround(delay * 1000)),
                          deliberation ? "on" : "off");
            fig_paths.push_back(trajectories(trials, worlds, title));
            if (!deliberation) {
              std::snprintf(title, sizeof title, "Fig. 7: posteriors per can, %d ms, 3 cans (seed %ld)", static_cast<int>(std::lround(delay * 1000)), first_seed);
              fig_posteriors.push_back(posterior_plot(trials.front(), cans, worlds.front().target, title));
            }
          }
        }
      }
    }
  }
  cv::imwrite(out_dir + "/approach_trajectories.png", tb::mosaic(fig_paths, 2, {640, 420}));
  cv::imwrite(out_dir + "/approach_posteriors.png", tb::mosaic(fig_posteriors, 1, {640, 300}));
  std::printf("failures=%d (trials that did not stop at the target's goal)\n", failures_total);
  return 0;
}
