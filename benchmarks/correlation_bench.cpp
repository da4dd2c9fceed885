// correlation: one push + value() of SlidingPearson (000 eq. 12-14) against recomputing the
// window's correlation with OpenCV on each push (two passes: cv::mean, cv::subtract, three
// Mat::dot), and a memcpy of the window (2N doubles) as the floor. (cv::meanStdDev is not
// the peer: it forms E[x²] − E[x]², which at this offset is wrong in the 4th digit.)
#include "bench_common.hpp"

#include <sensorimotor/correlation.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace sensorimotor::bench {
namespace {

constexpr std::size_t kSamples = 4096;  // power of two: cycled through

// Speeds on a large offset (the hard case): a = 1e6 + noise, b correlated with a.
struct Signal {
  std::vector<double> a, b;
};
Signal make_signal() {
  Signal s{std::vector<double>(kSamples), std::vector<double>(kSamples)};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double common = noise(rng);
    s.a[i] = 1e6 + common + noise(rng);
    s.b[i] = 40.0 + 0.7 * common + noise(rng);
  }
  return s;
}

// Two-pass eq. (12)-(14) over samples [end − n, end) of the cycled signal, long double.
double naive(const Signal& s, std::size_t end, std::size_t n) {
  long double ma = 0, mb = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (end + kSamples - n + k) % kSamples;
    ma += s.a[i];
    mb += s.b[i];
  }
  ma /= n;
  mb /= n;
  long double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (end + kSamples - n + k) % kSamples;
    sab += (s.a[i] - ma) * (s.b[i] - mb);
    saa += (s.a[i] - ma) * (s.a[i] - ma);
    sbb += (s.b[i] - mb) * (s.b[i] - mb);
  }
  return static_cast<double>(sab / std::sqrt(saa * sbb));
}

// The OpenCV path: the window in two 1xN CV_64F rings, the correlation recomputed per push.
struct OpenCvPearson {
  cv::Mat a, b, da, db;
  std::size_t next = 0;
  explicit OpenCvPearson(std::size_t n)
      : a(1, static_cast<int>(n), CV_64F, cv::Scalar(0)), b(a.clone()), da(a.clone()), db(a.clone()) {}
  double push(double x, double y) {
    a.at<double>(0, static_cast<int>(next)) = x;
    b.at<double>(0, static_cast<int>(next)) = y;
    next = next + 1 == static_cast<std::size_t>(a.cols) ? 0 : next + 1;
    cv::subtract(a, cv::mean(a), da);  // eq. (13)
    cv::subtract(b, cv::mean(b), db);  // eq. (14)
    return da.dot(db) / std::sqrt(da.dot(da) * db.dot(db));  // eq. (12)
  }
};

const bool registered = [] {
  for (const std::size_t n : {std::size_t{10}, std::size_t{100}, std::size_t{1000}}) {
    const std::string size = std::to_string(n);
    add("BM_SlidingPearson/" + size, [n](benchmark::State& state) {
      const Signal s = make_signal();
      SlidingPearson pearson(SlidingPearson::Params{n, 0.0});
      std::size_t i = 0;
      for (; i < 3 * n + 17; ++i) pearson.push(s.a[i % kSamples], s.b[i % kSamples]);
      const std::optional<double> c = pearson.value();
      if (!check(state, c && std::abs(*c - naive(s, i % kSamples, n)) < 1e-9, "SlidingPearson differs from the two-pass loop")) return;
      for (auto _ : state) {
        const std::size_t k = i++ & (kSamples - 1);
        pearson.push(s.a[k], s.b[k]);
        std::optional<double> v = pearson.value();
        benchmark::DoNotOptimize(v);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
    });
    // Peer: the window's Pearson correlation recomputed with cv::mean, cv::subtract and Mat::dot on each
    // push.
    add("BM_SlidingPearson_Peer/" + size, [n](benchmark::State& state) {
      const Signal s = make_signal();
      OpenCvPearson peer(n);
      std::size_t i = 0;
      double c = 0;
      for (; i < 3 * n + 17; ++i) c = peer.push(s.a[i % kSamples], s.b[i % kSamples]);
      if (!check(state, std::abs(c - naive(s, i % kSamples, n)) < 1e-9, "OpenCV path differs from the two-pass loop")) return;
      for (auto _ : state) {
        const std::size_t k = i++ & (kSamples - 1);
        double v = peer.push(s.a[k], s.b[k]);
        benchmark::DoNotOptimize(v);
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
    });
    add("BM_SlidingPearson_Floor/" + size, [n](benchmark::State& state) { memcpy_floor(state, 2 * n * sizeof(double)); });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
