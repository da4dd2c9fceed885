#include "allocation_counter.hpp"

#include <sensorimotor/memory.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace sm = sensorimotor;

namespace {

// A record with random postures and a random crop of random size; its blob is an ellipse.
sm::VisuomotorRecord random_record(std::mt19937_64& rng, Eigen::Index head, Eigen::Index arm, double time_s) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> side(3, 40);
  sm::VisuomotorRecord r;
  r.salient_point = {160 + 150 * unit(rng), 120 + 110 * unit(rng)};
  r.salient_speed = 50 + 40 * unit(rng);
  const int w = side(rng), h = side(rng);
  r.body_image.create(h, w, CV_8UC3);
  cv::randu(r.body_image, 0, 256);
  r.body_mask = cv::Mat::zeros(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5) / w - 0.5, v = (y + 0.5) / h - 0.5;
      if (u * u + v * v < 0.25) r.body_mask.at<std::uint8_t>(y, x) = 255;
    }
  }
  r.crop_offset = {-w / 2, -h / 2};
  r.head_posture = Eigen::VectorXd(head);
  r.arm_posture = Eigen::VectorXd(arm);
  for (Eigen::Index i = 0; i < head; ++i) r.head_posture[i] = unit(rng);
  for (Eigen::Index i = 0; i < arm; ++i) r.arm_posture[i] = unit(rng);
  r.arm_speed = 1 + unit(rng);
  r.time_s = time_s;
  r.correlation = 0.9 + 0.1 * unit(rng);
  return r;
}

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  return a.empty() || cv::norm(a, b, cv::NORM_INF) == 0.0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// Bit-for-bit equality of two records (doubles compared as bytes: 0.0 vs -0.0 differ).
void expect_same_record(const sm::VisuomotorRecord& a, const sm::VisuomotorRecord& b) {
  EXPECT_TRUE(same_bits(a.salient_point.x, b.salient_point.x) && same_bits(a.salient_point.y, b.salient_point.y));
  EXPECT_TRUE(same_bits(a.salient_speed, b.salient_speed));
  EXPECT_TRUE(same_bits(a.head_posture, b.head_posture));
  EXPECT_TRUE(same_bits(a.arm_posture, b.arm_posture));
  EXPECT_TRUE(same_bits(a.arm_speed, b.arm_speed) && same_bits(a.time_s, b.time_s));
  EXPECT_TRUE(same_bits(a.correlation, b.correlation));
  EXPECT_EQ(a.salient_point, b.salient_point);
  EXPECT_EQ(a.salient_speed, b.salient_speed);
  EXPECT_TRUE(same_image(a.body_image, b.body_image));
  EXPECT_TRUE(same_image(a.body_mask, b.body_mask));
  EXPECT_EQ(a.crop_offset, b.crop_offset);
  EXPECT_EQ(a.head_posture, b.head_posture);
  EXPECT_EQ(a.arm_posture, b.arm_posture);
  EXPECT_EQ(a.arm_speed, b.arm_speed);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.correlation, b.correlation);
}

sm::VisuomotorRecord deep_copy(const sm::VisuomotorRecord& r) {
  sm::VisuomotorRecord c = r;
  c.body_image = r.body_image.clone();
  c.body_mask = r.body_mask.clone();
  return c;
}

// Brute force: index (0 = oldest) of the minimum Euclidean distance over `records`, the
// newest among equal distances.
template <typename Distance>
std::optional<std::size_t> brute_nearest(const std::deque<sm::VisuomotorRecord>& records, Distance distance) {
  std::optional<std::size_t> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const double d = distance(records[i]);
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sensorimotor_memory_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

}  // namespace

TEST(VisuomotorMemory, Defaults) {
  const sm::VisuomotorMemory::Params p;
  EXPECT_EQ(p.capacity, 100u);
  EXPECT_EQ(p.head_joints, 6);
  EXPECT_EQ(p.arm_joints, 7);
  sm::VisuomotorMemory m;
  EXPECT_EQ(m.capacity(), 100u);
  EXPECT_EQ(m.size(), 0u);
  EXPECT_TRUE(m.empty());
}

TEST(VisuomotorMemory, EmptyMemoryAnswersNothing) {
  const sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{5, 2, 3});
  const Eigen::VectorXd qh = Eigen::VectorXd::Zero(2), qa = Eigen::VectorXd::Zero(3);
  EXPECT_FALSE(m.nearest_head(qh).has_value());
  EXPECT_FALSE(m.nearest_posture(qh, qa).has_value());
  EXPECT_FALSE(m.nearest_arm(qa).has_value());
  EXPECT_FALSE(m.anticipate_compensated(qh, qa, Eigen::MatrixXd::Zero(2, 2), {320, 240}).has_value());
  EXPECT_FALSE(m.recall_arm(qh).has_value());
  EXPECT_FALSE(m.anticipate(qh, qa, {320, 240}).has_value());
  sm::Anticipation out;
  out.record_index = 77;
  EXPECT_FALSE(m.anticipate(qh, qa, {320, 240}, out));
  EXPECT_EQ(out.record_index, 77u);
  EXPECT_TRUE(out.image.empty());
}

TEST(VisuomotorMemory, FifoForgetsTheOldestAndCopiesDeeply) {
  std::mt19937_64 rng(3);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{5, 2, 3});
  std::deque<sm::VisuomotorRecord> expected;
  for (int i = 0; i < 23; ++i) {
    sm::VisuomotorRecord r = random_record(rng, 2, 3, 0.1 * i);
    m.add(r);
    expected.push_back(deep_copy(r));
    if (expected.size() > 5) expected.pop_front();
    r.body_image.setTo(cv::Scalar::all(1));  // the memory holds its own copy
    r.head_posture.setZero();
    ASSERT_EQ(m.size(), expected.size());
    EXPECT_EQ(m.full(), i >= 4);
    for (std::size_t k = 0; k < expected.size(); ++k) expect_same_record(m.record(k), expected[k]);
  }
  EXPECT_EQ(m.record(0).time_s, 0.1 * 18);
  EXPECT_EQ(m.record(4).time_s, 0.1 * 22);
  m.clear();
  EXPECT_EQ(m.size(), 0u);
  EXPECT_FALSE(m.recall_arm(Eigen::VectorXd::Zero(2)).has_value());
  const sm::VisuomotorRecord r = random_record(rng, 2, 3, 9.0);
  m.add(r);
  ASSERT_EQ(m.size(), 1u);
  expect_same_record(m.record(0), r);
}

TEST(VisuomotorMemory, SlotsReuseTheirImageStorage) {
  // Once a slot has held a crop, smaller (or equal) crops are copied into the same buffer.
  std::mt19937_64 rng(6);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{3, 1, 1});
  const auto sized = [&](int w, int h, double t) {
    sm::VisuomotorRecord r = random_record(rng, 1, 1, t);
    r.body_image = cv::Mat(h, w, CV_8UC3, cv::Scalar::all(t));
    r.body_mask = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
    return r;
  };
  std::vector<const std::uint8_t*> images, masks;
  for (int i = 0; i < 3; ++i) m.add(sized(40, 30, i));
  for (int i = 0; i < 3; ++i) {
    images.push_back(m.record(i).body_image.datastart);
    masks.push_back(m.record(i).body_mask.datastart);
  }
  for (int i = 0; i < 3; ++i) {
    const sm::VisuomotorRecord r = sized(12 + 9 * i, 30 - 7 * i, 10 + i);
    m.add(r);
    expect_same_record(m.record(2), r);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(m.record(i).body_image.datastart, images[i]);
    EXPECT_EQ(m.record(i).body_mask.datastart, masks[i]);
  }
}

TEST(VisuomotorMemory, ReAddingItsOwnRecordIsSafe) {
  // add(record(0)) on a full memory overwrites the very slot the argument views.
  std::mt19937_64 rng(12);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{3, 2, 2});
  for (int i = 0; i < 3; ++i) m.add(random_record(rng, 2, 2, i));
  const sm::VisuomotorRecord oldest = deep_copy(m.record(0));
  const sm::VisuomotorRecord second = deep_copy(m.record(1));
  m.add(m.record(0));
  ASSERT_EQ(m.size(), 3u);
  expect_same_record(m.record(2), oldest);
  expect_same_record(m.record(0), second);
  const sm::VisuomotorRecord third = deep_copy(m.record(1));
  m.add(m.record(1));  // a view of another slot: (second, third, oldest) → (third, oldest, third)
  expect_same_record(m.record(0), third);
  expect_same_record(m.record(1), oldest);
  expect_same_record(m.record(2), third);
}

TEST(VisuomotorMemory, CopiesAreIndependent) {
  std::mt19937_64 rng(4);
  sm::VisuomotorMemory a(sm::VisuomotorMemory::Params{3, 1, 1});
  for (int i = 0; i < 3; ++i) a.add(random_record(rng, 1, 1, i));
  const sm::VisuomotorRecord first = deep_copy(a.record(0));
  sm::VisuomotorMemory b(a);
  sm::VisuomotorMemory c(sm::VisuomotorMemory::Params{1, 1, 1});
  c = a;
  for (int i = 0; i < 3; ++i) a.add(random_record(rng, 1, 1, 10 + i));  // overwrites every slot of a
  expect_same_record(b.record(0), first);
  expect_same_record(c.record(0), first);
  EXPECT_NE(a.record(0).time_s, first.time_s);
  sm::VisuomotorMemory d(std::move(b));
  expect_same_record(d.record(0), first);
}

TEST(VisuomotorMemory, RecallAndNearestMatchBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Index nh = 3, na = 4;
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{50, nh, na});
  std::deque<sm::VisuomotorRecord> kept;
  for (int i = 0; i < 137; ++i) {
    sm::VisuomotorRecord r = random_record(rng, nh, na, i);
    m.add(r);
    kept.push_back(deep_copy(r));
    if (kept.size() > 50) kept.pop_front();
    for (int q = 0; q < 10; ++q) {
      Eigen::VectorXd qh(nh), qa(na);
      for (Eigen::Index j = 0; j < nh; ++j) qh[j] = 1.2 * unit(rng);
      for (Eigen::Index j = 0; j < na; ++j) qa[j] = 1.2 * unit(rng);
      const auto want_head = brute_nearest(kept, [&](const sm::VisuomotorRecord& k) {
        double s = 0;
        for (Eigen::Index j = 0; j < nh; ++j) s += (qh[j] - k.head_posture[j]) * (qh[j] - k.head_posture[j]);
        return std::sqrt(s);  // eq. (17)
      });
      const auto want_posture = brute_nearest(kept, [&](const sm::VisuomotorRecord& k) {
        double s = 0;
        for (Eigen::Index j = 0; j < nh; ++j) s += (qh[j] - k.head_posture[j]) * (qh[j] - k.head_posture[j]);
        for (Eigen::Index j = 0; j < na; ++j) s += (qa[j] - k.arm_posture[j]) * (qa[j] - k.arm_posture[j]);
        return std::sqrt(s);  // eq. (20)
      });
      const auto want_arm = brute_nearest(kept, [&](const sm::VisuomotorRecord& k) {
        double s = 0;
        for (Eigen::Index j = 0; j < na; ++j) s += (qa[j] - k.arm_posture[j]) * (qa[j] - k.arm_posture[j]);
        return std::sqrt(s);
      });
      ASSERT_EQ(m.nearest_arm(qa), want_arm);
      ASSERT_EQ(m.nearest_head(qh), want_head);
      ASSERT_EQ(m.nearest_posture(qh, qa), want_posture);
      const std::optional<Eigen::VectorXd> arm = m.recall_arm(qh);
      ASSERT_TRUE(arm.has_value());
      EXPECT_EQ(*arm, kept[*want_head].arm_posture);  // eq. (15)
    }
  }
}

TEST(VisuomotorMemory, TiesGoToTheNewestRecord) {
  std::mt19937_64 rng(5);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{4, 2, 2});
  // Six records over a capacity of four: the ring has wrapped, so ties cross its seam.
  for (int i = 0; i < 6; ++i) {
    sm::VisuomotorRecord r = random_record(rng, 2, 2, i);
    r.head_posture << 0.5, 0.5;
    r.arm_posture << (i % 2 == 0 ? 0.1 : -0.1), 0.0;
    m.add(r);
  }
  const Eigen::Vector2d qh(0.5, 0.5);
  EXPECT_EQ(m.nearest_head(qh), std::optional<std::size_t>(3));
  EXPECT_EQ(m.nearest_posture(qh, Eigen::Vector2d(0.1, 0.0)), std::optional<std::size_t>(2));  // record 4 of 6
  EXPECT_EQ(m.nearest_posture(qh, Eigen::Vector2d(-0.1, 0.0)), std::optional<std::size_t>(3));
}

TEST(VisuomotorMemory, AnticipationMatchesBruteForcePaste) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const cv::Size frame(64, 48);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{30, 2, 2});
  std::deque<sm::VisuomotorRecord> kept;
  for (int i = 0; i < 30; ++i) {
    sm::VisuomotorRecord r = random_record(rng, 2, 2, i);
    // Points around and beyond the frame border: crops are clipped, some fall outside.
    r.salient_point = {-20 + 104 * (0.5 + 0.5 * unit(rng)), -20 + 88 * (0.5 + 0.5 * unit(rng))};
    r.crop_offset = {static_cast<int>(-r.body_image.cols * (0.5 + 0.5 * unit(rng))),
                     static_cast<int>(-r.body_image.rows * (0.5 + 0.5 * unit(rng)))};
    m.add(r);
    kept.push_back(deep_copy(r));
  }
  int clipped = 0, outside = 0;
  sm::Anticipation reused;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector2d qh(unit(rng), unit(rng)), qa(unit(rng), unit(rng));
    const auto k = brute_nearest(kept, [&](const sm::VisuomotorRecord& r) {
      return (Eigen::Vector4d(qh[0], qh[1], qa[0], qa[1]) -
              Eigen::Vector4d(r.head_posture[0], r.head_posture[1], r.arm_posture[0], r.arm_posture[1]))
          .norm();  // eq. (20)
    });
    const sm::VisuomotorRecord& r = kept[*k];
    // Expected frames, pixel by pixel.
    cv::Mat image = cv::Mat::zeros(frame, CV_8UC3), mask = cv::Mat::zeros(frame, CV_8UC1);
    const int x0 = static_cast<int>(std::lround(r.salient_point.x)) + r.crop_offset.x;
    const int y0 = static_cast<int>(std::lround(r.salient_point.y)) + r.crop_offset.y;
    int inside = 0;
    for (int y = 0; y < frame.height; ++y) {
      for (int x = 0; x < frame.width; ++x) {
        const int u = x - x0, v = y - y0;
        if (u < 0 || v < 0 || u >= r.body_image.cols || v >= r.body_image.rows) continue;
        ++inside;
        mask.at<std::uint8_t>(y, x) = r.body_mask.at<std::uint8_t>(v, u);
        if (r.body_mask.at<std::uint8_t>(v, u) != 0) {
          image.at<cv::Vec3b>(y, x) = r.body_image.at<cv::Vec3b>(v, u);
        }
      }
    }
    if (inside == 0) ++outside;
    if (inside > 0 && inside < r.body_image.cols * r.body_image.rows) ++clipped;
    const std::optional<sm::Anticipation> a = m.anticipate(qh, qa, frame);
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->record_index, *k);
    EXPECT_EQ(a->predicted_point, r.salient_point);  // eq. (18)
    EXPECT_TRUE(same_image(a->image, image));
    EXPECT_TRUE(same_image(a->mask, mask));
    ASSERT_TRUE(m.anticipate(qh, qa, frame, reused));
    EXPECT_TRUE(same_image(reused.image, image));
    EXPECT_TRUE(same_image(reused.mask, mask));
  }
  EXPECT_GT(clipped, 0);  // the cases the test means to cover did occur
  EXPECT_GT(outside, 0);
}

TEST(VisuomotorMemory, AnticipatedImageSitsWhereTheCropWasCut) {
  // A crop cut from a frame around X_s, pasted back for the record's own posture, reproduces
  // the blob pixels of that frame at their place.
  cv::Mat frame(240, 320, CV_8UC3);
  cv::randu(frame, 0, 256);
  const cv::Point2d xs(101.4, 77.6);
  const cv::Rect crop(cvRound(xs.x) - 12, cvRound(xs.y) - 9, 25, 19);
  sm::VisuomotorRecord r;
  r.salient_point = xs;
  r.body_image = frame(crop).clone();
  r.body_mask = cv::Mat(crop.size(), CV_8UC1, cv::Scalar(255));
  r.crop_offset = crop.tl() - cv::Point(cvRound(xs.x), cvRound(xs.y));
  r.head_posture = Eigen::VectorXd::Constant(2, 0.2);
  r.arm_posture = Eigen::VectorXd::Constant(3, -0.4);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{4, 2, 3});
  m.add(r);
  const auto a = m.anticipate(r.head_posture, r.arm_posture, frame.size());
  ASSERT_TRUE(a.has_value());
  EXPECT_TRUE(same_image(a->image(crop), frame(crop)));
  EXPECT_EQ(cv::countNonZero(a->mask), crop.area());
  EXPECT_EQ(cv::countNonZero(a->mask(crop)), crop.area());
}

TEST(VisuomotorMemory, SaveLoadRoundTripIsExact) {
  std::mt19937_64 rng(8);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{7, 3, 5});
  for (int i = 0; i < 11; ++i) {
    sm::VisuomotorRecord r = random_record(rng, 3, 5, 1.0 / 3.0 + i);
    if (i == 9) {  // awkward doubles
      r.head_posture << 0.1, -1e-300, 1.0 / 7.0;
      r.arm_posture << 5e-324, -0.0, 1e300, 123456789.123456789, -2.0 / 3.0;
      r.salient_point = {-1e7, 1e7};
      r.correlation = -1.0;
      r.time_s = 1e9 + 0.1;
    }
    m.add(r);
  }
  for (const std::string ext : {".yml", ".json", ".xml.gz"}) {
    const std::string path = temp_path("roundtrip" + ext);
    m.save(path);
    const sm::VisuomotorMemory l = sm::VisuomotorMemory::load(path);
    std::filesystem::remove(path);
    EXPECT_EQ(l.capacity(), m.capacity()) << ext;
    EXPECT_EQ(l.params().head_joints, 3);
    EXPECT_EQ(l.params().arm_joints, 5);
    ASSERT_EQ(l.size(), m.size()) << ext;
    for (std::size_t i = 0; i < m.size(); ++i) expect_same_record(l.record(i), m.record(i));
    // The awkward values survive bit for bit (expect_same_record compares bytes).
    EXPECT_FALSE(std::signbit(l.record(5).arm_posture[1])) << ext;  // -0.0 was stored as +0.0
    EXPECT_EQ(l.record(5).arm_posture[0], 5e-324) << ext;
    EXPECT_EQ(l.record(5).arm_posture[3], 123456789.123456789) << ext;
    EXPECT_EQ(l.record(5).head_posture[1], -1e-300) << ext;
  }
  // An empty memory round-trips too.
  const sm::VisuomotorMemory empty(sm::VisuomotorMemory::Params{2, 1, 1});
  const std::string path = temp_path("empty.yml");
  empty.save(path);
  const sm::VisuomotorMemory l = sm::VisuomotorMemory::load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(l.size(), 0u);
  EXPECT_EQ(l.capacity(), 2u);
}

TEST(VisuomotorMemory, LoadRejectsForeignFiles) {
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(temp_path("does_not_exist.yml")), "VisuomotorMemory::load", "path");
  const auto write = [](const std::string& path, int version, const char* format, int head_size) {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "format" << format << "version" << version << "capacity" << 3 << "head_joints" << 2 << "arm_joints" << 1;
    fs << "records" << "[" << "{";
    fs << "salient_point" << "[" << 1.0 << 2.0 << "]" << "salient_speed" << 1.0 << "crop_offset" << "[" << 0 << 0 << "]";
    fs << "head_posture" << cv::Mat(1, head_size, CV_64F, cv::Scalar(0.5)) << "arm_posture" << cv::Mat(1, 1, CV_64F, cv::Scalar(0.5));
    fs << "arm_speed" << 1.0 << "time_s" << 0.0 << "correlation" << 0.9;
    fs << "body_image" << cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(9)) << "body_mask" << cv::Mat(2, 2, CV_8UC1, cv::Scalar(255));
    fs << "}" << "]";
  };
  const std::string path = temp_path("foreign.yml");
  write(path, 1, "sensorimotor.VisuomotorMemory", 2);
  EXPECT_EQ(sm::VisuomotorMemory::load(path).size(), 1u);  // the hand-written file is valid
  write(path, 2, "sensorimotor.VisuomotorMemory", 2);
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "version must be 1, got 2");
  write(path, 1, "something.else", 2);
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "format");
  write(path, 1, "sensorimotor.VisuomotorMemory", 3);
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load", "records[0].head_posture",
                    "must have 2 elements");
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("%YAML:1.0\nformat: [unclosed\n", f);
    std::fclose(f);
  }
  SM_EXPECT_INVALID((void)sm::VisuomotorMemory::load(path), "VisuomotorMemory::load");
  std::filesystem::remove(path);
  const sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{2, 1, 1});
  SM_EXPECT_INVALID(m.save("/nonexistent_dir_sensorimotor/x.yml"), "VisuomotorMemory::save", "path");
}

TEST(VisuomotorMemory, BadInputThrows) {
  using P = sm::VisuomotorMemory::Params;
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{0, 2, 3}), "VisuomotorMemory::Params::validate", "capacity", "got 0");
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{5, 0, 3}), "VisuomotorMemory::Params::validate", "head_joints");
  SM_EXPECT_INVALID(sm::VisuomotorMemory(P{5, 2, -1}), "VisuomotorMemory::Params::validate", "arm_joints");

  std::mt19937_64 rng(1);
  sm::VisuomotorMemory m(P{5, 2, 3});
  const sm::VisuomotorRecord good = random_record(rng, 2, 3, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto bad = [&](auto mutate) {
    sm::VisuomotorRecord r = deep_copy(good);
    mutate(r);
    return r;
  };
  const char* add = "VisuomotorMemory::add";
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.head_posture = Eigen::VectorXd::Zero(3); })), add, "record.head_posture",
                    "must have 2 elements");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.arm_posture = Eigen::VectorXd::Zero(2); })), add, "record.arm_posture");
  SM_EXPECT_INVALID(m.add(bad([&](auto& r) { r.arm_posture[1] = nan; })), add, "record.arm_posture", "finite");
  SM_EXPECT_INVALID(m.add(bad([&](auto& r) { r.salient_point.x = nan; })), add, "record.salient_point.x");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.salient_point.y = 2e7; })), add, "record.salient_point.y");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.salient_speed = -1; })), add, "record.salient_speed");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.arm_speed = std::numeric_limits<double>::infinity(); })), add,
                    "record.arm_speed");
  SM_EXPECT_INVALID(m.add(bad([&](auto& r) { r.time_s = nan; })), add, "record.time_s");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.correlation = 1.5; })), add, "record.correlation");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.crop_offset.x = -20000000; })), add, "record.crop_offset.x");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.body_image = cv::Mat(); })), add, "record.body_image", "empty");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.body_image = cv::Mat(4, 4, CV_8UC1); })), add, "record.body_image",
                    "CV_8UC3");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.body_mask = cv::Mat(r.body_image.size(), CV_8UC3); })), add,
                    "record.body_mask", "CV_8UC1");
  SM_EXPECT_INVALID(m.add(bad([](auto& r) { r.body_mask = cv::Mat(1, 1, CV_8UC1); })), add, "record.body_mask",
                    "size");
  EXPECT_EQ(m.size(), 0u);  // nothing bad was stored
  m.add(good);

  SM_EXPECT_INVALID((void)m.record(1), "VisuomotorMemory::record", "i", "got 1");
  const Eigen::VectorXd h2 = Eigen::VectorXd::Zero(2), a3 = Eigen::VectorXd::Zero(3);
  const Eigen::VectorXd h1 = Eigen::VectorXd::Zero(1), hnan = Eigen::VectorXd::Constant(2, nan);
  SM_EXPECT_INVALID((void)m.nearest_head(h1), "VisuomotorMemory::nearest_head", "q_h", "must have 2 elements");
  SM_EXPECT_INVALID((void)m.nearest_head(hnan), "VisuomotorMemory::nearest_head", "q_h", "finite");
  SM_EXPECT_INVALID((void)m.nearest_posture(h2, h2), "VisuomotorMemory::nearest_posture", "q_a");
  SM_EXPECT_INVALID((void)m.nearest_posture(hnan, a3), "VisuomotorMemory::nearest_posture", "q_h");
  SM_EXPECT_INVALID((void)m.recall_arm(h1), "VisuomotorMemory::recall_arm", "q_h_command");
  SM_EXPECT_INVALID((void)m.anticipate(h1, a3, {320, 240}), "VisuomotorMemory::anticipate", "q_h_command");
  SM_EXPECT_INVALID((void)m.anticipate(h2, h2, {320, 240}), "VisuomotorMemory::anticipate", "q_a_command");
  SM_EXPECT_INVALID((void)m.anticipate(h2, a3, {0, 240}), "VisuomotorMemory::anticipate", "frame_size",
                    "must be positive", "0x240");
  sm::Anticipation out;
  SM_EXPECT_INVALID(m.anticipate(h2, a3, {320, -1}, out), "VisuomotorMemory::anticipate", "frame_size");
}

// Records whose X_s follows an exact linear law X = c + J q: the corrected anticipation must
// land on c + J q^c for a command none of them has (the closed form), while eq. (18) stays at
// the nearest record's X_s; with too few records both agree.
TEST(VisuomotorMemory, LinearAnticipationFollowsAnExactLinearLaw) {
  Eigen::Matrix<double, 2, 5> J;
  J << -400.0, 0.0, 120.0, 60.0, -30.0,  //
      0.0, 400.0, -80.0, 150.0, 20.0;
  const Eigen::Vector2d c(160.0, 120.0);
  std::mt19937_64 rng(21);
  sm::VisuomotorMemory m({40, 2, 3});
  for (int i = 0; i < 40; ++i) {
    sm::VisuomotorRecord r = random_record(rng, 2, 3, i);
    Eigen::VectorXd q(5);
    q << r.head_posture, r.arm_posture;
    q *= 0.3;
    r.head_posture = q.head(2);
    r.arm_posture = q.tail(3);
    const Eigen::Vector2d x = c + J * q;
    r.salient_point = {x.x(), x.y()};
    m.add(r);
  }
  Eigen::VectorXd q_h(2), q_a(3);
  q_h << 0.05, -0.12;
  q_a << 0.2, -0.1, 0.07;
  Eigen::VectorXd q(5);
  q << q_h, q_a;
  const Eigen::Vector2d expected = c + J * q;
  const auto linear = m.anticipate_linear(q_h, q_a, {320, 240});
  const auto nearest = m.anticipate(q_h, q_a, {320, 240});
  ASSERT_TRUE(linear && nearest);
  EXPECT_EQ(linear->record_index, nearest->record_index);
  EXPECT_NEAR(linear->predicted_point.x, expected.x(), 1e-6);
  EXPECT_NEAR(linear->predicted_point.y, expected.y(), 1e-6);
  EXPECT_GT(cv::norm(nearest->predicted_point - cv::Point2d(expected.x(), expected.y())), 1.0);
  // The crop is pasted at the corrected point: its mask's centre moves with it.
  const cv::Moments ml = cv::moments(linear->mask, true), mn = cv::moments(nearest->mask, true);
  ASSERT_GT(ml.m00, 0.0);
  ASSERT_GT(mn.m00, 0.0);
  const cv::Point2d shift = linear->predicted_point - nearest->predicted_point;
  EXPECT_NEAR(ml.m10 / ml.m00 - mn.m10 / mn.m00, shift.x, 1.5);
  EXPECT_NEAR(ml.m01 / ml.m00 - mn.m01 / mn.m00, shift.y, 1.5);

  sm::VisuomotorMemory few({10, 2, 3});
  for (int i = 0; i < 5; ++i) few.add(m.record(static_cast<std::size_t>(i)));  // 5 < n + 2 = 7
  EXPECT_EQ(few.anticipate_linear(q_h, q_a, {320, 240})->predicted_point, few.anticipate(q_h, q_a, {320, 240})->predicted_point);
  EXPECT_FALSE(sm::VisuomotorMemory({10, 2, 3}).anticipate_linear(q_h, q_a, {320, 240}).has_value());
  SM_EXPECT_INVALID((void)m.anticipate_linear(q_h, Eigen::VectorXd(2), {320, 240}), "VisuomotorMemory::anticipate", "q_a_command");
}

// A world where the head slides the view by J_h Δq_h and the arm moves its point by J_a Δq_a:
// with J_h given, the head-compensated fit is exact, the anchor is the arm-nearest record,
// and both the nearest record of eq. (19) and the plain linear fit miss.
TEST(VisuomotorMemory, CompensatedAnticipationFollowsAnExactLaw) {
  Eigen::MatrixXd J_h(2, 2), J_a(2, 3);
  J_h << -400.0, 0.0, 0.0, 400.0;
  J_a << 90.0, -60.0, 30.0, 150.0, 20.0, -45.0;
  const Eigen::Vector2d c(160.0, 120.0);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  sm::VisuomotorMemory m({60, 2, 3});
  std::deque<sm::VisuomotorRecord> kept;
  for (int i = 0; i < 75; ++i) {  // wraps the ring
    sm::VisuomotorRecord r = random_record(rng, 2, 3, i);
    r.head_posture *= 0.4;
    const Eigen::Vector2d x = c + J_h * r.head_posture + J_a * r.arm_posture;
    r.salient_point = {x.x(), x.y()};
    m.add(r);
    kept.push_back(deep_copy(r));
    if (kept.size() > 60) kept.pop_front();
  }
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q_h(2), q_a(3);
    q_h << 0.4 * unit(rng), 0.4 * unit(rng);
    q_a << unit(rng), unit(rng), unit(rng);
    const Eigen::Vector2d expected = c + J_h * q_h + J_a * q_a;
    const auto got = m.anticipate_compensated(q_h, q_a, J_h, {320, 240});
    ASSERT_TRUE(got);
    const auto want_k = brute_nearest(kept, [&](const sm::VisuomotorRecord& k) { return (q_a - k.arm_posture).norm(); });
    EXPECT_EQ(got->record_index, *want_k);
    EXPECT_NEAR(got->predicted_point.x, expected.x(), 1e-6);
    EXPECT_NEAR(got->predicted_point.y, expected.y(), 1e-6);
    const auto nearest = m.anticipate(q_h, q_a, {320, 240});
    EXPECT_GT(cv::norm(nearest->predicted_point - cv::Point2d(expected.x(), expected.y())), 1.0);
  }
  // A wrong head Jacobian is not silently corrected: the head part follows it.
  Eigen::VectorXd q_h(2), q_a(3);
  q_h << 0.1, -0.2;
  q_a << 0.3, 0.1, -0.5;
  const auto right = m.anticipate_compensated(q_h, q_a, J_h, {320, 240});
  const auto wrong = m.anticipate_compensated(q_h, q_a, Eigen::MatrixXd::Zero(2, 2), {320, 240});
  ASSERT_TRUE(right && wrong);
  EXPECT_GT(cv::norm(right->predicted_point - wrong->predicted_point), 10.0);
  // The crop is pasted at the predicted point: its mask's centre is there.
  const auto far = m.anticipate_compensated(q_h, q_a, J_h, {2000, 2000});
  const sm::VisuomotorRecord& k = m.record(far->record_index);
  const cv::Moments mm = cv::moments(far->mask, true), mk = cv::moments(k.body_mask, true);
  ASSERT_GT(mm.m00, 0.0);
  const cv::Point top_left(cvRound(far->predicted_point.x) + k.crop_offset.x, cvRound(far->predicted_point.y) + k.crop_offset.y);
  EXPECT_NEAR(mm.m10 / mm.m00, top_left.x + mk.m10 / mk.m00, 1e-9);
  EXPECT_NEAR(mm.m01 / mm.m00, top_left.y + mk.m01 / mk.m00, 1e-9);

  // Fewer than n_a + 2 records: the head part alone moves the arm-nearest record.
  sm::VisuomotorMemory few({10, 2, 3});
  for (int i = 0; i < 4; ++i) few.add(m.record(static_cast<std::size_t>(i)));
  const auto alone = few.anticipate_compensated(q_h, q_a, J_h, {320, 240});
  const sm::VisuomotorRecord& a = few.record(*few.nearest_arm(q_a));
  const Eigen::Vector2d moved = Eigen::Vector2d(a.salient_point.x, a.salient_point.y) + J_h * (q_h - a.head_posture);
  EXPECT_NEAR(alone->predicted_point.x, moved.x(), 1e-9);
  EXPECT_NEAR(alone->predicted_point.y, moved.y(), 1e-9);

  constexpr const char* f = "VisuomotorMemory::anticipate_compensated";
  SM_EXPECT_INVALID((void)m.anticipate_compensated(Eigen::VectorXd(3), q_a, J_h, {320, 240}), f, "q_h_command");
  SM_EXPECT_INVALID((void)m.anticipate_compensated(q_h, Eigen::VectorXd(2), J_h, {320, 240}), f, "q_a_command");
  SM_EXPECT_INVALID((void)m.anticipate_compensated(q_h, q_a, Eigen::MatrixXd::Zero(2, 3), {320, 240}), f, "J_x_qh", "2x2", "2x3");
  Eigen::MatrixXd bad = J_h;
  bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)m.anticipate_compensated(q_h, q_a, bad, {320, 240}), f, "J_x_qh", "finite");
  SM_EXPECT_INVALID((void)m.anticipate_compensated(q_h, q_a, J_h, {0, 240}), f, "frame_size");
  SM_EXPECT_INVALID((void)m.nearest_arm(Eigen::VectorXd(2)), "VisuomotorMemory::nearest_arm", "q_a");
}

// A record or an anticipation kept by copy, or written into caller-owned storage, survives
// the ring overwriting its slot (record images are DeepMat, not views of the slot buffers).
TEST(VisuomotorMemory, KeptRecordsSurviveTheRing) {
  std::mt19937_64 rng(21);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{2, 2, 2});
  const sm::VisuomotorRecord first = random_record(rng, 2, 2, 0.0);
  m.add(first);
  m.add(random_record(rng, 2, 2, 1.0));
  const sm::VisuomotorRecord kept = m.record(0);
  sm::VisuomotorRecord owned;
  m.record(0, owned);
  const sm::Anticipation anticipated = *m.anticipate(first.head_posture, first.arm_posture, {320, 240});
  sm::Anticipation reused;
  ASSERT_TRUE(m.anticipate(first.head_posture, first.arm_posture, {320, 240}, reused));
  const sm::Anticipation kept_anticipation = reused;
  const cv::Mat pasted = reused.image.clone();
  for (int i = 0; i < 2; ++i) m.add(random_record(rng, 2, 2, 2.0 + i));  // both slots overwritten
  ASSERT_NE(m.record(0).time_s, first.time_s);
  expect_same_record(kept, first);
  expect_same_record(owned, first);
  ASSERT_TRUE(m.anticipate(m.record(1).head_posture, m.record(1).arm_posture, {320, 240}, reused));
  EXPECT_TRUE(same_image(anticipated.image, pasted));
  EXPECT_TRUE(same_image(kept_anticipation.image, pasted));
  EXPECT_FALSE(same_image(reused.image, pasted)) << "the test needs a different second paste";
  SM_EXPECT_INVALID(m.record(2, owned), "VisuomotorMemory::record", "i");
  expect_same_record(owned, first);
}

// With the image buffers reserved, add() and recall_arm(q, out) allocate nothing.
TEST(VisuomotorMemory, ReservedAddAndRecallIntoAllocateNothing) {
  std::mt19937_64 rng(22);
  sm::VisuomotorMemory m(sm::VisuomotorMemory::Params{4, 2, 3});
  m.add(random_record(rng, 2, 3, 0.0));
  const sm::VisuomotorRecord before_reserve = deep_copy(m.record(0));
  m.reserve_images({40, 40});  // random_record crops are at most 40 x 40
  expect_same_record(m.record(0), before_reserve);  // a held record moves into the grown buffer
  std::vector<sm::VisuomotorRecord> records;
  for (int i = 0; i < 12; ++i) records.push_back(random_record(rng, 2, 3, 1.0 + i));
  Eigen::VectorXd arm(3);
  const Eigen::VectorXd head = Eigen::VectorXd::Zero(2);
  const std::size_t before = sm::test::allocation_count();
  for (const sm::VisuomotorRecord& r : records) {
    m.add(r);
    ASSERT_TRUE(m.recall_arm(head, arm));
  }
  EXPECT_EQ(sm::test::allocation_count(), before);
  EXPECT_EQ(arm, m.record(*m.nearest_head(head)).arm_posture);
  expect_same_record(m.record(3), records.back());
  SM_EXPECT_INVALID(m.reserve_images({0, 10}), "VisuomotorMemory::reserve_images", "max_crop");
  SM_EXPECT_INVALID(m.reserve_images({5000, 10}), "VisuomotorMemory::reserve_images", "max_crop");
}
