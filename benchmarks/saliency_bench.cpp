// saliency: MotionSaliency::update (000 eq. 1–3 in one fused pass, plus the moving regions)
// against the OpenCV path a user would write — cvtColor(BGR2GRAY) + absdiff + moments — on
// the same alternating frames, and on the frames of vtest.avi when Debian's opencv-doc is
// installed.
#include "bench_common.hpp"

#include <sensorimotor/core/image.hpp>
#include <sensorimotor/saliency.hpp>
#include <sensorimotor/testbed/moving_shapes.hpp>

#include <opencv2/imgproc.hpp>
#if defined(SENSORIMOTOR_BENCH_VIDEOIO)
#include <opencv2/videoio.hpp>
#endif

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace sensorimotor::bench {
namespace {

// Two frames of the arm-and-ball scene 1/30 s apart, scaled to `size`.
std::vector<cv::Mat> scene_frames(cv::Size size) {
  const testbed::MovingShapes scene = testbed::MovingShapes::arm_and_ball(size, 1);
  return {scene.render(0.3), scene.render(0.3 + 1.0 / 30)};
}

// Independent check of X_s: mean_gray + cv::absdiff + the same noise floor + cv::moments.
bool centre_matches(const cv::Mat& a, const cv::Mat& b, const SaliencyResult& r, int floor) {
  cv::Mat ga, gb, d;
  mean_gray(a, ga);
  mean_gray(b, gb);
  cv::absdiff(ga, gb, d);
  cv::threshold(d, d, floor, 0, cv::THRESH_TOZERO);
  const cv::Moments m = cv::moments(d, false);
  return r.fresh && m.m00 > 0 && std::abs(r.position.x - m.m10 / m.m00) < 1e-6 &&
         std::abs(r.position.y - m.m01 / m.m00) < 1e-6 && std::abs(r.mass - m.m00) < 0.5;
}

void run_ours(benchmark::State& state, const std::vector<cv::Mat>& frames) {
  MotionSaliency saliency;
  saliency.update(frames[0], 0.0);
  saliency.update(frames[1], 1.0 / 30);
  if (!check(state, centre_matches(frames[0], frames[1], saliency.result(), saliency.params().noise_floor),
             "MotionSaliency centre differs from cv::moments of the same difference")) {
    return;
  }
  std::size_t k = 2;
  double t = 2.0 / 30;
  for (auto _ : state) {
    const SaliencyResult& r = saliency.update(frames[k % frames.size()], t);
    benchmark::DoNotOptimize(&r);
    ++k;
    t += 1.0 / 30;
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(frames[0].total() * 3));
}

void run_peer(benchmark::State& state, const std::vector<cv::Mat>& frames) {
  cv::Mat gray[2], diff;
  cv::cvtColor(frames[0], gray[0], cv::COLOR_BGR2GRAY);
  cv::cvtColor(frames[1], gray[1], cv::COLOR_BGR2GRAY);
  cv::absdiff(gray[1], gray[0], diff);
  const cv::Moments first = cv::moments(diff, false);
  if (!check(state, first.m00 > 0, "peer: no motion between the frames")) return;
  std::size_t k = 2;
  int current = 0;
  for (auto _ : state) {
    cv::cvtColor(frames[k % frames.size()], gray[current], cv::COLOR_BGR2GRAY);
    cv::absdiff(gray[current], gray[1 - current], diff);
    const cv::Moments m = cv::moments(diff, false);
    benchmark::DoNotOptimize(m.m10 / m.m00);
    current = 1 - current;
    ++k;
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(frames[0].total() * 3));
}

// The pass must read the BGR frame and the previous grey image.
void run_floor(benchmark::State& state, cv::Size size) { memcpy_floor(state, static_cast<std::size_t>(size.area()) * 4); }

#if defined(SENSORIMOTOR_BENCH_VIDEOIO)
// vtest.avi (768×576, people walking): $SENSORIMOTOR_VTEST or Debian's opencv-doc copy.
std::string vtest_path() {
  if (const char* env = std::getenv("SENSORIMOTOR_VTEST"); env != nullptr && *env != '\0') return env;
  return "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
}

// The first `count` frames (empty when the file is missing or cannot be decoded).
std::vector<cv::Mat> vtest_frames(int count) {
  std::vector<cv::Mat> frames;
  const std::string path = vtest_path();
  if (!std::filesystem::exists(path)) return frames;
  cv::VideoCapture video(path);
  cv::Mat frame;
  while (static_cast<int>(frames.size()) < count && video.isOpened() && video.read(frame)) {
    if (frame.type() == CV_8UC3) frames.push_back(frame.clone());
  }
  return frames;
}

constexpr int kVtestFrames = 60;
#endif

const bool registered = [] {
  for (const ImageSize& s : image_sizes()) {
    const cv::Size size = s.size;
    add(std::string("BM_MotionSaliency/") + s.name,
        [size](benchmark::State& state) { run_ours(state, scene_frames(size)); });
    // Peer: cvtColor + absdiff + moments on the same frames, the OpenCV frame-difference saliency a user
    // would write.
    add(std::string("BM_MotionSaliency_Peer/") + s.name,
        [size](benchmark::State& state) { run_peer(state, scene_frames(size)); });
    add(std::string("BM_MotionSaliency_Floor/") + s.name, [size](benchmark::State& state) { run_floor(state, size); });
  }
#if defined(SENSORIMOTOR_BENCH_VIDEOIO)
  // Probe once (two frames); each benchmark loads its own kVtestFrames.
  const std::vector<cv::Mat> probe = vtest_frames(2);
  if (probe.size() == 2) {
    const cv::Size size = probe[0].size();
    add("BM_MotionSaliency/vtest", [](benchmark::State& state) { run_ours(state, vtest_frames(kVtestFrames)); });
    // Peer: the same cvtColor + absdiff + moments on the frames of vtest.avi.
    add("BM_MotionSaliency_Peer/vtest",
        [](benchmark::State& state) { run_peer(state, vtest_frames(kVtestFrames)); });
    add("BM_MotionSaliency_Floor/vtest", [size](benchmark::State& state) { run_floor(state, size); });
  } else {
    std::fprintf(stderr, "saliency: vtest benchmarks not registered (%s not found or not decodable)\n", vtest_path().c_str());
  }
#else
  std::fprintf(stderr, "saliency: vtest benchmarks not registered (sensorimotor_bench built without opencv_videoio)\n");
#endif
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
