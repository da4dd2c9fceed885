#include "allocation_counter.hpp"

#include <sensorimotor/logpolar.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.141592653589793;

double iou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni == 0 ? 0.0 : static_cast<double>(inter) / uni;
}

}  // namespace

TEST(LogPolarSegmenter, DiskOfKnownRadiusOnTexture) {
  for (const double radius : {18.0, 30.0, 45.0}) {
    const tb::MovingShapes scene({320, 240}, 5, {tb::Shape::disk({160.0, 118.0}, radius, cv::Scalar(30, 30, 220))});
    const cv::Mat frame = scene.render(0.0);
    sm::LogPolarSegmenter seg;
    const sm::LogPolarBlob& blob = seg.segment(frame, {160.0, 118.0});
    const cv::Mat truth = scene.mask(0, 0.0);
    EXPECT_GE(iou(blob.mask, truth), 0.95) << "radius " << radius;
    EXPECT_EQ(blob.centre, cv::Point(160, 118));
    ASSERT_EQ(blob.border_radius.size(), 128U);
    double worst = 0.0;
    for (const double r : blob.border_radius) worst = std::max(worst, std::abs(std::log(r) - std::log(radius)));
    EXPECT_LE(worst, seg.xi_step()) << "border within one rho bin, radius " << radius;
    EXPECT_EQ(blob.area, cv::countNonZero(blob.mask));
    EXPECT_EQ(blob.bbox, cv::boundingRect(blob.mask));
    EXPECT_EQ(blob.channel, sm::OpponentChannel::R);
    EXPECT_LT(blob.error, 0.2);
  }
}

TEST(LogPolarSegmenter, ColourPicksItsChannel) {
  struct Case {
    cv::Scalar bgr;
    sm::OpponentChannel expected;
  };
  const Case cases[] = {{cv::Scalar(30, 30, 220), sm::OpponentChannel::R},
                        {cv::Scalar(40, 210, 40), sm::OpponentChannel::G},
                        {cv::Scalar(220, 50, 30), sm::OpponentChannel::B},
                        {cv::Scalar(30, 215, 230), sm::OpponentChannel::Y},
                        {cv::Scalar(235, 235, 235), sm::OpponentChannel::I},
                        {cv::Scalar(25, 25, 25), sm::OpponentChannel::I}};
  sm::LogPolarSegmenter seg;
  for (const Case& c : cases) {
    const tb::MovingShapes scene({320, 240}, 9, {tb::Shape::disk({150.0, 130.0}, 28.0, c.bgr)});
    const cv::Mat frame = scene.render(0.0);
    const sm::LogPolarBlob& blob = seg.segment(frame, {150.4, 129.7});
    EXPECT_EQ(blob.channel, c.expected) << "colour " << c.bgr << " got " << sm::to_string(blob.channel)
                                        << " errors R " << blob.channel_errors[0] << " G " << blob.channel_errors[1]
                                        << " B " << blob.channel_errors[2] << " Y " << blob.channel_errors[3] << " I "
                                        << blob.channel_errors[4];
    EXPECT_GE(iou(blob.mask, scene.mask(0, 0.0)), 0.9) << c.bgr;
  }
}

// A neutral grey disk inside a red ring on a textured wall: R explains the window well (0
// inside, high on the ring) but the object does not carry red, so the intensity channel must
// cut it (000 §III-A: "Otherwise, the intensity channel is applied").
TEST(LogPolarSegmenter, NeutralObjectBesideAColouredPatchIsCutOnIntensity) {
  const cv::Mat wall = tb::textured_background({320, 240}, 9);
  cv::Mat frame = wall.clone();
  cv::circle(frame, {160, 120}, 56, cv::Scalar(40, 40, 210), cv::FILLED);  // red patch of background
  cv::circle(frame, {160, 120}, 24, cv::Scalar::all(40), cv::FILLED);      // the dark grey object
  cv::Mat truth = cv::Mat::zeros(frame.size(), CV_8UC1);
  cv::circle(truth, {160, 120}, 24, cv::Scalar(255), cv::FILLED);
  sm::LogPolarSegmenter seg;
  const sm::LogPolarBlob& blob = seg.segment(frame, {160.0, 120.0});
  EXPECT_EQ(blob.channel, sm::OpponentChannel::I) << "errors R " << blob.channel_errors[0] << " I " << blob.channel_errors[4];
  EXPECT_GE(iou(blob.mask, truth), 0.9);
  // A red object on the same wall: it carries the colour and R cuts it.
  frame = wall.clone();
  cv::circle(frame, {160, 120}, 24, cv::Scalar(40, 40, 210), cv::FILLED);
  EXPECT_EQ(seg.segment(frame, {160.0, 120.0}).channel, sm::OpponentChannel::R);
}

TEST(LogPolarSegmenter, SamplesTheLogPolarGridBilinearly) {
  // Independent reference for eq. (4)–(5): cv::remap (bilinear) at the grid points
  // c + e^{i ln(R)/n_ρ} (cos θ_j, sin θ_j), θ_j = 2π j / n_θ, rows θ and columns ρ.
  const cv::Mat frame = tb::textured_background({320, 240}, 21);
  sm::LogPolarSegmenter::Params p;
  p.radius = 60.0;
  p.rho_bins = 48;
  p.theta_bins = 96;
  sm::LogPolarSegmenter seg(p);
  const sm::LogPolarBlob& blob = seg.segment(frame, {150.2, 109.9});
  cv::Mat map_x(96, 48, CV_32FC1), map_y(96, 48, CV_32FC1);
  for (int j = 0; j < 96; ++j) {
    for (int i = 0; i < 48; ++i) {
      const double r = std::exp(i * std::log(60.0) / 48), theta = 2 * kPi * j / 96;
      map_x.at<float>(j, i) = static_cast<float>(150 + r * std::cos(theta));
      map_y.at<float>(j, i) = static_cast<float>(110 + r * std::sin(theta));
    }
  }
  cv::Mat reference;
  cv::remap(frame, reference, map_x, map_y, cv::INTER_LINEAR);
  ASSERT_EQ(blob.logpolar.size(), reference.size());
  EXPECT_EQ(blob.centre, cv::Point(150, 110));
  EXPECT_LE(cv::norm(blob.logpolar, reference, cv::NORM_INF), 2.0);  // remap's weights have 5 bits
  for (const int v : blob.valid_bins) EXPECT_EQ(v, 48);
  EXPECT_NEAR(seg.xi_step(), std::log(60.0) / 48, 1e-15);
}

TEST(LogPolarSegmenter, MaskIsThePolygonOfTheBorderAndImageIsTheMaskedCrop) {
  const tb::MovingShapes scene({320, 240}, 4, {tb::Shape::disk({100.0, 140.0}, 25.0, cv::Scalar(40, 200, 40))});
  const cv::Mat frame = scene.render(0.0);
  sm::LogPolarSegmenter seg;
  const sm::LogPolarBlob& blob = seg.segment(frame, {100.0, 140.0});
  // A pixel whose polar coordinates put it clearly inside (outside) the interpolated border
  // is in (out of) the mask.
  const int n = static_cast<int>(blob.border_radius.size());
  int wrong = 0, checked = 0;
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const double dx = x - blob.centre.x, dy = y - blob.centre.y;
      const double r = std::hypot(dx, dy);
      double t = std::atan2(dy, dx) / (2 * kPi) * n;
      if (t < 0) t += n;
      const int j = static_cast<int>(t) % n;
      const double f = t - std::floor(t);
      const double border = (1 - f) * blob.border_radius[static_cast<std::size_t>(j)] +
                            f * blob.border_radius[static_cast<std::size_t>((j + 1) % n)];
      if (std::abs(r - border) < 1.0) continue;
      ++checked;
      wrong += (r < border) != (blob.mask.at<uchar>(y, x) != 0);
    }
  }
  EXPECT_GT(checked, 70000);
  EXPECT_EQ(wrong, 0);
  ASSERT_EQ(blob.image.size(), blob.bbox.size());
  ASSERT_EQ(blob.image.type(), CV_8UC3);
  cv::Mat expected(blob.bbox.size(), CV_8UC3, cv::Scalar::all(0));
  frame(blob.bbox).copyTo(expected, blob.mask(blob.bbox));
  EXPECT_EQ(cv::norm(blob.image, expected, cv::NORM_INF), 0.0);
  // The chosen channel's grid is G.
  EXPECT_EQ(blob.channel, sm::OpponentChannel::G);
  EXPECT_EQ(blob.channel_logpolar.size(), cv::Size(64, 128));
}

TEST(LogPolarSegmenter, RowsStopAtTheFrameBorder) {
  // A disk cut by the left border; the centre 6 px from it.
  const tb::MovingShapes scene({200, 150}, 8, {tb::Shape::disk({6.0, 75.0}, 24.0, cv::Scalar(220, 40, 40))});
  const cv::Mat frame = scene.render(0.0);
  sm::LogPolarSegmenter seg;
  const sm::LogPolarBlob& blob = seg.segment(frame, {6.0, 75.0});
  // Rays toward −x (θ = π) leave the frame after r ≤ 6: ln 6 / ξ-step bins at most.
  const int left = blob.valid_bins[64];
  EXPECT_LE(left, static_cast<int>(std::log(6.0) / seg.xi_step()) + 1);
  EXPECT_EQ(blob.valid_bins[0], 64);
  // Rows cut by the border have no outer part to split from, so their border is arbitrary
  // (000 §IV-B reports the same failure near the frame); the rows that see the whole
  // radius segment the right half of the disk.
  const cv::Mat truth = scene.mask(0, 0.0);
  cv::Mat right(truth.size(), CV_8UC1, cv::Scalar(0));
  right.colRange(6, truth.cols).setTo(255);
  EXPECT_GE(iou(blob.mask & right, truth & right), 0.95);
  EXPECT_EQ(blob.channel, sm::OpponentChannel::B);
  // A centre on the corner pixel still works.
  const sm::LogPolarBlob& corner = seg.segment(frame, {0.0, 0.0});
  EXPECT_GE(corner.area, 1);
  EXPECT_EQ(corner.bbox.x, 0);
  EXPECT_EQ(corner.bbox.y, 0);
}

TEST(LogPolarSegmenter, AllocatesNothingAfterTheFirstCall) {
  const tb::MovingShapes scene({320, 240}, 4, {tb::Shape::disk({120.0, 100.0}, 30.0, cv::Scalar(30, 210, 230))});
  const cv::Mat frame = scene.render(0.0);
  sm::LogPolarSegmenter seg;
  seg.segment(frame, {120.0, 100.0});
  const uchar* mask = seg.blob().mask.data;
  const std::size_t before = sm::test::allocation_count();
  for (int k = 0; k < 10; ++k) seg.segment(frame, {110.0 + 2 * k, 95.0 + k});
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_EQ(seg.blob().mask.data, mask);
  // The previous blob is cleared: only the last one is in the mask.
  EXPECT_EQ(cv::countNonZero(seg.blob().mask), seg.blob().area);
}

TEST(LogPolarSegmenter, MovableNotCopyable) {
  static_assert(std::is_move_constructible_v<sm::LogPolarSegmenter> && std::is_move_assignable_v<sm::LogPolarSegmenter>);
  static_assert(!std::is_copy_constructible_v<sm::LogPolarSegmenter>);
  const tb::MovingShapes scene({160, 120}, 4, {tb::Shape::disk({80.0, 60.0}, 20.0, cv::Scalar(30, 30, 220))});
  const cv::Mat frame = scene.render(0.0);
  sm::LogPolarSegmenter a;
  const int area = a.segment(frame, {80.0, 60.0}).area;
  sm::LogPolarSegmenter b(std::move(a));
  EXPECT_EQ(b.blob().area, area);
  EXPECT_EQ(b.segment(frame, {80.0, 60.0}).area, area);
  EXPECT_EQ(cv::countNonZero(b.blob().mask), area);
}

TEST(LogPolarSegmenter, BadInputThrows) {
  sm::LogPolarSegmenter seg;
  const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar::all(100));
  SM_EXPECT_INVALID(seg.segment(cv::Mat(), {1, 1}), "LogPolarSegmenter::segment", "frame", "empty");
  SM_EXPECT_INVALID(seg.segment(cv::Mat(48, 64, CV_8UC1), {1, 1}), "LogPolarSegmenter::segment", "frame", "CV_8UC3");
  SM_EXPECT_INVALID(seg.segment(frame, {64.0, 10.0}), "LogPolarSegmenter::segment", "centre", "inside");
  SM_EXPECT_INVALID(seg.segment(frame, {-0.5, 10.0}), "LogPolarSegmenter::segment", "centre");
  SM_EXPECT_INVALID(seg.segment(frame, {std::numeric_limits<double>::quiet_NaN(), 10.0}),
                    "LogPolarSegmenter::segment", "centre.x", "finite");
  auto with = [](auto change) {
    sm::LogPolarSegmenter::Params p;
    change(p);
    return p;
  };
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.radius = 1.0; })), "LogPolarSegmenter::Params",
                    "radius");
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.radius = std::numeric_limits<double>::infinity(); })),
                    "LogPolarSegmenter::Params", "radius");
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.rho_bins = 0; })), "LogPolarSegmenter::Params",
                    "rho_bins");
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.theta_bins = 0; })), "LogPolarSegmenter::Params",
                    "theta_bins");
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.smoothing = -1; })), "LogPolarSegmenter::Params",
                    "smoothing");
  SM_EXPECT_INVALID((void)sm::LogPolarSegmenter(with([](auto& p) { p.smoothing = 64; })), "LogPolarSegmenter::Params",
                    "smoothing");
}

// A blob kept by copy, or written into a caller-owned blob, survives the next segment(): its
// images are DeepMat, not views of the segmenter's buffers.
TEST(LogPolarSegmenter, KeptBlobsSurviveTheNextCall) {
  const tb::MovingShapes scene({320, 240}, 4,
                               {tb::Shape::disk({90.0, 100.0}, 25.0, cv::Scalar(30, 30, 220)),
                                tb::Shape::disk({230.0, 140.0}, 35.0, cv::Scalar(40, 210, 40))});
  const cv::Mat frame = scene.render(0.0);
  sm::LogPolarSegmenter seg, reference;
  const sm::LogPolarBlob kept = seg.segment(frame, {90.0, 100.0});
  sm::LogPolarBlob owned;
  seg.segment(frame, {90.0, 100.0}, owned);
  const sm::LogPolarBlob& first = reference.segment(frame, {90.0, 100.0});
  const cv::Mat first_mask = first.mask.clone(), first_image = first.image.clone(), first_grid = first.logpolar.clone();
  sm::LogPolarSegmenter other;
  const sm::LogPolarBlob& second = other.segment(frame, {230.0, 140.0});
  ASSERT_LT(iou(first_mask, second.mask), 0.01) << "the two cuts must differ for the test to mean anything";

  seg.segment(frame, {230.0, 140.0});  // overwrites seg's own blob
  for (const sm::LogPolarBlob* b : {&kept, static_cast<const sm::LogPolarBlob*>(&owned)}) {
    EXPECT_EQ(cv::norm(b->mask, first_mask, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(b->image, first_image, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(b->logpolar, first_grid, cv::NORM_INF), 0.0);
    EXPECT_EQ(b->area, first.area);
    EXPECT_EQ(b->bbox, first.bbox);
  }
  EXPECT_EQ(cv::norm(seg.blob().mask, second.mask, cv::NORM_INF), 0.0);

  // The caller-owned overload reuses the caller's buffers: nothing allocated once they have
  // held blobs of the frame's size.
  seg.segment(frame, {230.0, 140.0}, owned);
  const std::size_t before = sm::test::allocation_count();
  for (int k = 0; k < 6; ++k) seg.segment(frame, k % 2 ? cv::Point2d(90.0, 100.0) : cv::Point2d(230.0, 140.0), owned);
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_EQ(cv::norm(owned.mask, first_mask, cv::NORM_INF), 0.0);
}

// The AVX2 sampler (avx2 and avx512 paths) against the 128-bit baseline: the same sampled
// grid and channels, bit for bit, on random frames (whole and ROI views, so steps with and
// without padding), grids whose θ rows are not a multiple of 8, both rectifications, and
// centres anywhere, including the frame's corners, where a row's 8-byte reads would pass the
// last byte of the frame. (The wide split kernels round their float sums differently (FMA):
// a near-tie of two channels or two splits may go the other way, so the blob itself is
// compared where the channel agrees, and must agree on most frames.)
TEST(LogPolarSegmenter, EveryPathSamplesTheSameGridBitForBit) {
  std::vector<sm::detail::RowSplitPath> wide;
  for (const auto p : {sm::detail::RowSplitPath::avx2, sm::detail::RowSplitPath::avx512}) {
    if (sm::detail::row_split_available(p)) wide.push_back(p);
  }
  if (wide.empty()) GTEST_SKIP() << "no AVX2 on this CPU: only the baseline path runs";
  const auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0.0);
  };
  cv::RNG rng(20261222);
  int compared = 0, same_channel = 0;
  for (int trial = 0; trial < 60; ++trial) {
    sm::LogPolarSegmenter::Params p;
    p.radius = rng.uniform(2.0, 150.0);
    p.rho_bins = rng.uniform(4, 80);
    p.theta_bins = rng.uniform(8, 140);
    p.smoothing = rng.uniform(0, p.theta_bins / 2);
    p.rectify = trial % 2 == 0;
    const cv::Size whole(rng.uniform(1, 400), rng.uniform(1, 300));
    cv::Mat big(whole, CV_8UC3);
    rng.fill(big, cv::RNG::UNIFORM, 0, 256);
    cv::circle(big, {whole.width / 2, whole.height / 2}, std::max(1, whole.width / 5), cv::Scalar(30, 40, 220), cv::FILLED);
    // A view that ends where the buffer ends (the last pixel is the buffer's last byte), or an
    // inner view whose rows are followed by more pixels.
    const int x0 = trial % 3 == 0 ? rng.uniform(0, whole.width) : 0;
    const int y0 = trial % 3 == 0 ? rng.uniform(0, whole.height) : 0;
    const cv::Mat frame = big(cv::Rect(x0, y0, whole.width - x0, whole.height - y0));
    const cv::Point2d corners[] = {{0.0, 0.0},
                                   {frame.cols - 1.0, frame.rows - 1.0},
                                   {frame.cols - 1.0, 0.0},
                                   {0.0, frame.rows - 1.0},
                                   {rng.uniform(0.0, frame.cols - 1.0), rng.uniform(0.0, frame.rows - 1.0)}};
    sm::LogPolarSegmenter base(p, sm::detail::RowSplitPath::baseline);
    for (const auto path : wide) {
      sm::LogPolarSegmenter fast(p, path);
      for (const cv::Point2d& c : corners) {
        const sm::LogPolarBlob& a = base.segment(frame, c);
        const sm::LogPolarBlob& b = fast.segment(frame, c);
        const std::string where = "trial " + std::to_string(trial) + " centre " + std::to_string(c.x) + "," + std::to_string(c.y);
        ASSERT_TRUE(same(a.logpolar, b.logpolar)) << where;
        ASSERT_EQ(a.valid_bins, b.valid_bins) << where;
        ++compared;
        if (a.channel != b.channel) continue;
        ++same_channel;
        ASSERT_TRUE(same(a.channel_logpolar, b.channel_logpolar)) << where;
        int rows_alike = 0;
        for (std::size_t j = 0; j < a.border_bins.size(); ++j) rows_alike += std::abs(a.border_bins[j] - b.border_bins[j]) <= 1;
        ASSERT_GE(rows_alike, static_cast<int>(a.border_bins.size()) - 2) << where;
      }
    }
  }
  EXPECT_EQ(compared, 60 * 5 * static_cast<int>(wide.size()));
  EXPECT_GE(same_channel, compared * 9 / 10);
}

TEST(LogPolarSegmenter, APathThisBuildOrCpuLacksThrows) {
  for (const auto p : {sm::detail::RowSplitPath::avx2, sm::detail::RowSplitPath::avx512}) {
    if (sm::detail::row_split_available(p)) continue;
    SM_EXPECT_INVALID(sm::LogPolarSegmenter(sm::LogPolarSegmenter::Params{}, p), "LogPolarSegmenter", "path");
  }
  EXPECT_NO_THROW(sm::LogPolarSegmenter(sm::LogPolarSegmenter::Params{}, sm::detail::RowSplitPath::baseline));
}

// Each blob's mask and I_b are written over the last blob's, whose pixels outside the new one
// are cleared: along a run of moving centres and changing frames, every blob equals the blob
// a fresh segmenter finds on the same frame and centre.
TEST(LogPolarSegmenter, EachBlobOverwritesTheLastExactly) {
  cv::RNG rng(7);
  sm::LogPolarSegmenter seg;
  for (int k = 0; k < 40; ++k) {
    const cv::Point2d c(rng.uniform(20.0, 300.0), rng.uniform(20.0, 220.0));
    const double radius = rng.uniform(8.0, 60.0);
    const tb::MovingShapes scene({320, 240}, static_cast<std::uint64_t>(k % 3 + 1),
                                 {tb::Shape::disk(c, radius, cv::Scalar(30, 30 + 5 * k, 220))});
    const cv::Mat frame = scene.render(0.0);
    const cv::Point2d at = k % 4 == 0 ? cv::Point2d(rng.uniform(0.0, 319.0), rng.uniform(0.0, 239.0)) : c;
    const sm::LogPolarBlob& blob = seg.segment(frame, at);
    sm::LogPolarSegmenter fresh;
    const sm::LogPolarBlob& want = fresh.segment(frame, at);
    ASSERT_EQ(cv::norm(blob.mask, want.mask, cv::NORM_INF), 0.0) << k;
    ASSERT_EQ(blob.bbox, want.bbox) << k;
    ASSERT_EQ(blob.image.size(), want.image.size()) << k;
    if (!want.image.empty()) {
      ASSERT_EQ(cv::norm(blob.image, want.image, cv::NORM_INF), 0.0) << k;
    }
  }
}
