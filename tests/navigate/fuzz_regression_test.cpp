// Regression tests of what tests/fuzz found in the navigate module (docs/fuzzing.md).

#include <sensorimotor/navigate/mapper.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <limits>

namespace sm = sensorimotor;
namespace nav = sensorimotor::navigate;

namespace {

sm::egomotion::UnifiedCamera small_camera() {
  sm::egomotion::UnifiedCamera::Params cp;
  cp.cx = cp.cy = 20.0;
  cp.fx = cp.fy = 10.0;
  cp.ring_inner = 2.0;
  cp.ring_outer = 18.0;
  return sm::egomotion::UnifiedCamera(cp);
}

cv::Mat texture(cv::Size size) {
  cv::Mat m(size, CV_8UC1);
  cv::randu(m, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(), 2.0);
  return m;
}

}  // namespace

// fuzz_mapper (finding 60): EgomotionSampler::observe reported its tracker's and to_sphere's
// rejections in their names: a first frame smaller than the flow window + 2 px was accepted and
// the second threw "FlowTracker::track: prev must be between 23 and 16384 px a side"; stamps
// −DBL_MAX then DBL_MAX gave "to_sphere: dt must be > 0 and finite, got inf"; stamps 1e-320 s
// apart gave "EgomotionEstimator::estimate: velocities must be finite".
TEST(FuzzRegression, EgomotionSamplerRefusesTinyFramesAndStampStepsInItsOwnName) {
  const sm::egomotion::UnifiedCamera camera = small_camera();
  {
    nav::EgomotionSampler sampler(camera, nav::EgomotionSampler::Params{});  // window 21: at least 23 px
    SM_EXPECT_INVALID((void)sampler.observe({sm::DeepMat(texture(cv::Size(10, 10))), 0.0}), "EgomotionSampler::observe", "frame.image");
  }
  nav::EgomotionSampler::Params p;
  p.flow.window = 7;
  p.flow.grid_step = 3;
  const cv::Mat a = texture(cv::Size(40, 40));
  {
    nav::EgomotionSampler sampler(camera, p);
    (void)sampler.observe({sm::DeepMat(a), -std::numeric_limits<double>::max()});
    SM_EXPECT_INVALID((void)sampler.observe({sm::DeepMat(a), std::numeric_limits<double>::max()}), "EgomotionSampler::observe",
                      "frame.stamp");
  }
  {
    nav::EgomotionSampler sampler(camera, p);
    (void)sampler.observe({sm::DeepMat(a), 0.0});
    SM_EXPECT_INVALID((void)sampler.observe({sm::DeepMat(a), 1e-320}), "EgomotionSampler::observe", "frame.stamp");
    EXPECT_NO_THROW((void)sampler.observe({sm::DeepMat(a), 1e-9}));  // the smallest step accepted
  }
}
