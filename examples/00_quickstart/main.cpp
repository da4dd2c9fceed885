// 00_quickstart: how a robot's drivers plug into sensorimotor.
//
// A user implements the robot interfaces (Camera, JointGroup, Clock, ...) over YARP, ROS 2
// or a vendor SDK; here the testbed's in-memory recordings stand in for them. The program
// grabs frames through the Camera interface, reads a joint group at each frame's time,
// computes the unweighted gray image of 000 eq. (1) and shows the error policy.
//
//   00_quickstart [--out DIR]   writes DIR/00_quickstart.png (gray frames side by side)
#include <sensorimotor/core.hpp>
#include <sensorimotor/robot.hpp>
#include <sensorimotor/testbed.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace sm = sensorimotor;

namespace {

// Four frames of a red square sliding right over a gray ramp, 30 Hz.
std::vector<sm::robot::Frame> make_recording() {
  std::vector<sm::robot::Frame> frames;
  for (int i = 0; i < 4; ++i) {
    cv::Mat image(120, 160, CV_8UC3);
    for (int y = 0; y < image.rows; ++y) image.row(y).setTo(cv::Scalar::all(60 + y));
    cv::rectangle(image, cv::Rect(20 + 25 * i, 40, 30, 30), cv::Scalar(40, 40, 220), cv::FILLED);
    frames.push_back({image, i / 30.0});
  }
  return frames;
}

// Uses only the interfaces, as a loop of the library does.
cv::Mat run(sm::robot::Camera& camera, const sm::robot::JointGroup& arm, sm::robot::Clock& clock) {
  std::vector<cv::Mat> grays;
  cv::Mat gray;
  while (auto frame = camera.grab()) {
    clock.sleep_until(frame->stamp);
    sm::mean_gray(frame->image, gray);
    const Eigen::VectorXd q = arm.positions();
    std::printf("frame t=%.3f s  mean gray %.1f  shoulder q=%.3f rad  dq=%.3f rad/s\n", frame->stamp,
                cv::mean(gray)[0], q[0], arm.velocities()[0]);
    grays.push_back(gray.clone());
  }
  cv::Mat strip;
  cv::hconcat(grays, strip);
  return strip;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out = ".";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--out") out = argv[i + 1];
  }
  std::filesystem::create_directories(out);

  sm::testbed::DeterministicClock clock;
  sm::testbed::RecordedCamera camera(make_recording());
  Eigen::VectorXd q0(2), q1(2), lo(2), hi(2);
  q0 << 0.0, 0.2;
  q1 << 0.1, 0.2;
  lo << -1.5, -1.5;
  hi << 1.5, 1.5;
  sm::testbed::RecordedJointGroup arm(clock, {{0.0, q0}, {0.1, q1}}, lo, hi);

  const cv::Mat strip = run(camera, arm, clock);
  const std::filesystem::path png = out / "00_quickstart.png";
  cv::imwrite(png.string(), strip);
  std::printf("wrote %s\n", png.string().c_str());

  // Bad input throws sensorimotor::InvalidArgument naming the function and the argument.
  try {
    cv::Mat gray;
    sm::mean_gray(cv::Mat(10, 10, CV_8UC1), gray);
  } catch (const sm::InvalidArgument& e) {
    std::printf("error policy: %s\n", e.what());
  }
  return 0;
}
