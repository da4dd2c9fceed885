#include <sensorimotor/core.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <type_traits>

namespace sm = sensorimotor;
namespace check = sensorimotor::check;

static_assert(std::is_base_of_v<std::invalid_argument, sm::InvalidArgument>);

TEST(Error, MessageFormatIsFunctionArgumentExpectedGot) {
  try {
    check::fail("Foo::bar", "frame", "must be colourful", "a gray image");
    FAIL() << "fail() returned";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "Foo::bar: frame must be colourful, got a gray image");
  }
}

TEST(Validate, ImageNotEmpty) {
  EXPECT_NO_THROW(check::image_not_empty(cv::Mat(2, 2, CV_8UC1), "f", "img"));
  try {
    check::image_not_empty(cv::Mat(), "MotionSaliency::update", "frame");
    FAIL();
  } catch (const sm::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "MotionSaliency::update: frame must be a non-empty image, got an empty image");
  }
}

TEST(Validate, ImageTypeNamesBothTypes) {
  EXPECT_NO_THROW(check::image_type(cv::Mat(2, 2, CV_8UC3), CV_8UC3, "f", "img"));
  try {
    check::image_type(cv::Mat(2, 2, CV_32FC1), CV_8UC3, "f", "frame");
    FAIL();
  } catch (const sm::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "f: frame must have type CV_8UC3, got CV_32FC1");
  }
  SM_EXPECT_INVALID(check::image_type(cv::Mat(), CV_8UC3, "f", "frame"), "f: frame", "empty");
}

TEST(Validate, ImageSize) {
  EXPECT_NO_THROW(check::image_size(cv::Mat(480, 640, CV_8UC1), cv::Size(640, 480), "f", "a"));
  try {
    check::image_size(cv::Mat(240, 320, CV_8UC1), cv::Size(640, 480), "f", "mask");
    FAIL();
  } catch (const sm::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "f: mask must have size 640x480, got 320x240");
  }
  SM_EXPECT_INVALID(check::image_type_size(cv::Mat(480, 640, CV_8UC1), CV_8UC3, cv::Size(640, 480), "f", "b"),
                    "f: b must have type CV_8UC3, got CV_8UC1");
  SM_EXPECT_INVALID(check::image_type_size(cv::Mat(48, 64, CV_8UC3), CV_8UC3, cv::Size(640, 480), "f", "b"),
                    "f: b must have size 640x480, got 64x48");
}

TEST(Validate, VectorAndMatrixSize) {
  EXPECT_NO_THROW(check::vector_size(Eigen::VectorXd::Zero(7), 7, "f", "q"));
  try {
    check::vector_size(Eigen::VectorXd::Zero(6), 7, "Servo::step", "q");
    FAIL();
  } catch (const sm::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "Servo::step: q must have 7 elements, got 6 elements");
  }
  EXPECT_NO_THROW(check::matrix_size(Eigen::MatrixXd::Zero(6, 7), 6, 7, "f", "J"));
  try {
    check::matrix_size(Eigen::MatrixXd::Zero(3, 7), 6, 7, "f", "J");
    FAIL();
  } catch (const sm::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "f: J must be 6x7, got 3x7");
  }
}

TEST(Validate, FiniteScalarAndVector) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(check::finite(1.5, "f", "x"));
  SM_EXPECT_INVALID(check::finite(nan, "f", "stamp"), "f: stamp must be finite, got nan");
  SM_EXPECT_INVALID(check::finite(-inf, "f", "stamp"), "f: stamp must be finite, got -inf");
  Eigen::Vector3d v(1.0, 2.0, 3.0);
  EXPECT_NO_THROW(check::finite(v, "f", "v"));
  v[2] = inf;
  SM_EXPECT_INVALID(check::finite(v, "f", "v"), "f: v must be finite, got inf at index 2");
  Eigen::Vector3f vf(0.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f);
  SM_EXPECT_INVALID(check::finite(vf, "f", "vf"), "at index 1");
}

TEST(Validate, PositiveNonNegativeRangeCount) {
  EXPECT_NO_THROW(check::positive(1e-300, "f", "gain"));
  SM_EXPECT_INVALID(check::positive(0.0, "f", "gain"), "f: gain must be > 0 and finite, got 0");
  SM_EXPECT_INVALID(check::positive(-2.0, "f", "gain"), "got -2");
  SM_EXPECT_INVALID(check::positive(std::numeric_limits<double>::quiet_NaN(), "f", "gain"), "got nan");
  SM_EXPECT_INVALID(check::positive(std::numeric_limits<double>::infinity(), "f", "gain"), "got inf");
  EXPECT_NO_THROW(check::non_negative(0.0, "f", "x"));
  SM_EXPECT_INVALID(check::non_negative(-1e-9, "f", "x"), "f: x must be >= 0");
  EXPECT_NO_THROW(check::in_range(1.0, -1.0, 1.0, "f", "x"));
  SM_EXPECT_INVALID(check::in_range(1.5, -1.0, 1.0, "f", "rate"), "f: rate must be in [-1, 1], got 1.5");
  SM_EXPECT_INVALID(check::in_range(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0, "f", "rate"), "got nan");
  EXPECT_NO_THROW(check::at_least(1, 1, "f", "bins"));
  SM_EXPECT_INVALID(check::at_least(0, 1, "f", "bins"), "f: bins must be >= 1, got 0");
}

TEST(Validate, PointInside) {
  const cv::Size size(320, 240);
  EXPECT_NO_THROW(check::point_inside({0.0, 0.0}, size, "f", "centre"));
  EXPECT_NO_THROW(check::point_inside({319.9, 239.9}, size, "f", "centre"));
  SM_EXPECT_INVALID(check::point_inside({320.0, 10.0}, size, "f", "centre"), "f: centre must lie inside the 320x240 image",
                    "got (320, 10)");
  SM_EXPECT_INVALID(check::point_inside({-0.5, 10.0}, size, "f", "centre"), "centre");
  SM_EXPECT_INVALID(check::point_inside({std::numeric_limits<double>::quiet_NaN(), 1.0}, size, "f", "centre"), "centre");
}

TEST(Version, MatchesTheCMakeProjectVersion) {
  EXPECT_STREQ(sm::version_string, SENSORIMOTOR_TEST_PROJECT_VERSION);
  const std::string from_macros = std::to_string(SENSORIMOTOR_VERSION_MAJOR) + "." +
                                  std::to_string(SENSORIMOTOR_VERSION_MINOR) + "." +
                                  std::to_string(SENSORIMOTOR_VERSION_PATCH);
  EXPECT_EQ(from_macros, SENSORIMOTOR_TEST_PROJECT_VERSION);
}
