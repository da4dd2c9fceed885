// to_sphere and EgomotionEstimator::estimate (general and planar) allocate nothing once
// warm, by the heap-allocation counter of tests/support.
#include "allocation_counter.hpp"

#include <sensorimotor/egomotion/egomotion_estimator.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace ego = sensorimotor::egomotion;

TEST(Allocation, ToSphereAndEstimateAllocateNothingOnceWarm) {
  const ego::UnifiedCamera camera;
  std::vector<cv::Point2f> points, flows;
  for (int k = 0; k < 1000; ++k) {
    const double a = 0.00628 * k * 7.0, r = 25.0 + 120.0 * ((k * 37) % 1000) / 1000.0;
    points.emplace_back(static_cast<float>(159.5 + r * std::cos(a)), static_cast<float>(159.5 + r * std::sin(a)));
    // The flow of a forward move plus a turn, roughly: radial plus tangential.
    flows.emplace_back(static_cast<float>(0.5 * std::sin(a) + 0.02 * r * std::sin(a)), static_cast<float>(1.0 - 0.02 * r * std::cos(a)));
  }
  for (auto mode : {ego::EgomotionEstimator::Mode::general, ego::EgomotionEstimator::Mode::planar}) {
    ego::EgomotionEstimator::Params p;
    p.mode = mode;
    ego::EgomotionEstimator estimator(p);
    ego::SphereFlow sphere;
    ego::Egomotion result;
    ego::to_sphere(camera, points, flows, sphere);
    estimator.estimate(sphere, result);  // warm
    const std::size_t before = sensorimotor::test::allocation_count();
    double checksum = 0.0;
    for (int k = 0; k < 20; ++k) {
      flows[static_cast<std::size_t>(k)].x += 0.01f;
      ego::to_sphere(camera, points, flows, sphere);
      const ego::Egomotion& r = estimator.estimate(sphere);
      estimator.estimate(sphere, result);
      checksum += r.Omega.z() + result.Omega.z();
    }
    EXPECT_EQ(sensorimotor::test::allocation_count() - before, 0U) << "mode " << static_cast<int>(mode);
    EXPECT_TRUE(std::isfinite(checksum));
  }
}
