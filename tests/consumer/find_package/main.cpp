// A consumer of the installed library: uses a compiled kernel, the error type and an
// interface.
#include <sensorimotor/core.hpp>
#include <sensorimotor/robot.hpp>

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
  std::printf("sensorimotor %s works\n", sensorimotor::version_string);
  return 0;
}
