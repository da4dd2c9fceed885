// Fuzz target: sensorimotor::SlidingPearson (correlation/sliding_pearson.hpp).
//
// Fuzzed Params (window sizes up to absurd ones, any min_variance), then a sequence of
// pushes of signals with offsets up to 1e6, tiny or huge spreads, constant stretches,
// non-finite samples, and resets. Contract: construction throws exactly on invalid Params;
// push throws exactly on a non-finite sample or one beyond
// max_sample (1e150) and then changes nothing; value() is empty until
// the window is full, never NaN, always in [−1, 1], empty on a constant window, and equal to a
// naive two-pass Pearson correlation of the last N samples (long double) wherever that one is
// well defined in double precision (variances clear of the floor, of the samples' rounding and
// of underflow).

#include "fuzz_support.hpp"

#include <sensorimotor/correlation/sliding_pearson.hpp>

#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace fz = sensorimotor::fuzz;
using sensorimotor::SlidingPearson;

namespace {

struct Reference {
  long double var_a = 0, var_b = 0, cov = 0, magnitude_a = 0, magnitude_b = 0;
};

Reference naive(const std::deque<double>& a, const std::deque<double>& b) {
  Reference r;
  long double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size();
  mb /= b.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const long double da = a[i] - ma, db = b[i] - mb;
    r.var_a += da * da;
    r.var_b += db * db;
    r.cov += da * db;
    r.magnitude_a = std::max(r.magnitude_a, std::abs(static_cast<long double>(a[i])));
    r.magnitude_b = std::max(r.magnitude_b, std::abs(static_cast<long double>(b[i])));
  }
  return r;  // N·var, N·cov
}

bool params_ok_for(const SlidingPearson::Params& p) {
  return p.window >= 2 && p.window <= SlidingPearson::Params::max_window && std::isfinite(p.min_variance) &&
         p.min_variance >= 0.0;
}

double sample(fz::Input& in, int style, double offset, double spread) {
  switch (style) {
    case 0: return in.number(-10.0, 10.0);
    case 1: return offset + spread * in.uniform(-1.0, 1.0);
    case 2: return offset;  // constant
    default: return offset + spread * static_cast<double>(in.byte() & 3);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  SlidingPearson::Params p;
  p.window = in.count_size(2, 24);
  p.min_variance = in.chance(200) ? 0.0 : in.number(0.0, 1.0);
  if (params_ok_for(p) && p.window > 4096) {
    // Valid but slow to fill (a window of up to a million): validate() only, to keep exec/s high.
    fz::require(fz::attempt([&] { p.validate(); }), "Params::validate accepts a valid window");
    return 0;
  }
  std::optional<SlidingPearson> pearson;
  const bool params_ok = params_ok_for(p);
  const bool constructed = fz::attempt([&] { pearson.emplace(p); }, {"SlidingPearson::Params::validate"});
  fz::require(constructed == params_ok, "SlidingPearson(params) throws exactly on invalid Params");
  if (!constructed) return 0;

  const std::size_t n = pearson->window();
  fz::require(n == p.window, "window() = N");
  std::deque<double> a, b;  // the model's window
  const double offsets[] = {0.0, 1.0, 1e3, 1e6, -1e6, 123.456};
  const double spreads[] = {1.0, 1e-3, 1e-6, 100.0, 1e5, 0.0};
  const int pushes = in.integer(0, 200);
  for (int k = 0; k < pushes && !in.empty(); ++k) {
    if (in.chance(3)) {
      pearson->reset();
      a.clear(), b.clear();
      fz::require(pearson->size() == 0 && !pearson->full() && !pearson->value(), "reset() empties the window");
      continue;
    }
    const int style = in.integer(0, 3);
    const double va = sample(in, style, offsets[in.index(6)], spreads[in.index(6)]);
    const double vb = sample(in, in.integer(0, 3), offsets[in.index(6)], spreads[in.index(6)]);
    if (fz::verbose()) std::fprintf(stderr, "push(%.17g, %.17g)\n", va, vb);
    const bool ok = fz::attempt([&] { pearson->push(va, vb); }, {"SlidingPearson::push"});
    const auto sample_ok = [](double v) { return std::isfinite(v) && std::abs(v) <= SlidingPearson::max_sample; };
    fz::require(ok == (sample_ok(va) && sample_ok(vb)), "push throws exactly on a non-finite sample or one beyond max_sample");
    if (ok) {
      a.push_back(va), b.push_back(vb);
      if (a.size() > n) a.pop_front(), b.pop_front();
    }
    fz::require(pearson->size() == a.size() && pearson->full() == (a.size() == n), "size() and full() follow the pushes");
    const std::optional<double> c = pearson->value();
    if (a.size() < n) {
      fz::require(!c, "value() is empty until the window is full");
      continue;
    }
    if (c) fz::require(std::isfinite(*c) && *c >= -1.0 && *c <= 1.0, "C(t) is finite and in [-1, 1]");
    const Reference r = naive(a, b);
    if (r.var_a == 0 || r.var_b == 0) {
      fz::require(!c, "value() is empty on a constant window");
      continue;
    }
    // Compare where the naive value is well defined and the variances are clear of the
    // floor and of the rounding of the samples themselves.
    const long double floor = static_cast<long double>(n) * p.min_variance;
    const long double noise_a = 1e-18L * n * r.magnitude_a * r.magnitude_a, noise_b = 1e-18L * n * r.magnitude_b * r.magnitude_b;
    // (Variances below 1e-280 underflow in double: squared deviations of 1e-150 are 0 there.)
    const bool clear_a = r.var_a > 1.001L * floor + 1e6L * noise_a && r.var_a > 1e-280L && r.var_a < 1e300L;
    const bool clear_b = r.var_b > 1.001L * floor + 1e6L * noise_b && r.var_b > 1e-280L && r.var_b < 1e300L;
    if (clear_a && clear_b) {
      const long double expected = r.cov / std::sqrt(r.var_a * r.var_b);
      fz::require(c.has_value(), "value() answers when both variances exceed the floor",
                  "N var_a = " + std::to_string(static_cast<double>(r.var_a)) + ", N var_b = " +
                      std::to_string(static_cast<double>(r.var_b)) + ", N min_variance = " + std::to_string(static_cast<double>(floor)));
      fz::require(std::abs(static_cast<long double>(*c) - expected) <= 1e-6L, "C(t) = naive Pearson correlation (eq. 12-14)");
    } else if (r.var_a < 0.999L * floor || r.var_b < 0.999L * floor) {
      fz::require(!c, "value() is empty when a variance is below min_variance");
    }
  }
  return 0;
}
