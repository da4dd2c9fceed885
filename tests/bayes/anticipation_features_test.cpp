// Anticipation features of 002 Table 2 against hand-computed values: the weighted ego-space
// distance (with azimuth wrap-around), the area against the inverse-square prediction, aspect
// and neck differences, the agreeing topology bits; bad input.
#include <sensorimotor/bayes/anticipation_features.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sm = sensorimotor;

namespace {

constexpr double kPi = 3.14159265358979323846;

sm::BlobFeatures blob(double area, double aspect, std::uint8_t topology) {
  sm::BlobFeatures f;
  f.area = area;
  f.aspect = aspect;
  f.topology = topology;
  return f;
}

}  // namespace

TEST(AnticipationFeatures, EachFeatureMatchesItsFormula) {
  sm::Expectation e;
  e.last = blob(400.0, 0.5, sm::topology_left | sm::topology_right);
  e.predicted = {0.8, 0.1, 0.3};
  e.last_distance = 1.0;
  e.displacement_rho = -0.2;  // the object should now be 0.8 m away: area × (1 / 0.8)² = 625
  e.predicted_neck = {0.2, 0.05};
  sm::BlobCue cue;
  cue.ego = {1.0, 0.13, 0.26};
  cue.centring_neck = {0.23, 0.01};
  const sm::BlobFeatures now = blob(500.0, 0.56, sm::topology_left);
  sm::AnticipationParams p;
  p.sigma = {0.5, 2.0, 3.0};
  const sm::AnticipationVector f = sm::anticipation_features(now, cue, e, p);
  EXPECT_NEAR(f[0], std::sqrt(std::pow(0.5 * 0.2, 2) + std::pow(2.0 * 0.03, 2) + std::pow(3.0 * -0.04, 2)), 1e-12);
  EXPECT_NEAR(f[1], std::abs(1.0 - 500.0 / 625.0), 1e-12);
  EXPECT_NEAR(f[2], 0.06, 1e-12);
  EXPECT_NEAR(f[3], std::hypot(0.03, -0.04), 1e-12);
  EXPECT_EQ(f[4], 3.0);  // left, up, down agree; right differs

  // The blob exactly as anticipated: every difference 0, every bit agrees.
  sm::BlobCue same;
  same.ego = e.predicted;
  same.centring_neck = e.predicted_neck;
  const sm::AnticipationVector g = sm::anticipation_features(blob(625.0, 0.5, e.last.topology), same, e);
  EXPECT_NEAR(g[0], 0.0, 1e-15);
  EXPECT_NEAR(g[1], 0.0, 1e-15);
  EXPECT_EQ(g[2], 0.0);
  EXPECT_EQ(g[3], 0.0);
  EXPECT_EQ(g[4], 4.0);
  // Left and up against left and right: left and down agree. The complement: no bit agrees.
  EXPECT_EQ(sm::anticipation_features(blob(625.0, 0.5, sm::topology_left | sm::topology_up), same, e)[4], 2.0);
  EXPECT_EQ(sm::anticipation_features(blob(625.0, 0.5, 0x0F & ~e.last.topology), same, e)[4], 0.0);
}

TEST(AnticipationFeatures, AzimuthDifferenceWrapsAround) {
  sm::Expectation e;
  e.last = blob(100.0, 1.0, 0);
  e.predicted = {1.0, kPi - 0.01, 0.0};
  sm::BlobCue cue;
  cue.ego = {1.0, -kPi + 0.02, 0.0};
  EXPECT_NEAR(sm::anticipation_features(blob(100.0, 1.0, 0), cue, e)[0], 0.03, 1e-12);
}

TEST(AnticipationFeatures, BadInputThrows) {
  sm::Expectation e;
  e.last = blob(100.0, 1.0, 0);
  const sm::BlobFeatures b = blob(100.0, 1.0, 0);
  sm::BlobCue cue;
  sm::Expectation bad = e;
  bad.last_distance = 0.0;
  SM_EXPECT_INVALID(sm::anticipation_features(b, cue, bad), "anticipation_features", "expectation.last_distance");
  bad = e;
  bad.displacement_rho = -1.0;
  SM_EXPECT_INVALID(sm::anticipation_features(b, cue, bad), "anticipation_features", "expectation.displacement_rho");
  bad = e;
  bad.last.area = 0.0;
  SM_EXPECT_INVALID(sm::anticipation_features(b, cue, bad), "anticipation_features", "expectation.last.area");
  bad = e;
  bad.predicted[2] = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID(sm::anticipation_features(b, cue, bad), "anticipation_features", "expectation.predicted");
  sm::BlobCue nan_cue;
  nan_cue.centring_neck[0] = std::numeric_limits<double>::infinity();
  SM_EXPECT_INVALID(sm::anticipation_features(b, nan_cue, e), "anticipation_features", "cue.centring_neck");
  sm::AnticipationParams p;
  p.sigma[1] = -1.0;
  SM_EXPECT_INVALID(sm::anticipation_features(b, cue, e, p), "AnticipationParams::validate", "sigma");
  sm::BlobCue huge;
  huge.ego = {1e308, 0.0, -1e308};
  sm::Expectation far = e;
  far.predicted = {-1e308, 0.0, 1e308};
  SM_EXPECT_INVALID(sm::anticipation_features(b, huge, far), "anticipation_features", "finite features");
}
