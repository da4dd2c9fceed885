#pragma once
/// \file
/// Motor intentions for body exploration: periodic patterns (000 Exp. 1) and biased babbling
/// with body attraction (000 eq. 11, 15–17, Exp. 2–3).

#include <sensorimotor/memory/visuomotor_memory.hpp>
#include <sensorimotor/motor/biased_babbling.hpp>

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace sensorimotor {

/// Position targets for the head and the arm, normalised joint positions in [−1, 1]
/// (−1 = lower limit, +1 = upper limit, 000 §IV-A).
struct PostureTargets {
  Eigen::VectorXd head;
  Eigen::VectorXd arm;
  BabblingMode mode = BabblingMode::global;  ///< how the arm target was drawn (babbling only)
};

/// The motor intention module of 000 Fig. 3: position targets as a function of time and of the
/// visuomotor memory. Called every command interval Δt_mc; an implementation keeps its targets
/// in its own storage, so that a call allocates nothing.
class MotorPattern {
 public:
  virtual ~MotorPattern() = default;
  /// Targets at time t, s (non-decreasing between calls). `memory` holds postures in the
  /// joint units of the robot (rad); `head_limits`/`arm_limits` convert between them and the
  /// normalised targets. The result is valid until the next call (copies are deep).
  virtual const PostureTargets& targets(double t, const VisuomotorMemory& memory) = 0;
};

/// Rectangular or sinusoidal motion of chosen joints about home (000 Exp. 1(a)–(b), Fig. 8–9):
/// target_j(t) = home_j + A sgn(sin(2π t / T)) (rectangular) or home_j + A sin(2π t / T)
/// (sinusoidal) on the active joints, home_j elsewhere; clamped to [−1, 1].
class PeriodicPattern final : public MotorPattern {
 public:
  enum class Shape { rectangular, sinusoidal };
  struct Params {
    Shape shape = Shape::rectangular;
    double period = 4.0;            ///< T_a, s (000 Table II)
    double amplitude = 0.5;         ///< A, normalised units (> 0)
    Eigen::VectorXd head_home;      ///< normalised head posture held throughout
    Eigen::VectorXd arm_home;       ///< normalised arm posture about which the active joints move
    std::vector<bool> arm_active;   ///< per arm joint; empty = all
    void validate() const;
  };
  explicit PeriodicPattern(const Params& params);
  const PostureTargets& targets(double t, const VisuomotorMemory& memory) override;

 private:
  Params params_;
  PostureTargets current_;
};

/// Biased motor babbling (000 eq. 11, §IV-C): a new arm target every T_a / 2 and a new head
/// target every T_h / 2 (each pattern segment of Table II holds one Gaussian target, as the
/// "rectangular-shaped" random profiles of Fig. 9 and 13). At each arm draw, with probability
/// equal to the body-attraction rate, the arm mean is the arm posture the memory recalls for
/// the current head target (eq. 15–17, mode S_l, σ = 0.1), otherwise home (S_g, σ = 0.3).
class BabblingPattern final : public MotorPattern {
 public:
  struct Params {
    BiasedBabbling::Params babbling;  ///< homes, σ's, attraction rate, masks, seed
    double arm_period = 4.0;          ///< T_a, s (000 Table II)
    double head_period = 20.0;        ///< T_h, s (000 Table II)
    bool move_head = true;            ///< false: the head stays at home (Exp. 1, Exp. 2(a) without head)
    Eigen::VectorXd head_lower, head_upper;  ///< joint limits, rad, for the memory's postures
    Eigen::VectorXd arm_lower, arm_upper;
    void validate() const;
  };
  explicit BabblingPattern(const Params& params);
  BabblingPattern(const BabblingPattern& other);
  BabblingPattern& operator=(const BabblingPattern& other);
  ~BabblingPattern() override = default;
  const PostureTargets& targets(double t, const VisuomotorMemory& memory) override;

 private:
  // Body attraction's recall for the arm babbling: the arm posture remembered with the head
  // posture nearest the current head target, normalised (eq. 15–17).
  bool recall(Eigen::VectorXd& arm_mean);

  Params params_;
  BiasedBabbling arm_babbling_;
  BiasedBabbling head_babbling_;
  std::optional<double> arm_drawn_, head_drawn_;
  PostureTargets current_;
  const VisuomotorMemory* memory_ = nullptr;  // the memory of the call in progress
  Eigen::VectorXd head_q_, arm_q_;            // the recall's postures in joint units
  BiasedBabbling::Recall recall_;             // calls recall() on this object
};

}  // namespace sensorimotor
