// Fuzz target: sensorimotor::PeriodicPattern and BabblingPattern ::targets
// (body/motor_pattern.hpp).
//
// Fuzzed Params (shapes, periods and amplitudes of any value, homes and masks of any size,
// joint limits crossed or not finite, babbling settings), then targets(t, memory) at times
// that advance, repeat, go back, are huge or not finite, with a memory whose records sit
// inside or far outside the joint limits. Contract: construction throws exactly on invalid
// Params; targets throws InvalidArgument only (a non-finite t always throws); a target has
// the homes' sizes, is finite, lies in [−1, 1], keeps the head at home when it must and the
// inactive arm joints at home, and is local only when the memory holds records.

#include "fuzz_support.hpp"

#include <sensorimotor/body/motor_pattern.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;

namespace {

bool normalised(const Eigen::VectorXd& v) { return v.size() >= 1 && (v.array() >= -1.0).all() && (v.array() <= 1.0).all(); }

void check(const sm::PostureTargets& t, const Eigen::VectorXd& head_home, const Eigen::VectorXd& arm_home) {
  fz::require(t.head.size() == head_home.size() && t.arm.size() == arm_home.size(), "targets have the homes' sizes");
  fz::require(fz::all_finite(t.head) && fz::all_finite(t.arm), "targets are finite");
  fz::require((t.head.array().abs() <= 1.0).all() && (t.arm.array().abs() <= 1.0).all(), "targets lie in [-1, 1]");
}

double next_time(fz::Input& in, double t) {
  switch (in.integer(0, 5)) {
    case 0: return in.number(-100.0, 100.0);
    case 1: return t;
    case 2: return t - in.uniform(0.0, 1.0);
    default: return t + in.pick<double>({0.1, 0.5, 2.0, 10.0, 1e-3});
  }
}

void fuzz_periodic(fz::Input& in) {
  sm::PeriodicPattern::Params p;
  p.shape = in.boolean() ? sm::PeriodicPattern::Shape::sinusoidal : sm::PeriodicPattern::Shape::rectangular;
  p.period = in.number(0.0, 8.0);
  p.amplitude = in.number(0.0, 1.0);
  p.head_home = in.vector(in.integer(0, 4), -1.0, 1.0);
  p.arm_home = in.vector(in.integer(0, 5), -1.0, 1.0);
  if (in.boolean()) {
    p.arm_active.resize(static_cast<std::size_t>(in.size_like(p.arm_home.size())));
    for (std::size_t i = 0; i < p.arm_active.size(); ++i) p.arm_active[i] = in.boolean();
  }
  const bool valid = std::isfinite(p.period) && p.period > 0.0 && std::isfinite(p.amplitude) && p.amplitude > 0.0 &&
                     normalised(p.head_home) && normalised(p.arm_home) &&
                     (p.arm_active.empty() || static_cast<Eigen::Index>(p.arm_active.size()) == p.arm_home.size());
  std::optional<sm::PeriodicPattern> pattern;
  const bool ok = fz::attempt([&] { pattern.emplace(p); }, {"PeriodicPattern::Params::validate"});
  fz::require(ok == valid, "PeriodicPattern throws exactly on invalid Params");
  if (!ok) return;
  sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{2, 1, 1});
  double t = in.number(-10.0, 10.0);
  const int calls = in.integer(1, 12);
  for (int k = 0; k < calls && !in.empty(); ++k) {
    t = next_time(in, t);
    sm::PostureTargets out;
    const bool answered = fz::attempt([&] { out = pattern->targets(t, memory); }, {"PeriodicPattern::targets"});
    fz::require(answered == std::isfinite(t), "PeriodicPattern::targets throws exactly on a non-finite t");
    if (!answered) continue;
    check(out, p.head_home, p.arm_home);
    fz::require(out.head == p.head_home, "the head holds its home");
    for (Eigen::Index j = 0; j < out.arm.size(); ++j) {
      if (!p.arm_active.empty() && !p.arm_active[static_cast<std::size_t>(j)]) {
        fz::require(out.arm[j] == p.arm_home[j], "an inactive arm joint stays home");
      } else {
        // (home + A wave rounds: up to half an ulp of home more than A.)
        fz::require(std::abs(out.arm[j] - p.arm_home[j]) <= p.amplitude * (1 + 1e-12) + 1e-16,
                    "an active joint moves by at most A");
      }
    }
  }
}

void fuzz_babbling(fz::Input& in) {
  sm::BabblingPattern::Params p;
  sm::BiasedBabbling::Params& b = p.babbling;
  b.head_home = in.vector(in.integer(0, 3), -1.0, 1.0);
  b.arm_home = in.vector(in.integer(0, 4), -1.0, 1.0);
  b.head_sigma = in.number(0.0, 0.5);
  b.arm_sigma_global = in.number(0.0, 0.5);
  b.arm_sigma_local = in.number(0.0, 0.2);
  b.attraction_rate = in.number(0.0, 1.0);
  b.seed = in.bits(4);
  p.arm_period = in.number(0.0, 8.0);
  p.head_period = in.number(0.0, 40.0);
  p.move_head = in.boolean();
  const Eigen::Index nh = std::max<Eigen::Index>(b.head_home.size(), 0), na = std::max<Eigen::Index>(b.arm_home.size(), 0);
  p.head_lower = in.vector(in.size_like(nh), -3.0, 0.0);
  p.head_upper = in.vector(in.size_like(nh), 0.0, 3.0);
  p.arm_lower = in.vector(in.size_like(na), -3.0, 0.0);
  p.arm_upper = in.vector(in.size_like(na), 0.0, 3.0);
  bool limits = p.head_lower.size() == nh && p.head_upper.size() == nh && p.arm_lower.size() == na && p.arm_upper.size() == na &&
                fz::all_finite(p.head_lower) && fz::all_finite(p.head_upper) && fz::all_finite(p.arm_lower) &&
                fz::all_finite(p.arm_upper);
  for (Eigen::Index i = 0; limits && i < nh; ++i) limits = p.head_lower[i] < p.head_upper[i];
  for (Eigen::Index i = 0; limits && i < na; ++i) limits = p.arm_lower[i] < p.arm_upper[i];
  const bool babbling_ok = fz::attempt([&] { b.validate(); });
  const bool valid = babbling_ok && std::isfinite(p.arm_period) && p.arm_period > 0.0 && std::isfinite(p.head_period) &&
                     p.head_period > 0.0 && limits;
  std::optional<sm::BabblingPattern> pattern;
  const bool ok = fz::attempt([&] { pattern.emplace(p); }, {"BabblingPattern::Params::validate", "BiasedBabbling::Params::validate"});
  fz::require(ok == valid, "BabblingPattern throws exactly on invalid Params");
  if (!ok) return;

  // A memory in the robot's units (rad), records inside or far outside the limits.
  sm::VisuomotorMemory memory(sm::VisuomotorMemory::Params{4, nh, na});
  const int records = in.integer(0, 3);
  const double spread = in.pick<double>({1.0, 3.0, 1e6, 1e300});
  for (int i = 0; i < records; ++i) {
    sm::VisuomotorRecord r;
    r.body_image = cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(1));
    r.body_mask = cv::Mat(1, 1, CV_8UC1, cv::Scalar::all(255));
    r.head_posture = spread * in.finite_vector(nh, -1.0, 1.0);
    r.arm_posture = spread * in.finite_vector(na, -1.0, 1.0);
    memory.add(r);
  }
  double t = in.number(-10.0, 10.0);
  const int calls = in.integer(1, 12);
  for (int k = 0; k < calls && !in.empty(); ++k) {
    t = next_time(in, t);
    sm::PostureTargets out;
    const bool answered = fz::attempt([&] { out = pattern->targets(t, memory); });
    if (!std::isfinite(t)) fz::require(!answered, "BabblingPattern::targets throws on a non-finite t");
    if (!answered) continue;
    check(out, b.head_home, b.arm_home);
    if (!p.move_head) fz::require(out.head == b.head_home, "the head stays home when move_head is false");
    fz::require(out.mode == sm::BabblingMode::global || !memory.empty(), "a local arm target only from a non-empty memory");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  if (in.boolean()) {
    fuzz_periodic(in);
  } else {
    fuzz_babbling(in);
  }
  return 0;
}
