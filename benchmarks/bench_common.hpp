#pragma once
// Shared pieces of the benchmark binary.
//
// Naming rule: BM_<Kernel>/<size> is ours, BM_<Kernel>_Peer/<size> is the nearest OpenCV
// equivalent, BM_<Kernel>_Floor/<size> is a memcpy of the bytes the kernel must read. The
// reporter in main.cpp pairs them by <Kernel> and <size> and prints the ratio table.
// Every benchmark checks its output once before timing (check()), so none can time a
// no-op; a failed check marks the run as an error and the binary exits non-zero.

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor::bench {

/// Registers `fn(benchmark::State&)` under `name`, timed in µs of wall time.
template <typename Fn>
benchmark::internal::Benchmark* add(const std::string& name, Fn&& fn) {
  return benchmark::RegisterBenchmark(name.c_str(), std::forward<Fn>(fn))
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
}

/// Marks the run as failed with `message` when `ok` is false; returns `ok`.
inline bool check(benchmark::State& state, bool ok, const std::string& message) {
  if (!ok) state.SkipWithError(message.c_str());
  return ok;
}

/// The floor: memcpy of `bytes` bytes, the least any kernel reading them can cost.
inline void memcpy_floor(benchmark::State& state, std::size_t bytes) {
  std::vector<std::uint8_t> src(bytes, 1), dst(bytes, 0);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  if (!check(state, dst[bytes / 2] == 1, "memcpy floor copied nothing")) return;
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes));
}

/// The image sizes of the vision core: the iCub camera, VGA and HD.
struct ImageSize {
  const char* name;
  cv::Size size;
};
inline const std::vector<ImageSize>& image_sizes() {
  static const std::vector<ImageSize> sizes{{"320x240", {320, 240}}, {"640x480", {640, 480}}, {"1280x720", {1280, 720}}};
  return sizes;
}

/// A uniformly random BGR image, fixed seed.
inline cv::Mat random_bgr(cv::Size size, std::uint64_t seed = 1) {
  cv::Mat image(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

}  // namespace sensorimotor::bench
