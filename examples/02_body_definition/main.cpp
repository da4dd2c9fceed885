// 02_body_definition: the experiments of 000 §IV on the testbed arm world, five seeds each.
//
// For every condition of Table I it runs BodyExplorer (babbling or a periodic pattern → PID →
// robot; frames → BodyDefinition → memory) until the memory holds its capacity, and prints
//   result experiment=<name> trials=5 capacity=<N> fill_time_mean_s=<x> fill_time_sd_s=<x> body_rate=<x>
// A stored record is body when at least half of its blob pixels are arm, glove or stick in the
// world's ground truth. Exp. 3(b) fills a memory of 100 records, then for random commands
// compares the anticipated location X_s^p (eq. 18–20) with where that point of the arm really
// is after the movement:
//   result experiment=exp3b_anticipation median_error_px=<x>
// Pictures (Fig. 10/11/15/17 memory growth, Fig. 14/16 body images, Fig. 18 anticipation) go
// to --out.
//
//   02_body_definition [--out DIR] [--trials N]
#include <sensorimotor/body.hpp>
#include <sensorimotor/motor/joint_range.hpp>
#include <sensorimotor/testbed.hpp>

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
  double max_duration = 400.0;  // s of robot time before a trial gives up
  double arm_home_shoulder = 0.0;  // normalised shoulder of the home posture
};

struct Trial {
  bool filled = false;
  double fill_time = 0.0;
  std::size_t records = 0;
  std::size_t body_records = 0;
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
  double mean = 0.0, sd = 0.0, median = 0.0, body_rate = 0.0;
  int unfilled = 0;
};

Summary summarise(const std::vector<Trial>& trials) {
  Summary s;
  std::size_t records = 0, body = 0;
  for (const Trial& t : trials) {
    s.mean += t.fill_time;
    records += t.records;
    body += t.body_records;
    s.unfilled += t.filled ? 0 : 1;
  }
  s.mean /= static_cast<double>(trials.size());
  for (const Trial& t : trials) s.sd += (t.fill_time - s.mean) * (t.fill_time - s.mean);
  s.sd = trials.size() > 1 ? std::sqrt(s.sd / static_cast<double>(trials.size() - 1)) : 0.0;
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
  // Commands from the robot's own motor intention with full body attraction (S_l): the head
  // babbles about home, the arm about the posture remembered for that head posture.
  sm::BiasedBabbling::Params bp;
  bp.head_home = Eigen::VectorXd::Zero(tb::ArmWorld::kHeadJoints);
  bp.arm_home = Eigen::VectorXd::Zero(tb::ArmWorld::kArmJoints);
  bp.attraction_rate = 1.0;
  bp.seed = seed * 31 + 5;
  sm::BiasedBabbling babbling(bp);
  AnticipationResult out;
  for (int i = 0; i < commands; ++i) {
    const sm::BabblingTarget target = babbling.next([&](const Eigen::VectorXd& head_n, Eigen::VectorXd& arm_n) {
      Eigen::VectorXd arm;
      if (!memory.recall_arm(sm::denormalize(head_n, hl, hh), arm)) return false;
      arm_n = sm::normalize(arm, al, ah).cwiseMax(-1.0).cwiseMin(1.0);
      return true;
    });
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
  int trials = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--out") out = argv[i + 1];
    if (std::string(argv[i]) == "--trials") trials = std::max(1, std::atoi(argv[i + 1]));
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
      {"exp2a_mirroring", 100, Motion::babbling, -1, true, D::mirroring},
      {"exp2b_glove", 100, Motion::babbling, -1, true, D::none, H::glove},
      {"exp2b_stick", 100, Motion::babbling, -1, true, D::none, H::stick},
  };
  for (const int rate : {0, 25, 50, 75, 100}) {
    Condition c{"exp3a_attraction_" + std::to_string(rate), 100, Motion::babbling, -1, true};
    c.attraction = rate / 100.0;
    // Fig. 19 (d): the home posture puts the arm at the edge of the view, so that global
    // babbling often loses it; body attraction brings it back (see docs/body.md).
    c.arm_home_shoulder = 0.5;
    conditions.push_back(c);
  }

  std::map<std::string, Trial> first_trial;
  for (const Condition& c : conditions) {
    std::vector<Trial> runs;
    for (int s = 1; s <= trials; ++s) runs.push_back(run_trial(c, static_cast<std::uint64_t>(s)));
    const Summary sum = summarise(runs);
    std::printf("result experiment=%s trials=%d capacity=%zu fill_time_mean_s=%.1f fill_time_sd_s=%.1f body_rate=%.3f",
                c.name.c_str(), trials, c.capacity, sum.mean, sum.sd, sum.body_rate);
    std::printf(" fill_time_median_s=%.1f", sum.median);
    if (sum.unfilled > 0) std::printf(" unfilled_trials=%d", sum.unfilled);
    std::printf("\n");
    std::fflush(stdout);
    first_trial[c.name] = runs.front();
  }

  // Exp. 3(b): a memory of 100 records per seed, 40 commands each.
  AnticipationResult anticipation, all;
  for (int s = 1; s <= trials; ++s) {
    AnticipationResult one = exp3b(static_cast<std::uint64_t>(s), 40);
    all.errors.insert(all.errors.end(), one.errors.begin(), one.errors.end());
    all.eq18_errors.insert(all.eq18_errors.end(), one.eq18_errors.begin(), one.eq18_errors.end());
    all.linear_errors.insert(all.linear_errors.end(), one.linear_errors.begin(), one.linear_errors.end());
    if (s == 1) anticipation = std::move(one);
  }
  std::printf("result experiment=exp3b_anticipation median_error_px=%.1f trials=%d commands=%zu eq18_median_error_px=%.1f "
              "linear_median_error_px=%.1f\n",
              median(all.errors), trials, all.errors.size(), median(all.eq18_errors), median(all.linear_errors));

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
