// A consumer of the installed library: uses a compiled kernel, the error type, an interface,
// and one frame of motion saliency (its SIMD pass is chosen at run time inside the installed
// library).
#include <sensorimotor/core.hpp>
#include <sensorimotor/robot.hpp>
#include <sensorimotor/saliency.hpp>

#include <cmath>
#include <cstdio>

namespace {
class FixedClock final : public sensorimotor::robot::Clock {
 public:
  [[nodiscard]] double now() const override { return t_; }
  void sleep_until(double t) override { t_ = t > t_ ? t : t_; }

 private:
  double t_ = 0.0;
};
}  // namespace

int main() {
  cv::Mat bgr(4, 40, CV_8UC3, cv::Scalar(30, 60, 91));
  cv::Mat gray;
  sensorimotor::mean_gray(bgr, gray);
  if (gray.at<unsigned char>(3, 39) != 60) return 1;
  try {
    sensorimotor::check::positive(-1.0, "main", "gain");
    return 2;
  } catch (const sensorimotor::InvalidArgument& e) {
    std::printf("caught as expected: %s\n", e.what());
  }
  FixedClock clock;
  sensorimotor::robot::Clock& c = clock;
  c.sleep_until(1.5);
  if (c.now() != 1.5) return 3;
  // A 10x10 white square appears on black: the salient point is its centre (000 eq. 2).
  sensorimotor::MotionSaliency saliency;
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar::all(0));
  saliency.update(frame, 0.0);
  frame(cv::Rect(40, 30, 10, 10)).setTo(cv::Scalar::all(255));
  const sensorimotor::SaliencyResult& r = saliency.update(frame, 1.0 / 30);
  if (!r.fresh || std::abs(r.position.x - 44.5) > 1e-9 || std::abs(r.position.y - 34.5) > 1e-9) return 4;
  const char* paths[] = {"baseline", "avx2", "avx512"};
  std::printf("saliency (%s pass): (%.1f, %.1f)\n", paths[static_cast<int>(sensorimotor::detail::fastest_simd_path())],
              r.position.x, r.position.y);
  std::printf("sensorimotor %s works\n", sensorimotor::version_string);
  return 0;
}
