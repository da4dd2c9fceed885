// The fused pass (every compiled SIMD path) against a naive per-pixel loop.
#include <sensorimotor/saliency.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace sm = sensorimotor;
namespace detail = sensorimotor::detail;

namespace {

// Independent reference: eq. (1) pixel by pixel, cell moments by direct summation.
struct Reference {
  cv::Mat gray, diff;
  int cols = 0, rows = 0;
  std::vector<std::int64_t> mass, mx, my;
  std::int64_t total_mass = 0, total_x = 0, total_y = 0;
};

Reference reference(const cv::Mat& bgr, const cv::Mat& gray_prev, int floor) {
  Reference ref;
  ref.gray.create(bgr.size(), CV_8UC1);
  ref.diff.create(bgr.size(), CV_8UC1);
  ref.cols = (bgr.cols + 7) / 8;
  ref.rows = (bgr.rows + 7) / 8;
  const auto n = static_cast<std::size_t>(ref.cols * ref.rows);
  ref.mass.assign(n, 0);
  ref.mx.assign(n, 0);
  ref.my.assign(n, 0);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int g = static_cast<int>(std::lround((p[0] + p[1] + p[2]) / 3.0));
      int d = std::abs(g - gray_prev.at<uchar>(y, x));
      if (d <= floor) d = 0;
      ref.gray.at<uchar>(y, x) = static_cast<uchar>(g);
      ref.diff.at<uchar>(y, x) = static_cast<uchar>(d);
      const std::size_t c = static_cast<std::size_t>((y / 8) * ref.cols + x / 8);
      ref.mass[c] += d;
      ref.mx[c] += (x % 8) * d;
      ref.my[c] += (y % 8) * d;
      ref.total_mass += d;
      ref.total_x += static_cast<std::int64_t>(x) * d;
      ref.total_y += static_cast<std::int64_t>(y) * d;
    }
  }
  return ref;
}

std::vector<detail::SimdPath> paths() {
  std::vector<detail::SimdPath> out{detail::SimdPath::baseline};
  for (const auto p : {detail::SimdPath::avx2, detail::SimdPath::avx512}) {
    if (detail::simd_path_available(p)) out.push_back(p);
  }
  return out;
}

const char* name(detail::SimdPath p) {
  switch (p) {
    case detail::SimdPath::avx2:
      return "avx2";
    case detail::SimdPath::avx512:
      return "avx512";
    case detail::SimdPath::baseline:
      break;
  }
  return "baseline";
}

cv::Mat random_image(cv::Size size, int type, std::uint64_t seed) {
  cv::Mat m(size, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

void expect_matches(const Reference& ref, const cv::Mat& gray, const cv::Mat& diff, const detail::MotionCells& cells,
                    const std::string& what) {
  ASSERT_EQ(gray.size(), ref.gray.size()) << what;
  EXPECT_EQ(cv::norm(gray, ref.gray, cv::NORM_INF), 0.0) << what << ": grey";
  EXPECT_EQ(cv::norm(diff, ref.diff, cv::NORM_INF), 0.0) << what << ": difference";
  ASSERT_EQ(cells.cols, ref.cols) << what;
  ASSERT_EQ(cells.rows, ref.rows) << what;
  ASSERT_GE(cells.stride, cells.cols) << what;
  int bad = 0;
  for (int r = 0; r < ref.rows; ++r) {
    for (int c = 0; c < cells.stride; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * cells.stride + c);
      if (c >= ref.cols) {
        bad += cells.mass[i] != 0U;
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(r * ref.cols + c);
      bad += cells.mass[i] != ref.mass[j] || cells.mx[i] != ref.mx[j] || cells.my[i] != ref.my[j];
    }
  }
  EXPECT_EQ(bad, 0) << what << ": cells differing from the direct sums";
  EXPECT_EQ(cells.total_mass, ref.total_mass) << what;
  EXPECT_EQ(cells.total_x, ref.total_x) << what;
  EXPECT_EQ(cells.total_y, ref.total_y) << what;
}

}  // namespace

TEST(MotionPass, BaselineIsAlwaysAvailableAndTheFastestPathIsAvailable) {
  EXPECT_TRUE(detail::simd_path_available(detail::SimdPath::baseline));
  EXPECT_TRUE(detail::simd_path_available(detail::fastest_simd_path()));
}

TEST(MotionPass, EveryPathEqualsTheNaiveLoopOnRandomFrames) {
  // Widths around the vector lengths (16, 32) and the 64-column block; heights with a partial
  // last band; a wide image for the 16-bit column bounds.
  const std::vector<cv::Size> sizes{{1, 1},   {7, 5},    {16, 8},   {31, 9},   {33, 17},  {64, 8},
                                    {65, 23}, {100, 37}, {127, 16}, {320, 240}, {1283, 11}};
  for (const detail::SimdPath path : paths()) {
    std::uint64_t seed = 10;
    for (const cv::Size size : sizes) {
      for (const int floor : {0, 10, 254}) {
        const cv::Mat bgr = random_image(size, CV_8UC3, ++seed);
        const cv::Mat prev = random_image(size, CV_8UC1, ++seed);
        cv::Mat gray, diff;
        detail::MotionCells cells;
        detail::MotionScratch scratch;
        detail::motion_pass(path, bgr, prev, gray, diff, floor, cells, scratch);
        expect_matches(reference(bgr, prev, floor), gray, diff, cells,
                       std::string(name(path)) + " " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                           " floor " + std::to_string(floor));
      }
    }
  }
}

TEST(MotionPass, SaturatedBandsFitTheSixteenBitSums) {
  // Every difference 255: the largest column and band sums the pass must hold.
  for (const detail::SimdPath path : paths()) {
    const cv::Size size(200, 24);
    const cv::Mat bgr(size, CV_8UC3, cv::Scalar::all(255));
    const cv::Mat prev(size, CV_8UC1, cv::Scalar(0));
    cv::Mat gray, diff;
    detail::MotionCells cells;
    detail::MotionScratch scratch;
    detail::motion_pass(path, bgr, prev, gray, diff, 0, cells, scratch);
    expect_matches(reference(bgr, prev, 0), gray, diff, cells, name(path));
    EXPECT_EQ(cells.mass[0], 64U * 255U);
    EXPECT_EQ(cells.mx[0], 8U * 28U * 255U);
  }
}

TEST(MotionPass, NonContinuousRoisAndReusedBuffersWithAChangingWidth) {
  for (const detail::SimdPath path : paths()) {
    const cv::Mat big = random_image({300, 90}, CV_8UC3, 3);
    const cv::Mat big_prev = random_image({300, 90}, CV_8UC1, 4);
    detail::MotionCells cells;
    detail::MotionScratch scratch;
    cv::Mat gray, diff;
    // Same padded width (64-column blocks), different widths: stale columns must not leak.
    for (const cv::Rect roi : {cv::Rect(5, 3, 250, 80), cv::Rect(1, 2, 240, 71), cv::Rect(0, 0, 300, 90)}) {
      const cv::Mat bgr = big(roi);
      const cv::Mat prev = big_prev(roi);
      if (roi.width < 300) {
        ASSERT_FALSE(bgr.isContinuous());
      }
      detail::motion_pass(path, bgr, prev, gray, diff, 3, cells, scratch);
      expect_matches(reference(bgr, prev, 3), gray, diff, cells, std::string(name(path)) + " roi");
    }
  }
}

TEST(MotionPass, BadInputThrows) {
  cv::Mat gray, diff;
  detail::MotionCells cells;
  detail::MotionScratch scratch;
  const cv::Mat bgr(8, 8, CV_8UC3, cv::Scalar::all(1));
  const cv::Mat prev(8, 8, CV_8UC1, cv::Scalar(0));
  const auto base = detail::SimdPath::baseline;
  SM_EXPECT_INVALID(detail::motion_pass(base, cv::Mat(), prev, gray, diff, 0, cells, scratch), "motion_pass", "bgr",
                    "empty");
  SM_EXPECT_INVALID(detail::motion_pass(base, prev, prev, gray, diff, 0, cells, scratch), "motion_pass", "bgr",
                    "CV_8UC3");
  SM_EXPECT_INVALID(detail::motion_pass(base, bgr, cv::Mat(8, 9, CV_8UC1), gray, diff, 0, cells, scratch),
                    "motion_pass", "gray_prev", "8x8");
  SM_EXPECT_INVALID(detail::motion_pass(base, bgr, cv::Mat(8, 8, CV_16UC1), gray, diff, 0, cells, scratch),
                    "motion_pass", "gray_prev", "CV_8UC1");
  SM_EXPECT_INVALID(detail::motion_pass(base, bgr, prev, gray, diff, -1, cells, scratch), "motion_pass",
                    "noise_floor");
  SM_EXPECT_INVALID(detail::motion_pass(base, bgr, prev, gray, diff, 255, cells, scratch), "motion_pass",
                    "noise_floor");
  cv::Mat shared = prev.clone();
  SM_EXPECT_INVALID(detail::motion_pass(base, bgr, shared, shared, diff, 0, cells, scratch), "motion_pass", "gray");
}
