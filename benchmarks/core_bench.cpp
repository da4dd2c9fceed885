// core: BGR -> unweighted mean gray (000 eq. 1's input) against cv::transform with
// weights (1/3, 1/3, 1/3), which computes the same image.
#include "bench_common.hpp"

#include <sensorimotor/core/image.hpp>

#include <opencv2/core.hpp>

namespace sensorimotor::bench {
namespace {

int max_abs_diff(const cv::Mat& a, const cv::Mat& b) { return static_cast<int>(cv::norm(a, b, cv::NORM_INF)); }

const bool registered = [] {
  for (const ImageSize& s : image_sizes()) {
    const cv::Size size = s.size;
    add(std::string("BM_MeanGray/") + s.name, [size](benchmark::State& state) {
      const cv::Mat bgr = random_bgr(size);
      cv::Mat gray, reference;
      mean_gray(bgr, gray);
      cv::transform(bgr, reference, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
      if (!check(state, max_abs_diff(gray, reference) <= 1, "mean_gray differs from cv::transform by more than 1")) return;
      for (auto _ : state) {
        mean_gray(bgr, gray);
        benchmark::DoNotOptimize(gray.data);
        benchmark::ClobberMemory();
      }
      state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bgr.total() * 3));
    });
    // Peer: cv::transform with weights (1/3, 1/3, 1/3), which computes the same grey image.
    add(std::string("BM_MeanGray_Peer/") + s.name, [size](benchmark::State& state) {
      const cv::Mat bgr = random_bgr(size);
      cv::Mat gray;
      const cv::Matx13f weights(1.f / 3, 1.f / 3, 1.f / 3);
      cv::transform(bgr, gray, weights);
      if (!check(state, gray.type() == CV_8UC1 && gray.size() == size, "cv::transform gave the wrong image")) return;
      for (auto _ : state) {
        cv::transform(bgr, gray, weights);
        benchmark::DoNotOptimize(gray.data);
        benchmark::ClobberMemory();
      }
      state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bgr.total() * 3));
    });
    add(std::string("BM_MeanGray_Floor/") + s.name,
        [size](benchmark::State& state) { memcpy_floor(state, static_cast<std::size_t>(size.area()) * 3); });
  }
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
