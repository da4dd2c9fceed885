#include <sensorimotor/core/deep_mat.hpp>

#include <gtest/gtest.h>

namespace sm = sensorimotor;

namespace {

cv::Mat ramp(int rows, int cols, int type = CV_8UC1) {
  cv::Mat m(rows, cols, type);
  for (int i = 0; i < static_cast<int>(m.total() * m.elemSize()); ++i) m.data[i] = static_cast<uchar>(i * 7 + 3);
  return m;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

struct Result {  // what a library result looks like: plain members, default copy
  sm::DeepMat mask;
  int area = 0;
};

}  // namespace

TEST(DeepMat, CopyConstructionOwnsItsPixels) {
  sm::DeepMat a = ramp(6, 9);
  const sm::DeepMat b = a;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_NE(a.data, b.data);
  EXPECT_TRUE(same_pixels(a, b));
  a.setTo(cv::Scalar::all(0));
  EXPECT_TRUE(same_pixels(b, ramp(6, 9)));
}

TEST(DeepMat, CopyOfAViewIsCompactAndHoldsOnlyTheView) {
  const cv::Mat full = ramp(20, 30, CV_8UC3);
  const sm::DeepMat view = full(cv::Rect(4, 5, 7, 3));  // shares, as cv::Mat
  EXPECT_EQ(view.data, full.ptr(5, 4));
  const sm::DeepMat copy = view;
  EXPECT_TRUE(copy.isContinuous());
  EXPECT_EQ(copy.size(), cv::Size(7, 3));
  EXPECT_TRUE(same_pixels(copy, full(cv::Rect(4, 5, 7, 3))));
}

TEST(DeepMat, MadeOrAssignedFromACvMatSharesLikeCvMat) {
  cv::Mat m = ramp(4, 4);
  sm::DeepMat d = m;
  EXPECT_EQ(d.data, m.data);
  sm::DeepMat e;
  e = m;
  EXPECT_EQ(e.data, m.data);
  cv::Mat back = d;  // a cv::Mat copy of a DeepMat is a cv::Mat copy: shared
  EXPECT_EQ(back.data, m.data);
}

TEST(DeepMat, StructsHoldingItCopyDeeply) {
  Result r;
  r.mask = ramp(8, 8);
  r.area = 64;
  Result kept = r;
  r.mask.setTo(cv::Scalar::all(255));
  EXPECT_EQ(kept.area, 64);
  EXPECT_TRUE(same_pixels(kept.mask, ramp(8, 8)));
  Result assigned;
  assigned = r;
  r.mask.setTo(cv::Scalar::all(1));
  EXPECT_EQ(cv::countNonZero(assigned.mask == 255), 64);
}

TEST(DeepMat, AssignmentReusesAnOwnedBufferThatIsLargeEnough) {
  sm::DeepMat kept = sm::DeepMat(ramp(10, 12));  // sole owner of a 12x10 buffer
  const uchar* buffer = kept.datastart;
  const sm::DeepMat small = ramp(4, 5);
  kept = small;
  EXPECT_EQ(kept.datastart, buffer) << "written into its own buffer";
  EXPECT_EQ(kept.size(), cv::Size(5, 4));
  EXPECT_TRUE(same_pixels(kept, small));
  const sm::DeepMat medium = ramp(10, 12);  // back to the full size: still the same buffer
  kept = medium;
  EXPECT_EQ(kept.datastart, buffer);
  EXPECT_TRUE(same_pixels(kept, medium));
  const sm::DeepMat larger = ramp(11, 12);
  kept = larger;
  EXPECT_NE(kept.datastart, buffer) << "too small: a new buffer";
  EXPECT_TRUE(same_pixels(kept, larger));
}

TEST(DeepMat, AssignmentNeverWritesABufferSomethingElseReferences) {
  sm::DeepMat kept = sm::DeepMat(ramp(6, 6));
  const cv::Mat alias = kept;  // someone else holds the pixels
  const cv::Mat before = alias.clone();
  const sm::DeepMat other = sm::DeepMat(cv::Mat(6, 6, CV_8UC1, cv::Scalar::all(9)));
  kept = other;
  EXPECT_TRUE(same_pixels(alias, before));
  EXPECT_NE(kept.data, alias.data);
  EXPECT_TRUE(same_pixels(kept, other));
  // A DeepMat over caller-owned memory (no allocation of OpenCV's) is never written either.
  uchar storage[16] = {};
  sm::DeepMat external = cv::Mat(4, 4, CV_8UC1, storage);
  external = sm::DeepMat(ramp(4, 4));
  EXPECT_NE(external.data, storage);
  EXPECT_EQ(storage[5], 0);
}

TEST(DeepMat, AssignmentOfAnotherTypeOrOfEmptyOrOfItself) {
  sm::DeepMat kept = sm::DeepMat(ramp(6, 6));
  const sm::DeepMat colour = ramp(3, 3, CV_8UC3);
  kept = colour;
  EXPECT_EQ(kept.type(), CV_8UC3);
  EXPECT_TRUE(same_pixels(kept, colour));
  const sm::DeepMat& self = kept;
  kept = self;
  EXPECT_TRUE(same_pixels(kept, colour));
  kept = sm::DeepMat();
  EXPECT_TRUE(kept.empty());
}

TEST(DeepMat, MovesTransferTheBuffer) {
  sm::DeepMat a = sm::DeepMat(ramp(5, 5));
  const uchar* p = a.data;
  sm::DeepMat b = std::move(a);
  EXPECT_EQ(b.data, p);
  sm::DeepMat c;
  c = std::move(b);
  EXPECT_EQ(c.data, p);
}
