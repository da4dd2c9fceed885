#pragma once
/// \file
/// Sliding-window Pearson correlation of two scalar signals (000 eq. 12-14).

#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace sensorimotor {

/// Pearson correlation of two scalar signals over their N most recent samples.
///
/// C(t) = Σ a'(τ) b'(τ) / sqrt(Σ a'(τ)² · Σ b'(τ)²)              000 eq. (12)
/// a'(τ) = a(τ) − (1/N) Σ a,  b'(τ) = b(τ) − (1/N) Σ b             000 eq. (13), (14)
/// with τ = t − kΔt_c, k = 0 … N_c − 1 (000 §IV-A, Table II): the window is the last N pushes,
/// one push per sampling interval Δt_c, so T_c = N_c Δt_c. In the paper a = V_s (salient point
/// speed, px/s) and b = V_a (arm speed, eq. 8); C is unit-free and lies in [−1, 1].
///
/// Numerics. The two windows live in a ring. Five sums of deviations from a shift (k_a, k_b)
/// — Σ(a−k_a), Σ(a−k_a)², Σ(b−k_b), Σ(b−k_b)², Σ(a−k_a)(b−k_b) — are updated in O(1) per push
/// and recomputed exactly from the ring, with the shift set to the window mean (or to the
/// common value of a constant window), every N pushes and whenever the largest Σ(a−k)² seen
/// since the last recomputation exceeds κ = 1000 times the current N·var (the shift has become
/// far from the data relative to its spread). Push is therefore amortised O(1), value() is
/// O(1), and the relative rounding error stays below ≈ 12 N κ ε (≈ 1e-11 for N = 10)
/// whatever the offset of the signals (1e6 + noise) and however many samples were pushed.
/// A constant window is detected exactly: its deviations are exact zeros.
class SlidingPearson {
 public:
  /// Parameters; the defaults are 000 Table II.
  struct Params {
    std::size_t window = 10;    ///< N_c, samples in the window, in [2, max_window].
    double min_variance = 0.0;  ///< value() is empty when a window's variance (1/N)Σ x'² is <= this.

    /// Largest window (two rings of 8 MB).
    static constexpr std::size_t max_window = 1000000;

    /// \throws InvalidArgument when window is outside [2, max_window] or min_variance is
    /// negative or not finite.
    void validate() const {
      if (window < 2) check::fail("SlidingPearson::Params::validate", "window", "must be >= 2", std::to_string(window));
      if (window > max_window) {
        check::fail("SlidingPearson::Params::validate", "window", "must be <= " + std::to_string(max_window),
                    std::to_string(window));
      }
      check::non_negative(min_variance, "SlidingPearson::Params::validate", "min_variance");
    }
  };

  /// The paper's window, N_c = 10.
  SlidingPearson() : SlidingPearson(Params{}) {}

  /// \throws InvalidArgument when `params` is invalid.
  explicit SlidingPearson(const Params& params)
      : params_((params.validate(), params)), a_(params.window, 0.0), b_(params.window, 0.0) {}

  /// Largest |sample|: squared deviations of larger ones overflow the sums (Inf, then NaN).
  static constexpr double max_sample = 1e150;

  /// Appends one sample of each signal, forgetting the oldest when the window is full.
  /// \throws InvalidArgument when `a` or `b` is not finite or exceeds max_sample in magnitude.
  void push(double a, double b) {
    check::finite(a, "SlidingPearson::push", "a");
    check::finite(b, "SlidingPearson::push", "b");
    check::in_range(a, -max_sample, max_sample, "SlidingPearson::push", "a");
    check::in_range(b, -max_sample, max_sample, "SlidingPearson::push", "b");
    const std::size_t n = a_.size();
    if (count_ == n) {
      accumulate(a_[next_], b_[next_], -1.0);
    } else {
      ++count_;
    }
    a_[next_] = a;
    b_[next_] = b;
    next_ = next_ + 1 == n ? 0 : next_ + 1;
    accumulate(a, b, 1.0);
    if (++since_refresh_ >= n || ill_conditioned()) refresh();
  }

  /// C(t) of eq. (12); empty until the window is full and when either window's variance is
  /// <= Params::min_variance (a still arm, a still blob). Never NaN; always in [−1, 1].
  [[nodiscard]] std::optional<double> value() const {
    if (count_ < a_.size()) return std::nullopt;
    const double n = static_cast<double>(count_);
    const double var_a = saa_ - sa_ * sa_ / n;  // N·var(a), eq. (13)
    const double var_b = sbb_ - sb_ * sb_ / n;  // N·var(b), eq. (14)
    const double floor = n * params_.min_variance;
    if (!(var_a > floor) || !(var_b > floor)) return std::nullopt;
    const double cov = sab_ - sa_ * sb_ / n;
    const double c = cov / (std::sqrt(var_a) * std::sqrt(var_b));  // eq. (12)
    if (!std::isfinite(c)) return std::nullopt;
    return std::clamp(c, -1.0, 1.0);
  }

  /// Forgets every sample.
  void reset() {
    count_ = 0;
    next_ = 0;
    refresh();
  }

  /// True once N samples have been pushed since construction or reset().
  [[nodiscard]] bool full() const { return count_ == a_.size(); }
  /// Samples in the window, 0 … N.
  [[nodiscard]] std::size_t size() const { return count_; }
  /// N.
  [[nodiscard]] std::size_t window() const { return a_.size(); }
  [[nodiscard]] const Params& params() const { return params_; }

 private:
  static constexpr double kappa = 1000.0;

  void accumulate(double a, double b, double sign) {
    const double da = a - ka_;
    const double db = b - kb_;
    sa_ += sign * da;
    saa_ += sign * (da * da);
    sb_ += sign * db;
    sbb_ += sign * (db * db);
    sab_ += sign * (da * db);
    peak_a_ = std::max(peak_a_, saa_);
    peak_b_ = std::max(peak_b_, sbb_);
  }

  [[nodiscard]] bool ill_conditioned() const {
    const double n = static_cast<double>(count_);
    const double var_a = saa_ - sa_ * sa_ / n;
    const double var_b = sbb_ - sb_ * sb_ / n;
    return peak_a_ > kappa * var_a || peak_b_ > kappa * var_b;
  }

  // Exact recomputation from the ring: the valid samples are slots [0, count_).
  void refresh() {
    ka_ = shift(a_);
    kb_ = shift(b_);
    sa_ = saa_ = sb_ = sbb_ = sab_ = 0.0;
    for (std::size_t i = 0; i < count_; ++i) {
      const double da = a_[i] - ka_;
      const double db = b_[i] - kb_;
      sa_ += da;
      saa_ += da * da;
      sb_ += db;
      sbb_ += db * db;
      sab_ += da * db;
    }
    peak_a_ = saa_;
    peak_b_ = sbb_;
    since_refresh_ = 0;
  }

  [[nodiscard]] double shift(const std::vector<double>& x) const {
    if (count_ == 0) return 0.0;
    double sum = 0.0;
    bool constant = true;
    for (std::size_t i = 0; i < count_; ++i) {
      sum += x[i];
      constant = constant && x[i] == x[0];
    }
    return constant ? x[0] : sum / static_cast<double>(count_);
  }

  Params params_;
  std::vector<double> a_, b_;  // rings of N samples
  std::size_t count_ = 0, next_ = 0, since_refresh_ = 0;
  double ka_ = 0.0, kb_ = 0.0;                                  // shifts
  double sa_ = 0.0, saa_ = 0.0, sb_ = 0.0, sbb_ = 0.0, sab_ = 0.0;  // sums of deviations
  double peak_a_ = 0.0, peak_b_ = 0.0;  // largest Σ(a−k_a)², Σ(b−k_b)² since the last refresh
};

}  // namespace sensorimotor
