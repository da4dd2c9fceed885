#pragma once
/// \file
/// The "valley" rule of 003 §4: a node is reached when the SSD to it shows a clear-cut minimum
/// followed by a persistent increase.

#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sensorimotor::topomap {

/// Detects a valley in a stream of SSD values d_1, d_2, …: with m = min_{i<=t} d_i reached at
/// t_m, and D = max_{i<=t_m} d_i the highest value before it, the valley is passed at t when
///   D − m >= depth                           (a clear-cut minimum: the SSD came down into it)
///   m <= max_minimum                         (and it came down near the place)
///   d_i > m + rise for the last `persistence` samples, all after t_m   (a persistent increase).
/// The robot has then passed the place; it was closest at t_m. depth and rise are in the SSD's
/// units (e.g. ssd(), 0 to 1); they must exceed the SSD noise for the rule not to fire early.
/// A minimum shallower than depth (a place close to where the robot set out, or passed to the
/// side) is also passed once the last `persistence` samples exceed m + shallow_rise (with
/// m <= max_minimum): the increase then says the robot is past it.
class ValleyDetector {
 public:
  struct Params {
    double depth = 0.004;   ///< descent into the minimum, >= 0
    double rise = 0.002;    ///< margin above the minimum that counts as an increase, >= 0
    int persistence = 3;    ///< consecutive samples above m + rise, in [1, 1000]
    /// The deepest minimum that counts, >= 0 (infinity: any). Far from every place the SSD
    /// saturates and wanders by more than `rise`; this keeps those wanderings from passing
    /// for a valley.
    double max_minimum = std::numeric_limits<double>::infinity();
    /// The increase above a minimum shallower than depth that passes it, >= rise (infinity: a
    /// valley must be depth deep).
    double shallow_rise = std::numeric_limits<double>::infinity();
    void validate() const {
      constexpr const char* fn = "ValleyDetector::Params::validate";
      check::non_negative(depth, fn, "depth");
      check::non_negative(rise, fn, "rise");
      if (!(shallow_rise >= rise)) check::fail(fn, "shallow_rise", "must be >= rise (or infinity)", check::to_text(shallow_rise));
      if (!(max_minimum >= 0.0)) check::fail(fn, "max_minimum", "must be >= 0 (or infinity)", check::to_text(max_minimum));
      if (persistence < 1 || persistence > 1000) check::fail(fn, "persistence", "must be in [1, 1000]", std::to_string(persistence));
    }
  };

  ValleyDetector() : ValleyDetector(Params()) {}
  explicit ValleyDetector(const Params& params) : p_(params) { p_.validate(); }

  [[nodiscard]] const Params& params() const { return p_; }

  /// Feeds one value; true once the valley is passed (and on every later call until reset()).
  /// \throws InvalidArgument when value is not finite.
  bool push(double value) {
    check::finite(value, "ValleyDetector::push", "value");
    ++t_;
    if (value < min_) {
      min_ = value;
      t_min_ = t_;
      max_before_min_ = std::max(max_, value);
      above_ = 0;
      above_shallow_ = 0;
    } else if (value > min_ + p_.rise) {
      ++above_;
      above_shallow_ = value > min_ + p_.shallow_rise ? above_shallow_ + 1 : 0;
    } else {
      above_ = 0;
      above_shallow_ = 0;
    }
    max_ = std::max(max_, value);
    if (!passed_ && min_ <= p_.max_minimum &&
        ((max_before_min_ - min_ >= p_.depth && above_ >= p_.persistence) || above_shallow_ >= p_.persistence)) {
      passed_ = true;
    }
    return passed_;
  }

  /// A value known from before the first sample (e.g. the SSD at the place the robot set out
  /// from): it counts toward D, the highest value before the minimum, but is no minimum itself,
  /// so a robot that sets out already in the valley still sees it. Call before push().
  /// \throws InvalidArgument when value is not finite.
  void prime(double value) {
    check::finite(value, "ValleyDetector::prime", "value");
    max_ = std::max(max_, value);
  }

  [[nodiscard]] bool passed() const { return passed_; }
  /// The smallest value so far and its sample number (1-based; 0 before any).
  [[nodiscard]] double minimum() const { return min_; }
  [[nodiscard]] long long minimum_at() const { return t_min_; }

  void reset() { *this = ValleyDetector(p_); }

 private:
  Params p_;
  long long t_ = 0, t_min_ = 0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
  double max_before_min_ = -std::numeric_limits<double>::infinity();
  int above_ = 0, above_shallow_ = 0;
  bool passed_ = false;
};

}  // namespace sensorimotor::topomap
