// vocabulary: kmeans2 (k-means++ seeding, Lloyd to convergence, best of 3 attempts) on 10000
// normalised (T_y, ω_z) samples into k = 9 words (Table 2), against cv::kmeans with
// KMEANS_PP_CENTERS and the same attempts on one thread, and a memcpy of the samples as the
// floor. Both are checked before timing: ours must be within 1 % of OpenCV's compactness.
#include "bench_common.hpp"

#include <sensorimotor/vocabulary.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace sensorimotor::bench {
namespace {

constexpr int kSamples = 10000;
constexpr int kWords = 9;
constexpr int kAttempts = 3;

// Samples around Table 2's nine centroids (T_y, ω_z deg/s), noisy as person following is,
// z-scored per axis.
vocabulary::Points2 make_samples() {
  static const double centres[kWords][2] = {{0, 4.47}, {0.99, -2.47}, {-0.99, 3.82}, {-0.99, -3.64}, {0, -4.36},
                                            {-1.0, 0.04}, {1.0, 2.14}, {1.0, 0.05}, {0, 0}};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  vocabulary::Points2 z(kSamples, 2);
  for (int i = 0; i < kSamples; ++i) {
    z(i, 0) = centres[i % kWords][0] + 0.25 * g(rng);
    z(i, 1) = centres[i % kWords][1] + 0.9 * g(rng);
  }
  for (int c = 0; c < 2; ++c) {
    const double m = z.col(c).mean();
    const double s = std::sqrt((z.col(c).array() - m).square().mean());
    z.col(c) = (z.col(c).array() - m) / s;
  }
  return z;
}

cv::Mat to_float(const vocabulary::Points2& z) {
  cv::Mat data(static_cast<int>(z.rows()), 2, CV_32F);
  for (int i = 0; i < data.rows; ++i) {
    data.at<float>(i, 0) = static_cast<float>(z(i, 0));
    data.at<float>(i, 1) = static_cast<float>(z(i, 1));
  }
  return data;
}

const cv::TermCriteria kCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6);

double opencv_kmeans(const cv::Mat& data, cv::Mat& labels, cv::Mat& centres) {
  cv::theRNG().state = 1;
  return cv::kmeans(data, kWords, labels, kCriteria, kAttempts, cv::KMEANS_PP_CENTERS, centres);
}

const bool registered = [] {
  const std::string size = "10000x2_k9";
  add("BM_KMeans/" + size, [](benchmark::State& state) {
    const vocabulary::Points2 z = make_samples();
    const cv::Mat data = to_float(z);
    cv::Mat labels, centres;
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    const double theirs = opencv_kmeans(data, labels, centres);
    cv::setNumThreads(threads);
    const double ours = vocabulary::kmeans2(z, kWords, 1, kAttempts).compactness;
    if (!check(state, ours <= 1.01 * theirs, "kmeans2 compactness is more than 1 % above cv::kmeans'")) return;
    std::uint64_t seed = 1;
    for (auto _ : state) {
      vocabulary::KMeansResult r = vocabulary::kmeans2(z, kWords, seed++, kAttempts);
      benchmark::DoNotOptimize(r.compactness);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kSamples);
  });
  // Peer: cv::kmeans with KMEANS_PP_CENTERS and the same attempts on one thread.
  add("BM_KMeans_Peer/" + size, [](benchmark::State& state) {
    const cv::Mat data = to_float(make_samples());
    cv::Mat labels, centres;
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    const double c = opencv_kmeans(data, labels, centres);
    if (!check(state, std::isfinite(c) && centres.rows == kWords, "cv::kmeans returned no clustering")) {
      cv::setNumThreads(threads);
      return;
    }
    for (auto _ : state) {
      double v = cv::kmeans(data, kWords, labels, kCriteria, kAttempts, cv::KMEANS_PP_CENTERS, centres);
      benchmark::DoNotOptimize(v);
    }
    cv::setNumThreads(threads);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kSamples);
  });
  add("BM_KMeans_Floor/" + size, [](benchmark::State& state) { memcpy_floor(state, kSamples * 2 * sizeof(double)); });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
