// Fuzz target: sensorimotor::BiasedBabbling (motor/biased_babbling.hpp).
//
// Fuzzed Params (homes of any size and value, σ's, attraction rates, command intervals,
// masks of any size, seeds), then next(), next(recall) and target_at(t[, recall]) with times
// that advance, stand still, go back or are not finite, and recalls that answer nothing, a
// posture of the wrong size, a non-finite posture, any finite posture, a real
// VisuomotorMemory::recall_arm, or hold no function. Contract: construction throws exactly on
// invalid Params; a call throws exactly on a bad time or a bad recall result; every target
// has the homes' sizes, lies in [−1, 1], keeps inactive joints at home and is local only when
// a recall answered; target_at redraws exactly on the documented schedule; and a twin with
// the same seed but another attraction rate and arm mask draws the same head targets.

#include "fuzz_support.hpp"

#include <sensorimotor/memory/visuomotor_memory.hpp>
#include <sensorimotor/motor/biased_babbling.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;
using sm::BiasedBabbling;

namespace {

bool params_valid(const BiasedBabbling::Params& p) {
  const auto normalised = [](const Eigen::VectorXd& v) {
    return v.size() >= 1 && (v.array() >= -1.0).all() && (v.array() <= 1.0).all();
  };
  const auto sigma = [](double s) { return std::isfinite(s) && s >= 0.0; };
  const auto mask = [](const std::vector<bool>& m, Eigen::Index n) { return m.empty() || static_cast<Eigen::Index>(m.size()) == n; };
  return normalised(p.head_home) && normalised(p.arm_home) && sigma(p.head_sigma) && sigma(p.arm_sigma_global) &&
         sigma(p.arm_sigma_local) && p.attraction_rate >= 0.0 && p.attraction_rate <= 1.0 &&
         std::isfinite(p.command_interval_s) && p.command_interval_s > 0.0 && mask(p.head_active, p.head_home.size()) &&
         mask(p.arm_active, p.arm_home.size());
}

std::vector<bool> fuzz_mask(fz::Input& in, Eigen::Index n) {
  if (in.chance(128)) return {};
  std::vector<bool> m(static_cast<std::size_t>(in.size_like(n)));
  for (std::size_t i = 0; i < m.size(); ++i) m[i] = in.boolean();
  return m;
}

bool active(const std::vector<bool>& m, Eigen::Index i) { return m.empty() || m[static_cast<std::size_t>(i)]; }

void check_target(const sm::BabblingTarget& t, const BiasedBabbling::Params& p, bool recall_answered) {
  fz::require(t.head.size() == p.head_home.size() && t.arm.size() == p.arm_home.size(), "targets have the homes' sizes");
  fz::require(fz::all_finite(t.head) && fz::all_finite(t.arm), "targets are finite");
  fz::require((t.head.array().abs() <= 1.0).all() && (t.arm.array().abs() <= 1.0).all(), "targets lie in [-1, 1]");
  for (Eigen::Index i = 0; i < t.head.size(); ++i) {
    if (!active(p.head_active, i)) fz::require(t.head[i] == p.head_home[i], "an inactive head joint stays home");
  }
  for (Eigen::Index i = 0; i < t.arm.size(); ++i) {
    if (!active(p.arm_active, i)) fz::require(t.arm[i] == p.arm_home[i], "an inactive arm joint stays home");
  }
  fz::require(t.mode == sm::BabblingMode::global || recall_answered, "a local target only when the recall answered");
  if (p.head_sigma == 0.0) fz::require(t.head == p.head_home, "sigma_h = 0 keeps the head at home");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  BiasedBabbling::Params p;
  p.head_home = in.vector(in.integer(0, 5), -1.0, 1.0);
  p.arm_home = in.vector(in.integer(0, 6), -1.0, 1.0);
  p.head_sigma = in.number(0.0, 0.5);
  p.arm_sigma_global = in.number(0.0, 0.5);
  p.arm_sigma_local = in.number(0.0, 0.2);
  p.attraction_rate = in.number(0.0, 1.0);
  p.command_interval_s = in.number(0.0, 0.3);
  p.head_active = fuzz_mask(in, p.head_home.size());
  p.arm_active = fuzz_mask(in, p.arm_home.size());
  p.seed = in.bits(8);
  std::optional<BiasedBabbling> babbling;
  const bool constructed = fz::attempt([&] { babbling.emplace(p); }, {"BiasedBabbling::Params::validate"});
  fz::require(constructed == params_valid(p), "BiasedBabbling(params) throws exactly on invalid Params");
  if (!constructed) return 0;
  fz::require(babbling->current().head == p.head_home && babbling->current().arm == p.arm_home,
              "before the first draw the target is home");

  // The twin: same seed and head mask, another attraction rate and arm mask, never a recall.
  BiasedBabbling::Params q = p;
  q.attraction_rate = in.uniform(0.0, 1.0);
  q.arm_active = {};
  BiasedBabbling twin(q);
  bool twin_in_step = true;

  // A real memory for recall_arm, joint counts as the homes'.
  sm::VisuomotorMemory::Params mp;
  mp.capacity = 8;
  mp.head_joints = p.head_home.size();
  mp.arm_joints = p.arm_home.size();
  sm::VisuomotorMemory memory(mp);
  const int records = in.integer(0, 4);
  for (int i = 0; i < records; ++i) {
    sm::VisuomotorRecord r;
    r.body_image = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(9));
    r.body_mask = cv::Mat(2, 2, CV_8UC1, cv::Scalar::all(255));
    r.head_posture = in.finite_vector(mp.head_joints, -1.0, 1.0);
    r.arm_posture = in.finite_vector(mp.arm_joints, -1.5, 1.5);
    memory.add(r);
  }

  std::optional<double> last_time, drawn_at;
  const int calls = in.integer(1, 30);
  double t = in.number(-5.0, 5.0);
  for (int k = 0; k < calls && !in.empty(); ++k) {
    const int call = in.integer(0, 3);
    // The recall: what it answers, decided now (its argument is the drawn head target).
    const int kind = in.integer(0, 6);
    const Eigen::VectorXd answer = kind == 3 ? in.vector(in.size_like(p.arm_home.size()), -1.5, 1.5)
                                             : in.finite_vector(p.arm_home.size(), -1.5, 1.5);
    bool called = false, answered = false, recall_ok = true;
    BiasedBabbling::Recall recall;
    if (kind == 1) {
      recall = [&](const Eigen::VectorXd&, Eigen::VectorXd&) {
        called = true;
        return false;
      };
    } else if (kind == 2 || kind == 3) {
      recall = [&](const Eigen::VectorXd& head, Eigen::VectorXd& arm) {
        called = true;
        fz::require(head.size() == p.head_home.size() && fz::all_finite(head), "the recall gets the drawn head target");
        fz::require(arm.size() == p.arm_home.size(), "the recall gets a vector of the arm's size to write");
        answered = true;
        recall_ok = answer.size() == p.arm_home.size() && fz::all_finite(answer);
        arm = answer;
        return true;
      };
    } else if (kind >= 4) {
      recall = [&](const Eigen::VectorXd& head, Eigen::VectorXd& arm) {
        called = true;
        answered = memory.recall_arm(head, arm);
        return answered;
      };
    }  // kind 0: an empty std::function
    const bool with_recall = call == 1 || call == 3;
    sm::BabblingTarget out;
    bool ok = false;
    bool drew = true;
    if (call == 0) {
      ok = fz::attempt([&] { out = babbling->next(); });
    } else if (call == 1) {
      ok = fz::attempt([&] { out = babbling->next(recall); }, {"BiasedBabbling::next"});
    } else {
      switch (in.integer(0, 4)) {
        case 0: t = in.number(-10.0, 10.0); break;
        case 1: break;
        case 2: t += p.command_interval_s; break;
        default: t += in.uniform(0.0, 2.0 * std::min(p.command_interval_s, 1.0)); break;
      }
      const bool time_ok = std::isfinite(t) && (!last_time || t >= *last_time);
      drew = time_ok && (!drawn_at || t - *drawn_at >= p.command_interval_s * (1.0 - 1e-9));
      const sm::BabblingTarget before = babbling->current();
      ok = fz::attempt([&] { out = call == 3 ? babbling->target_at(t, recall) : babbling->target_at(t); },
                       {"BiasedBabbling::target_at", "BiasedBabbling::next"});
      if (!time_ok) {
        fz::require(!ok, "target_at throws on a non-finite time or one before the previous");
        continue;
      }
      last_time = t;
      if (ok && !drew) {
        fz::require(out.head == before.head && out.arm == before.arm && out.mode == before.mode,
                    "target_at keeps the target until command_interval_s has elapsed");
        continue;
      }
      if (ok) drawn_at = t;
    }
    if (!with_recall) called = false, answered = false, recall_ok = true;
    fz::require(ok == recall_ok, "a draw throws exactly when the recall's posture has a wrong size or a non-finite element");
    if (!ok) {
      twin_in_step = false;  // the failed draw consumed a different number of variates
      continue;
    }
    fz::require(!called || kind != 0, "an empty recall is never called");
    if (p.attraction_rate == 0.0) fz::require(!called, "attraction_rate 0 never recalls");
    check_target(out, p, answered);
    fz::require(out.head == babbling->current().head && out.arm == babbling->current().arm, "the draw is current()");
    if (twin_in_step && drew) {
      const sm::BabblingTarget other = twin.next();
      fz::require(other.head == out.head, "the same seed draws the same head targets whatever the rate and arm mask");
    }
  }
  return 0;
}
