// 02_body_definition: the experiments of 000 §IV on the testbed arm world, one trial per seed.
//
// For every condition of Table I it runs BodyExplorer (babbling or a periodic pattern → PID →
// robot; frames → BodyDefinition → memory) until the memory holds its capacity, and prints
//   result experiment=<name> trials=<n> capacity=<N> fill_time_mean_s=<x> fill_time_sd_s=<x> body_rate=<x>
//          fill_time_median_s=<x> unfilled_trials=<k>
// (a trial that does not fill within max_duration counts at max_duration in the mean, sd and
// median, and in unfilled_trials). Exp. 3(a) (Fig. 17) runs at least 20 seeds (the range
// given, extended from its first seed when shorter), from two home postures (the edge of the
// view, Fig. 19 (d), and mid-view), and prints the one-sided exact Mann–Whitney U p-values of
// "fills faster than at 0 % attraction":
//   result experiment=exp3a_mann_whitney home=<edge|mid> seeds=<A-B> p_25_vs_0=<p> p_50_vs_0=<p>
// A stored record is body when at least half of its blob pixels are arm, glove or stick in the
// world's ground truth. Exp. 3(b) fills a memory of 100 records, then for commands drawn by
// global babbling (attraction 0, so that they do not land on remembered postures) compares
// the anticipated location X_s^p with where that point of the arm really is after the
// movement, for eq. (18)–(20) alone, anticipate_linear and anticipate_compensated:
//   result experiment=exp3b_anticipation median_error_px=<x> eq18_median_error_px=<x> linear_median_error_px=<x>
// Pictures (Fig. 10/11/15/17 memory growth, Fig. 14/16 body images, Fig. 18 anticipation) go
// to --out.
//
//   02_body_definition [--seeds A-B | --trials N] [--only PREFIX] [--out DIR]
// (default seeds 1-5; --trials N = seeds 1-N; --only runs the experiments whose name starts
// with PREFIX, e.g. exp3a, and writes no figures)
#include <sensorimotor/body.hpp>
#include <sensorimotor/motor/joint_range.hpp>
#include <sensorimotor/testbed.hpp>
#include <sensorimotor/testbed/rank_test.hpp>
#include <sensorimotor/testbed/seeds.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

enum class Motion { rectangular, sinusoidal, babbling };

struct Condition {
  std::string name;
  std::size_t capacity = 25;
  Motion motion = Motion::rectangular;
  int active_joint = 0;  // for Exp. 1: the one arm joint that moves; -1 = all
  bool move_head = false;
  tb::ArmWorld::Distractor distractor = tb::ArmWorld::Distractor::none;
  tb::ArmWorld::Hand hand = tb::ArmWorld::Hand::bare;
  double attraction = 0.0;
  // s of robot time before a trial gives up. The paper ran every trial until it filled (Table
  // III: the wrist took 542 ± 189 s); 1500 s lets ours fill too, and a trial that does not
  // is reported (unfilled_trials), never dropped.
  double max_duration = 1500.0;
  double arm_home_shoulder = 0.0;  // normalised shoulder of the home posture
};

struct Trial {
  bool filled = false;
  double fill_time = 0.0;
  std::size_t records = 0;
  std::size_t body_records = 0;
  std::size_t frames = 0, frames_in_view = 0;  // frames seen; of them, with a quarter of the arm in view
  std::vector<cv::Point2d> growth;  // (t, memory size)
  std::vector<cv::Mat> body_images;
};

sm::PidController::Params pid(Eigen::Index joints) {
  // K_p = 6 /s, a small integral over the last 5 steps (100 ms), no derivative; 1.5 rad/s.
  return sm::PidController::Params::uniform(joints, 6.0, 0.05, 0.0, 1.5, 5);
}

sm::BodyDefinition::Params body_params(std::size_t capacity) {
  sm::BodyDefinition::Params p;
  p.memory.capacity = capacity;
  p.memory.head_joints = tb::ArmWorld::kHeadJoints;
  p.memory.arm_joints = tb::ArmWorld::kArmJoints;
  return p;
}

std::unique_ptr<sm::MotorPattern> make_pattern(const Condition& c,
                                               sm::robot::JointGroup& head, sm::robot::JointGroup& arm, std::uint64_t seed) {
  const Eigen::VectorXd head_home = Eigen::VectorXd::Zero(tb::ArmWorld::kHeadJoints);
  Eigen::VectorXd arm_home = Eigen::VectorXd::Zero(tb::ArmWorld::kArmJoints);
  arm_home[0] = c.arm_home_shoulder;
  std::vector<bool> active(tb::ArmWorld::kArmJoints, c.active_joint < 0);
  if (c.active_joint >= 0) active[static_cast<std::size_t>(c.active_joint)] = true;
  if (c.motion != Motion::babbling) {
    sm::PeriodicPattern::Params p;
    p.shape = c.motion == Motion::rectangular ? sm::PeriodicPattern::Shape::rectangular : sm::PeriodicPattern::Shape::sinusoidal;
    p.period = 4.0;
    p.amplitude = 0.4;
    p.head_home = head_home;
    p.arm_home = arm_home;
    p.arm_active = active;
    return std::make_unique<sm::PeriodicPattern>(p);
  }
  sm::BabblingPattern::Params p;
  p.babbling.head_home = head_home;
  p.babbling.arm_home = arm_home;
  p.babbling.arm_active = active;
  p.babbling.attraction_rate = c.attraction;
  p.babbling.seed = seed * 7 + 3;
  p.move_head = c.move_head;
  p.head_lower = head.lower_limits();
  p.head_upper = head.upper_limits();
  p.arm_lower = arm.lower_limits();
  p.arm_upper = arm.upper_limits();
  return std::make_unique<sm::BabblingPattern>(p);
}

// A quarter of the bare arm's image area (links 170 × 36, 140 × 32 and 45 × 34 px).
constexpr int kArmInViewPixels = (170 * 36 + 140 * 32 + 45 * 34) / 4;

double body_fraction(const cv::Mat& blob_mask, const cv::Mat& truth) {
  const int blob = cv::countNonZero(blob_mask);
  if (blob == 0) return 0.0;
  return static_cast<double>(cv::countNonZero(blob_mask & truth)) / blob;
}

Trial run_trial(const Condition& c, std::uint64_t seed, sm::BodyDefinition* keep = nullptr) {
  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = seed;
  wp.distractor = c.distractor;
  wp.hand = c.hand;
  tb::ArmWorld world(clock, wp);
  auto pattern = make_pattern(c, world.head(), world.arm(), seed);
  sm::BodyDefinition local(body_params(c.capacity));
  sm::BodyDefinition& body = keep != nullptr ? *keep : local;
  sm::BodyExplorer::Params ep;
  ep.duration = c.max_duration;
  ep.target_records = c.capacity;
  ep.head_pid = pid(tb::ArmWorld::kHeadJoints);
  ep.arm_pid = pid(tb::ArmWorld::kArmJoints);
  sm::BodyExplorer explorer(world.camera(), world.head(), world.arm(), clock, *pattern, body, ep);
  Trial trial;
  trial.growth.emplace_back(0.0, 0.0);
  const sm::ExplorationReport report = explorer.run([&](const sm::BodyObservation& seen, double stamp) {
    ++trial.frames;
    trial.frames_in_view += cv::countNonZero(world.body_mask()) >= kArmInViewPixels ? 1 : 0;
    if (!seen.stored) return;
    ++trial.records;
    trial.body_records += body_fraction(seen.blob_mask, world.body_mask()) >= 0.5 ? 1 : 0;
    trial.growth.emplace_back(stamp, static_cast<double>(body.memory().size()));
  });
  trial.filled = report.filled;
  trial.fill_time = report.elapsed;
  trial.growth.emplace_back(report.elapsed, static_cast<double>(body.memory().size()));
  for (std::size_t i = 0; i < body.memory().size(); ++i) trial.body_images.push_back(body.memory().record(i).body_image);
  return trial;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

struct Summary {
  double mean = 0.0, sd = 0.0, median = 0.0, body_rate = 0.0, in_view = 0.0;
  int unfilled = 0;
};

Summary summarise(const std::vector<Trial>& trials) {
  Summary s;
  std::size_t records = 0, body = 0, frames = 0, in_view = 0;
  for (const Trial& t : trials) {
    frames += t.frames;
    in_view += t.frames_in_view;
    s.mean += t.fill_time;
    records += t.records;
    body += t.body_records;
    s.unfilled += t.filled ? 0 : 1;
  }
  s.mean /= static_cast<double>(trials.size());
  for (const Trial& t : trials) s.sd += (t.fill_time - s.mean) * (t.fill_time - s.mean);
  s.sd = trials.size() > 1 ? std::sqrt(s.sd / static_cast<double>(trials.size() - 1)) : 0.0;
  s.in_view = frames > 0 ? static_cast<double>(in_view) / static_cast<double>(frames) : 0.0;
  s.body_rate = records > 0 ? static_cast<double>(body) / static_cast<double>(records) : 0.0;
  std::vector<double> times;
  for (const Trial& t : trials) times.push_back(t.fill_time);
  s.median = median(times);
  return s;
}

// --- Exp. 3(b): where is the remembered point of the arm after a commanded movement? ---

// A view point expressed on the arm's skeleton: link, fraction along it, signed offset.
struct SkeletonPoint {
  int link = 0;
  double along = 0.0, offset = 0.0;
};

std::vector<std::pair<cv::Point2d, cv::Point2d>> links_in_view(const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q) {
  const tb::ArmPoints p = tb::arm_points(arm_q);
  const cv::Point2d o(tb::view_origin(head_q));
  return {{p.shoulder - o, p.elbow - o}, {p.elbow - o, p.wrist - o}, {p.wrist - o, p.tip - o}};
}

SkeletonPoint to_skeleton(cv::Point2d x, const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q) {
  SkeletonPoint best;
  double best_d = 1e300;
  const auto links = links_in_view(head_q, arm_q);
  for (int i = 0; i < 3; ++i) {
    const cv::Point2d a = links[static_cast<std::size_t>(i)].first, b = links[static_cast<std::size_t>(i)].second;
    const cv::Point2d ab = b - a;
    const double len2 = ab.dot(ab);
    const double t = std::clamp((x - a).dot(ab) / len2, 0.0, 1.0);
    const cv::Point2d foot = a + t * ab;
    const double d = std::hypot(x.x - foot.x, x.y - foot.y);
    if (d < best_d) {
      best_d = d;
      const cv::Point2d normal(-ab.y / std::sqrt(len2), ab.x / std::sqrt(len2));
      best = {i, t, (x - foot).dot(normal)};
    }
  }
  return best;
}

cv::Point2d from_skeleton(const SkeletonPoint& s, const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q) {
  const auto links = links_in_view(head_q, arm_q);
  const cv::Point2d a = links[static_cast<std::size_t>(s.link)].first, b = links[static_cast<std::size_t>(s.link)].second;
  const cv::Point2d ab = b - a;
  const double len = std::sqrt(ab.dot(ab));
  return a + s.along * ab + s.offset * cv::Point2d(-ab.y / len, ab.x / len);
}

struct AnticipationResult {
  std::vector<double> errors;         // px, one per command (anticipate_compensated)
  std::vector<double> eq18_errors;    // px, the same commands by eq. (18)–(20) alone
  std::vector<double> linear_errors;  // px, by anticipate_linear
  std::vector<cv::Mat> pairs;         // anticipated above actual, for Fig. 18
};

AnticipationResult exp3b(std::uint64_t seed, int commands) {
  Condition fill{"exp3b_fill", 100, Motion::babbling, -1, true};
  fill.attraction = 0.25;
  sm::BodyDefinition body(body_params(100));
  (void)run_trial(fill, seed, &body);
  const sm::VisuomotorMemory& memory = body.memory();
  const std::optional<Eigen::MatrixXd> J_x_qh = body.view_shift().jacobian();
  if (J_x_qh) std::printf("view_shift seed=%llu pairs=%zu J_x_qh_px_per_rad=[%.1f %.1f; %.1f %.1f] (testbed: [-400 0; 0 400])\n",
                          static_cast<unsigned long long>(seed), body.view_shift().pairs(), (*J_x_qh)(0, 0), (*J_x_qh)(0, 1),
                          (*J_x_qh)(1, 0), (*J_x_qh)(1, 1));

  tb::DeterministicClock clock;
  tb::ArmWorld::Params wp;
  wp.seed = seed;
  tb::ArmWorld world(clock, wp);
  const Eigen::VectorXd hl = world.head().lower_limits(), hh = world.head().upper_limits();
  const Eigen::VectorXd al = world.arm().lower_limits(), ah = world.arm().upper_limits();
  // Commands from the global babbling the robot explores with (attraction 0: head and arm
  // about home, σ = 0.3), so that they need not land next to a remembered posture.
  sm::BiasedBabbling::Params bp;
  bp.head_home = Eigen::VectorXd::Zero(tb::ArmWorld::kHeadJoints);
  bp.arm_home = Eigen::VectorXd::Zero(tb::ArmWorld::kArmJoints);
  bp.attraction_rate = 0.0;
  bp.seed = seed * 31 + 5;
  sm::BiasedBabbling babbling(bp);
  AnticipationResult out;
  for (int i = 0; i < commands; ++i) {
    const sm::BabblingTarget target = babbling.next();
    const Eigen::VectorXd q_h = sm::denormalize(target.head, hl, hh), q_a = sm::denormalize(target.arm, al, ah);
    // X_s^p of eq. (18)–(20) with the head's learned image shift and the memory's arm slope
    // (docs/body.md).
    const auto anticipated = J_x_qh ? memory.anticipate_compensated(q_h, q_a, *J_x_qh, tb::ArmWorld::kViewSize)
                                    : memory.anticipate_linear(q_h, q_a, tb::ArmWorld::kViewSize);
    if (!anticipated) continue;
    // Execute the command, then look (5 s later, as Fig. 18).
    world.head().command_positions(q_h);
    world.arm().command_positions(q_a);
    clock.advance(5.0);
    const Eigen::VectorXd reached_h = world.head().positions(), reached_a = world.arm().positions();
    // The error of a prediction: its distance to where its record's point of the arm now is.
    const auto error = [&](const sm::Anticipation& a, cv::Point2d* truth_out = nullptr) {
      const sm::VisuomotorRecord& k = memory.record(a.record_index);
      const SkeletonPoint on_arm = to_skeleton(k.salient_point, k.head_posture, k.arm_posture);
      const cv::Point2d truth = from_skeleton(on_arm, reached_h, reached_a);
      if (truth_out != nullptr) *truth_out = truth;
      return std::hypot(truth.x - a.predicted_point.x, truth.y - a.predicted_point.y);
    };
    cv::Point2d truth;
    out.errors.push_back(error(*anticipated, &truth));
    out.eq18_errors.push_back(error(*memory.anticipate(q_h, q_a, tb::ArmWorld::kViewSize)));
    out.linear_errors.push_back(error(*memory.anticipate_linear(q_h, q_a, tb::ArmWorld::kViewSize)));
    if (out.pairs.size() < 6) {
      cv::Mat actual = world.camera().grab()->image.clone();
      cv::Mat predicted = anticipated->image.clone();
      cv::drawMarker(predicted, anticipated->predicted_point, cv::Scalar(0, 255, 255), cv::MARKER_CROSS, 14, 2);
      cv::drawMarker(actual, truth, cv::Scalar(0, 255, 255), cv::MARKER_CROSS, 14, 2);
      cv::Mat pair;
      cv::vconcat(predicted, actual, pair);
      out.pairs.push_back(pair);
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out = ".";
  tb::SeedRange seeds{1, 5};
  std::string only;  // run only the experiments whose name starts with this (no figures)
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (arg == "--seeds" && i + 1 < argc) {
      const std::optional<tb::SeedRange> range = tb::seeds_option("02_body_definition", argv[++i]);
      if (!range) return 2;
      seeds = *range;
    } else if (arg == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (arg == "--trials" && i + 1 < argc) {
      const std::optional<tb::SeedRange> one = tb::parse_seed_range(argv[++i]);
      if (!one || one->first != one->last || one->first < 1) {
        std::fprintf(stderr, "02_body_definition: --trials wants a whole number >= 1, got '%s'\n", argv[i]);
        return 2;
      }
      seeds = {1, one->first};
    } else {
      std::fprintf(stderr, "usage: 02_body_definition [--seeds A-B | --trials N] [--only PREFIX] [--out DIR]\n");
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  using D = tb::ArmWorld::Distractor;
  using H = tb::ArmWorld::Hand;
  std::vector<Condition> conditions = {
      {"exp1a_rect", 25, Motion::rectangular, 0},
      {"exp1a_sin", 25, Motion::sinusoidal, 0},
      {"exp1a_random", 25, Motion::babbling, 0},
      {"exp1b_shoulder", 25, Motion::rectangular, 0},
      {"exp1b_elbow", 25, Motion::rectangular, 1},
      {"exp1b_wrist", 25, Motion::rectangular, 2},
      {"exp2a_no_head", 100, Motion::babbling, -1, false},
      {"exp2a_head", 100, Motion::babbling, -1, true},
      {"exp2a_interference", 100, Motion::babbling, -1, true, D::random},
      {"exp2a_interference_hard", 100, Motion::babbling, -1, true, D::hard},
      {"exp2a_mirroring", 100, Motion::babbling, -1, true, D::mirroring},
      {"exp2a_crowd", 100, Motion::babbling, -1, false, D::crowd},
      {"exp2b_glove", 100, Motion::babbling, -1, true, D::none, H::glove},
      {"exp2b_stick", 100, Motion::babbling, -1, true, D::none, H::stick},
  };
  // Exp. 3(a): at least 20 seeds, so that the rank test can speak.
  const tb::SeedRange seeds_3a{seeds.first, seeds.first + std::max(seeds.count(), 20L) - 1};
  const std::vector<int> rates = {0, 25, 50, 75, 100};
  for (const bool edge : {true, false}) {
    for (const int rate : rates) {
      if (!edge && rate > 50) continue;
      Condition c{std::string(edge ? "exp3a_attraction_" : "exp3a_mid_attraction_") + std::to_string(rate), 100,
                  Motion::babbling, -1, true};
      c.attraction = rate / 100.0;
      // Fig. 19 (d): the home posture (shoulder at +0.85, normalised) puts the arm mostly
      // beyond the edge of the view (in view 28 % of the time under global babbling), so that
      // the hand and view locations only partly overlap; body attraction brings it back (see
      // docs/body.md). Mid-view: the home of Exp. 2.
      c.arm_home_shoulder = edge ? 0.85 : 0.0;
      conditions.push_back(c);
    }
  }

  std::map<std::string, Trial> first_trial;
  std::map<std::string, std::vector<double>> fill_times;
  const auto wanted = [&](const std::string& name) { return name.rfind(only, 0) == 0; };
  for (const Condition& c : conditions) {
    if (!wanted(c.name)) continue;
    const tb::SeedRange range = c.name.rfind("exp3a_", 0) == 0 ? seeds_3a : seeds;
    std::vector<Trial> runs;
    for (long s = range.first; s <= range.last; ++s) runs.push_back(run_trial(c, static_cast<std::uint64_t>(s)));
    const Summary sum = summarise(runs);
    std::printf("result experiment=%s trials=%zu seeds=%ld-%ld capacity=%zu fill_time_mean_s=%.1f fill_time_sd_s=%.1f body_rate=%.3f",
                c.name.c_str(), runs.size(), range.first, range.last, c.capacity, sum.mean, sum.sd, sum.body_rate);
    std::printf(" fill_time_median_s=%.1f unfilled_trials=%d arm_in_view=%.3f\n", sum.median, sum.unfilled, sum.in_view);
    std::fflush(stdout);
    first_trial[c.name] = runs.front();
    for (const Trial& t : runs) fill_times[c.name].push_back(t.fill_time);
  }
  // Fig. 17 as a test: do 25 % and 50 % attraction fill faster than 0 %? (An unfilled trial
  // counts at max_duration, slower than any that filled: the rank test handles it as a tie.)
  for (const char* home : {"edge", "mid"}) {
    const std::string prefix = std::string(home) == "mid" ? "exp3a_mid_attraction_" : "exp3a_attraction_";
    const auto t0 = fill_times.find(prefix + "0"), t25 = fill_times.find(prefix + "25"), t50 = fill_times.find(prefix + "50");
    if (t0 == fill_times.end() || t25 == fill_times.end() || t50 == fill_times.end()) continue;  // not run (--only)
    std::printf("result experiment=exp3a_mann_whitney home=%s seeds=%ld-%ld p_25_vs_0=%.4f p_50_vs_0=%.4f\n", home,
                seeds_3a.first, seeds_3a.last, tb::mann_whitney_less(t25->second, t0->second),
                tb::mann_whitney_less(t50->second, t0->second));
  }

  // Exp. 3(b): a memory of 100 records per seed, 40 commands each.
  if (!only.empty() && !wanted("exp3b_anticipation")) return 0;
  AnticipationResult anticipation, all;
  for (long s = seeds.first; s <= seeds.last; ++s) {
    AnticipationResult one = exp3b(static_cast<std::uint64_t>(s), 40);
    all.errors.insert(all.errors.end(), one.errors.begin(), one.errors.end());
    all.eq18_errors.insert(all.eq18_errors.end(), one.eq18_errors.begin(), one.eq18_errors.end());
    all.linear_errors.insert(all.linear_errors.end(), one.linear_errors.begin(), one.linear_errors.end());
    if (s == seeds.first) anticipation = std::move(one);
  }
  std::printf("result experiment=exp3b_anticipation median_error_px=%.1f trials=%ld commands=%zu eq18_median_error_px=%.1f "
              "linear_median_error_px=%.1f\n",
              median(all.errors), seeds.count(), all.errors.size(), median(all.eq18_errors), median(all.linear_errors));

  if (!only.empty()) return 0;
  // Figures.
  auto growth_plot = [&](const std::string& file, const std::string& title, const std::vector<std::string>& names) {
    tb::LinePlot plot;
    plot.title = title;
    plot.x_label = "t [s]";
    plot.y_label = "records";
    for (std::size_t i = 0; i < names.size(); ++i) {
      plot.series.push_back({names[i], first_trial[names[i]].growth, tb::palette(i)});
    }
    cv::imwrite((out / file).string(), plot.render());
  };
  growth_plot("02_memory_exp1a.png", "Fig. 10: memory growth, Exp. 1(a) (seed 1)", {"exp1a_rect", "exp1a_sin", "exp1a_random"});
  growth_plot("02_memory_exp1b.png", "Fig. 11: memory growth, Exp. 1(b)", {"exp1b_shoulder", "exp1b_elbow", "exp1b_wrist"});
  growth_plot("02_memory_exp2a.png", "Fig. 15: memory growth, Exp. 2(a)",
              {"exp2a_no_head", "exp2a_head", "exp2a_interference", "exp2a_mirroring"});
  growth_plot("02_memory_exp3a.png", "Fig. 17: memory growth vs body attraction",
              {"exp3a_attraction_0", "exp3a_attraction_25", "exp3a_attraction_50", "exp3a_attraction_75", "exp3a_attraction_100"});
  cv::imwrite((out / "02_body_images_head.png").string(), tb::mosaic(first_trial["exp2a_head"].body_images, 10, {64, 64}));
  cv::imwrite((out / "02_body_images_interference.png").string(),
              tb::mosaic(first_trial["exp2a_interference"].body_images, 10, {64, 64}));
  cv::imwrite((out / "02_body_images_glove.png").string(), tb::mosaic(first_trial["exp2b_glove"].body_images, 10, {64, 64}));
  cv::imwrite((out / "02_body_images_stick.png").string(), tb::mosaic(first_trial["exp2b_stick"].body_images, 10, {64, 64}));
  cv::Mat fig18;
  if (!anticipation.pairs.empty()) cv::hconcat(anticipation.pairs, fig18);
  if (!fig18.empty()) cv::imwrite((out / "02_anticipation.png").string(), fig18);
  std::printf("wrote the figures to %s\n", out.string().c_str());
  return 0;
}
