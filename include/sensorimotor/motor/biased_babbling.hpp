#pragma once
/// \file
/// Biased motor babbling: Gaussian position targets with global and local modes (000 eq. 11, §IV-C).

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace sensorimotor {

/// Which parameter set of 000 §IV-C produced a target.
enum class BabblingMode {
  global,  ///< S_g: head ~ N(q_h^h, 0.3), arm ~ N(q_a^h, 0.3) — search the whole range.
  local,   ///< S_l: head ~ N(q_h^h, 0.3), arm ~ N(q_a^{m_k}, 0.1) — around a remembered arm posture.
};

/// One draw of the motor intention module: position targets for head and arm.
struct BabblingTarget {
  Eigen::VectorXd head;  ///< q_h^c, normalised joint positions in [−1, 1].
  Eigen::VectorXd arm;   ///< q_a^c, normalised joint positions in [−1, 1].
  BabblingMode mode = BabblingMode::global;
};

namespace detail {

/// Portable normal variates: std::mt19937_64's output sequence is fixed by the standard
/// (std::normal_distribution's is not), turned into N(0, 1) by Box–Muller.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 6.283185307179586476925 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace detail

/// Biased motor babbling: random position targets, redrawn every command interval.
///
/// Each draw samples q_p^c ~ N(q_p^i, σ_p^i) per joint (000 eq. 11), clamped to the normalised
/// joint range [−1, 1] (§IV-A). The mean and deviation come from one of two sets (§IV-C):
/// S_g = {(q_h^h, 0.3), (q_a^h, 0.3)} around the home posture, or S_l = {(q_h^h, 0.3),
/// (q_a^{m_k}, 0.1)} around the arm posture the visuomotor memory recalls for the drawn head
/// target (body attraction, eq. 15-17). S_l is chosen with probability attraction_rate, and
/// S_g whenever there is no recall or it returns nothing. Joints whose activity flag is false
/// stay at home. A draw allocates nothing (the recall writes into the generator's own
/// vector). Every draw consumes the same random numbers — one uniform for the mode, then
/// one normal per head joint and per arm joint — so two generators with the same seed give
/// the same head targets whatever their attraction rate or masks.
class BiasedBabbling {
 public:
  /// The recall of body attraction: writes the arm posture remembered for `head_target`
  /// (normalised, arm_home's size) into `arm_mean` and returns true, or returns false when
  /// nothing is remembered. `arm_mean` arrives with arm_home's size, so writing it allocates
  /// nothing.
  using Recall = std::function<bool(const Eigen::VectorXd& head_target, Eigen::VectorXd& arm_mean)>;

  /// Parameters; σ's, command interval and modes are 000's (§IV-A–C, Table II). Home postures
  /// are the robot's; the attraction rate default is the lowest rate 000 found to speed up
  /// body definition (Exp. 3(a): 25 %).
  struct Params {
    Eigen::VectorXd head_home;        ///< q_h^h, normalised, in [−1, 1].
    Eigen::VectorXd arm_home;         ///< q_a^h, normalised, in [−1, 1].
    double head_sigma = 0.3;          ///< σ_h in S_g and S_l.
    double arm_sigma_global = 0.3;    ///< σ_a in S_g.
    double arm_sigma_local = 0.1;     ///< σ_a in S_l.
    double attraction_rate = 0.25;    ///< Probability of S_l per draw, [0, 1].
    double command_interval_s = 0.1;  ///< Δt_mc: a new target every 100 ms (Table II), s.
    std::vector<bool> head_active;    ///< Per head joint: babbles (true) or stays home; empty = all babble.
    std::vector<bool> arm_active;     ///< Per arm joint, likewise.
    std::uint64_t seed = 1;           ///< The only source of randomness.

    /// \throws InvalidArgument when a home posture is empty, not finite or outside [−1, 1], a σ
    /// is negative or not finite, attraction_rate is outside [0, 1], command_interval_s is not
    /// > 0, or an activity mask is neither empty nor of its posture's size.
    void validate() const {
      constexpr const char* f = "BiasedBabbling::Params::validate";
      check::at_least(head_home.size(), 1, f, "head_home size");
      check::at_least(arm_home.size(), 1, f, "arm_home size");
      for (Eigen::Index i = 0; i < head_home.size(); ++i) {
        check::in_range(head_home[i], -1.0, 1.0, f, "head_home[" + std::to_string(i) + "]");
      }
      for (Eigen::Index i = 0; i < arm_home.size(); ++i) {
        check::in_range(arm_home[i], -1.0, 1.0, f, "arm_home[" + std::to_string(i) + "]");
      }
      check::non_negative(head_sigma, f, "head_sigma");
      check::non_negative(arm_sigma_global, f, "arm_sigma_global");
      check::non_negative(arm_sigma_local, f, "arm_sigma_local");
      check::in_range(attraction_rate, 0.0, 1.0, f, "attraction_rate");
      check::positive(command_interval_s, f, "command_interval_s");
      check_mask(head_active, head_home.size(), "head_active");
      check_mask(arm_active, arm_home.size(), "arm_active");
    }

   private:
    static void check_mask(const std::vector<bool>& mask, Eigen::Index n, const char* name) {
      if (!mask.empty() && static_cast<Eigen::Index>(mask.size()) != n) {
        check::fail("BiasedBabbling::Params::validate", name, "must be empty or have " + std::to_string(n) + " elements",
                    std::to_string(mask.size()) + " elements");
      }
    }
  };

  /// \throws InvalidArgument when `params` is invalid.
  explicit BiasedBabbling(const Params& params) : params_((params.validate(), params)), random_(params.seed) {
    current_.head = params_.head_home;
    current_.arm = params_.arm_home;
    head_ = params_.head_home;
    recalled_ = params_.arm_home;
  }

  /// A new target from S_g (no memory to recall from); valid until the next draw (copies are
  /// deep).
  const BabblingTarget& next() {
    draw(nullptr);
    return current_;
  }

  /// A new target: S_l with probability attraction_rate, its arm mean what `recall(head
  /// target)` writes; S_g otherwise or when the recall returns false (or holds no function).
  /// \throws InvalidArgument when the recall writes a posture of the wrong size or with a
  /// non-finite element.
  const BabblingTarget& next(const Recall& recall) {
    draw(recall ? &recall : nullptr);
    return current_;
  }

  /// The target to track at `time_s`: drawn anew (as next()) on the first call and whenever
  /// command_interval_s has elapsed since the last draw, else the current one.
  /// \throws InvalidArgument when time_s is not finite or earlier than the previous call's.
  const BabblingTarget& target_at(double time_s) { return target_at(time_s, Recall{}); }

  /// The same, drawing as next(recall).
  const BabblingTarget& target_at(double time_s, const Recall& recall) {
    constexpr const char* f = "BiasedBabbling::target_at";
    check::finite(time_s, f, "time_s");
    if (last_time_ && time_s < *last_time_) {
      check::fail(f, "time_s", "must be >= the previous time " + check::to_text(*last_time_), check::to_text(time_s));
    }
    last_time_ = time_s;
    // A small tolerance so that a clock ticking exactly every Δt_mc redraws on every tick.
    if (!drawn_at_ || time_s - *drawn_at_ >= params_.command_interval_s * (1.0 - 1e-9)) {
      draw(recall ? &recall : nullptr);
      drawn_at_ = time_s;
    }
    return current_;
  }

  /// The last target drawn (home, global, before the first draw).
  [[nodiscard]] const BabblingTarget& current() const { return current_; }
  [[nodiscard]] const Params& params() const { return params_; }

 private:
  static bool active(const std::vector<bool>& mask, Eigen::Index i) {
    return mask.empty() || mask[static_cast<std::size_t>(i)];
  }

  void draw(const Recall* recall) {
    const bool attract = random_.uniform() < params_.attraction_rate;
    for (Eigen::Index i = 0; i < head_.size(); ++i) {
      const double z = random_.normal();
      head_[i] = active(params_.head_active, i)
                     ? std::clamp(params_.head_home[i] + params_.head_sigma * z, -1.0, 1.0)  // eq. (11)
                     : params_.head_home[i];
    }
    bool recalled = false;
    if (attract && recall != nullptr) {
      recalled_.resize(params_.arm_home.size());  // a bad recall may have resized it; a no-op otherwise
      recalled = (*recall)(head_, recalled_);  // eq. (15)-(17) through the caller's memory
      if (recalled) {
        check::vector_size(recalled_, params_.arm_home.size(), "BiasedBabbling::next", "recall result");
        check::finite(recalled_, "BiasedBabbling::next", "recall result");
      }
    }
    current_.head.swap(head_);
    current_.mode = recalled ? BabblingMode::local : BabblingMode::global;
    const double sigma = recalled ? params_.arm_sigma_local : params_.arm_sigma_global;
    for (Eigen::Index i = 0; i < current_.arm.size(); ++i) {
      const double z = random_.normal();
      const double mean = recalled ? recalled_[i] : params_.arm_home[i];
      current_.arm[i] = active(params_.arm_active, i) ? std::clamp(mean + sigma * z, -1.0, 1.0)  // eq. (11)
                                                      : params_.arm_home[i];
    }
  }

  Params params_;
  detail::NormalSource random_;
  BabblingTarget current_;
  Eigen::VectorXd head_;      // the head target being drawn (current_ is left intact if the recall is bad)
  Eigen::VectorXd recalled_;  // what the recall wrote
  std::optional<double> last_time_, drawn_at_;
};

}  // namespace sensorimotor
