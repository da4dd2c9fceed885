// The per-frame calls of the bayes module allocate nothing: blob features of a mask (and from
// runs), topology, anticipation features, discretisation into a caller's vector, posterior and
// select() over a block of a preallocated candidate matrix. Counted by the heap-allocation
// counter of tests/support.
#include "allocation_counter.hpp"

#include <sensorimotor/bayes.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <array>
#include <vector>

namespace sm = sensorimotor;

TEST(BayesAllocation, PerFrameCallsAllocateNothing) {
  cv::Mat frame(240, 320, CV_8UC1, cv::Scalar(0));
  cv::ellipse(frame, cv::Point(100, 120), cv::Size(30, 50), 10.0, 0, 360, cv::Scalar(255), cv::FILLED);
  const cv::Rect roi(60, 60, 90, 130);
  const sm::Discretizer discretizer({{0.0, 0.1, 0.3}, {0.0, 0.2, 0.5}, {0.0, 0.05, 0.2}, {0.0, 0.1, 0.3}, {2.0, 3.0, 4.0}});
  sm::NaiveBayesNet net({3, 3, 3, 3, 3});
  Eigen::MatrixXd o(2, 3);
  o << 0.2, 0.3, 0.5, 0.6, 0.3, 0.1;
  for (std::size_t i = 0; i < 5; ++i) net.set_o_given_b(i, o);
  std::array<sm::BlobFeatures, 4> blobs;
  Eigen::MatrixXi candidates = Eigen::MatrixXi::Zero(16, 5);
  Eigen::VectorXd posteriors(16);
  Eigen::VectorXi levels(5);
  Eigen::Matrix<double, 5, 1> f;
  sm::Expectation e;
  sm::BlobCue cue;
  double sink = 0.0;

  const std::size_t before = sm::test::allocation_count();
  for (int k = 0; k < 50; ++k) {
    blobs[0] = sm::blob_features(frame);
    blobs[1] = sm::blob_features(frame(roi), Eigen::Vector2d(0.1, 0.2), roi.tl());
    sm::BlobMoments m;
    for (int y = 10; y < 30; ++y) m.add_run(y, 200 + k % 3, 230);
    sm::BoxExtents box(m.orientation());
    for (int y = 10; y < 30; ++y) box.add_run(y, 200 + k % 3, 230);
    blobs[2] = sm::blob_features(m, box.box());
    blobs[3] = blobs[2];
    blobs[3].centroid.x += 40.0;
    sm::assign_topology(blobs.data(), blobs.size());
    e.last = blobs[0];
    for (std::size_t b = 0; b < blobs.size(); ++b) {
      cue.ego = Eigen::Vector3d(1.0, 0.01 * static_cast<double>(b), 0.3);
      f = sm::anticipation_features(blobs[b], cue, e);
      discretizer.discretize(f, levels);
      candidates.row(static_cast<Eigen::Index>(b)) = levels.transpose();
    }
    const std::optional<sm::Selection> s = net.select(candidates.topRows(4), posteriors.head(4));
    sink += s ? s->p_d : 0.0;
    sink += net.posterior(levels).value_or(0.0);
  }
  EXPECT_EQ(sm::test::allocation_count() - before, 0u);
  EXPECT_GT(sink, 0.0);
}
