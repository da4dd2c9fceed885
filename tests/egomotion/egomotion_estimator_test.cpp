// The spherical motion field (003 eq. 4) against finite differences of a moving camera's
// rays, eq. (5) on it, and EgomotionEstimator against the known motion of synthetic flows:
// exact recovery without noise, the robust loss with 30 % outliers, the planar mode, the
// rotation-only, degenerate and bad-input outcomes, and kept copies.
#include <sensorimotor/egomotion/egomotion_estimator.hpp>

#include <sensorimotor_test.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace ego = sensorimotor::egomotion;
using Status = ego::EgomotionStatus;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Rays over the omnidirectional camera's field (elevation −65° … +20°) and their depths.
struct Scene {
  std::vector<Eigen::Vector3d> rays;
  std::vector<double> depths;
};

Scene scene(std::mt19937_64& rng, int n, double top_deg = 20.0, double bottom_deg = -65.0) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scene s;
  for (int i = 0; i < n; ++i) {
    const double e = (bottom_deg + (top_deg - bottom_deg) * unit(rng)) * kDeg, a = 2 * kPi * unit(rng);
    s.rays.emplace_back(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    s.depths.push_back(0.5 + 9.5 * unit(rng));
  }
  return s;
}

// eq. (4) written out independently of the library.
ego::SphereFlow field(const Scene& s, const Eigen::Vector3d& T, const Eigen::Vector3d& Omega) {
  ego::SphereFlow f;
  for (std::size_t i = 0; i < s.rays.size(); ++i) {
    const Eigen::Vector3d& P = s.rays[i];
    f.points.push_back(P);
    f.velocities.push_back((P * P.dot(T) - T) / s.depths[i] - Omega.cross(P));
  }
  return f;
}

}  // namespace

TEST(MotionField, MatchesFiniteDifferencesOfAMovingCamera) {
  // A camera at c(t) = t T (world = camera frame at t = 0) with orientation exp(t [Ω]×):
  // a world point W has the ray P̂(t) = normalize(R(t)ᵀ (W − c(t))), and U = dP̂/dt at t = 0.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d T = (0.1 + unit(rng)) * random_unit(rng), Omega = 0.5 * unit(rng) * random_unit(rng);
    const Eigen::Vector3d W = (0.5 + 5 * unit(rng)) * random_unit(rng);
    const auto ray = [&](double t) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(t * Omega.norm(), Omega.normalized()).toRotationMatrix();
      return Eigen::Vector3d((R.transpose() * (W - t * T)).normalized());
    };
    const double h = 1e-5;
    const Eigen::Vector3d U_fd = (ray(h) - ray(-h)) / (2 * h);
    const Eigen::Vector3d U = ego::motion_field(W.normalized(), T, Omega, W.norm());
    EXPECT_LE((U - U_fd).norm(), 1e-8 * (1 + U.norm())) << "k " << k;
    // eq. (5): T · (P̂ × (U + Ω × P̂)) = 0.
    const Eigen::Vector3d P = W.normalized();
    EXPECT_LE(std::abs(T.dot(P.cross(U + Omega.cross(P)))), 1e-12 * (1 + T.norm() * U.norm()));
  }
}

TEST(MotionField, EquationFiveHoldsOnASyntheticField) {
  std::mt19937_64 rng(2);
  const Scene s = scene(rng, 1000);
  const Eigen::Vector3d T = random_unit(rng), Omega(0.01, -0.02, 0.05);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.rays.size(); ++i) {
    const Eigen::Vector3d U = ego::motion_field(s.rays[i], T, Omega, s.depths[i]);
    worst = std::max(worst, std::abs(T.dot(s.rays[i].cross(U + Omega.cross(s.rays[i])))));
  }
  EXPECT_LE(worst, 1e-12);
}

TEST(MotionField, BadInputThrows) {
  const Eigen::Vector3d P = Eigen::Vector3d::UnitX();
  SM_EXPECT_INVALID((void)ego::motion_field(2 * P, P, P, 1.0), "motion_field", "P_hat", "unit");
  SM_EXPECT_INVALID((void)ego::motion_field(P, P, P, 0.0), "motion_field", "R", "> 0");
  SM_EXPECT_INVALID((void)ego::motion_field(P, Eigen::Vector3d(std::nan(""), 0, 0), P, 1.0), "motion_field", "T", "finite");
  SM_EXPECT_INVALID((void)ego::motion_field(P, P, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0), 1.0),
                    "motion_field", "Omega", "finite");
}

TEST(EgomotionEstimator, RecoversNoiseFreeMotionExactly) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 40; ++k) {
    const Scene s = scene(rng, 300);
    const Eigen::Vector3d T = random_unit(rng), Omega = 0.1 * random_unit(rng);
    ego::EgomotionEstimator estimator;
    const ego::Egomotion& r = estimator.estimate(field(s, T, Omega));
    ASSERT_EQ(r.status, Status::ok) << "k " << k;
    EXPECT_LE(angle_deg(r.T, T), 1e-4) << "k " << k;
    EXPECT_LE((r.Omega - Omega).norm(), 1e-6) << "k " << k;
    EXPECT_NEAR(r.T.norm(), 1.0, 1e-12);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.residual, 1e-9);
    EXPECT_EQ(r.inliers, s.rays.size());
  }
}

TEST(EgomotionEstimator, LeastSquaresAndHuberRecoverNoiseFreeMotion) {
  std::mt19937_64 rng(4);
  for (auto loss : {ego::EgomotionEstimator::Loss::least_squares, ego::EgomotionEstimator::Loss::huber}) {
    ego::EgomotionEstimator::Params p;
    p.loss = loss;
    p.loss_constant = loss == ego::EgomotionEstimator::Loss::huber ? 1.345 : 2.3849;
    ego::EgomotionEstimator estimator(p);
    for (int k = 0; k < 10; ++k) {
      const Scene s = scene(rng, 200);
      const Eigen::Vector3d T = random_unit(rng), Omega = 0.05 * random_unit(rng);
      const ego::Egomotion& r = estimator.estimate(field(s, T, Omega));
      ASSERT_EQ(r.status, Status::ok);
      EXPECT_LE(angle_deg(r.T, T), 1e-4);
      EXPECT_LE((r.Omega - Omega).norm(), 1e-6);
    }
  }
}

TEST(EgomotionEstimator, RobustLossWithThirtyPercentOutliers) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const Scene s = scene(rng, 1000);
    const Eigen::Vector3d T = random_unit(rng), Omega = 0.05 * random_unit(rng);
    ego::SphereFlow f = field(s, T, Omega);
    double typical = 0.0;
    for (const auto& U : f.velocities) typical += U.norm() / static_cast<double>(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Eigen::Vector3d& P = f.points[i];
      Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
      f.velocities[i] += 0.01 * typical * (n - P * P.dot(n));  // 1 % tangent noise
      if (unit(rng) < 0.3) {  // an outlier: any tangent vector up to 3 x the typical flow
        Eigen::Vector3d o(noise(rng), noise(rng), noise(rng));
        f.velocities[i] = 3.0 * typical * unit(rng) * (o - P * P.dot(o)).normalized();
      }
    }
    ego::EgomotionEstimator robust;
    const ego::Egomotion& r = robust.estimate(f);
    ASSERT_EQ(r.status, Status::ok) << "k " << k;
    worst = std::max(worst, angle_deg(r.T, T));
    EXPECT_LE(angle_deg(r.T, T), 2.0) << "k " << k;
    EXPECT_LT(r.inliers, f.size());
  }
  RecordProperty("worst_translation_error_deg", std::to_string(worst));
}

TEST(EgomotionEstimator, PlanarModeOnPlanarMotion) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ego::EgomotionEstimator::Params p;
  p.mode = ego::EgomotionEstimator::Mode::planar;
  ego::EgomotionEstimator planar(p);
  ego::EgomotionEstimator general;
  for (int k = 0; k < 30; ++k) {
    const Scene s = scene(rng, 400);
    const double phi = 2 * kPi * unit(rng), w = (unit(rng) - 0.5) * 0.2;
    const Eigen::Vector3d T(std::cos(phi), std::sin(phi), 0.0), Omega(0.0, 0.0, w);
    const ego::SphereFlow f = field(s, T, Omega);
    const ego::Egomotion& r = planar.estimate(f);
    ASSERT_EQ(r.status, Status::ok) << "k " << k;
    EXPECT_LE(angle_deg(r.T, T), 1e-4) << "k " << k;
    EXPECT_NEAR(r.Omega.z(), w, 1e-6);
    EXPECT_EQ(r.T.z(), 0.0);
    EXPECT_EQ(r.Omega.x(), 0.0);
    EXPECT_EQ(r.Omega.y(), 0.0);
    const ego::Egomotion& g = general.estimate(f);
    ASSERT_EQ(g.status, Status::ok);
    EXPECT_LE(angle_deg(g.T, T), 1e-4);
    EXPECT_LE((g.Omega - Omega).norm(), 1e-6);
  }
}

TEST(EgomotionEstimator, PureRotationIsRotationOnly) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (auto mode : {ego::EgomotionEstimator::Mode::general, ego::EgomotionEstimator::Mode::planar}) {
    ego::EgomotionEstimator::Params p;
    p.mode = mode;
    ego::EgomotionEstimator estimator(p);
    for (double sigma : {0.0, 1e-3}) {
      const Scene s = scene(rng, 500);
      const Eigen::Vector3d Omega = mode == ego::EgomotionEstimator::Mode::planar ? Eigen::Vector3d(0, 0, -0.06)
                                                                                   : Eigen::Vector3d(0.01, 0.02, -0.06);
      ego::SphereFlow f = field(s, Eigen::Vector3d::Zero(), Omega);
      for (std::size_t i = 0; i < f.size(); ++i) {
        const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
        f.velocities[i] += sigma * (n - f.points[i] * f.points[i].dot(n));
      }
      const ego::Egomotion& r = estimator.estimate(f);
      EXPECT_EQ(r.status, Status::rotation_only) << "sigma " << sigma;
      EXPECT_EQ(r.T, Eigen::Vector3d::Zero());
      EXPECT_FALSE(r.translating());
      EXPECT_LE((r.Omega - Omega).norm(), sigma == 0.0 ? 1e-12 : 3e-4);
    }
  }
}

TEST(EgomotionEstimator, PositiveDepthFixesTheSign) {
  std::mt19937_64 rng(8);
  ego::EgomotionEstimator estimator;
  for (int k = 0; k < 20; ++k) {
    const Scene s = scene(rng, 200);
    const Eigen::Vector3d T = random_unit(rng);
    for (double sign : {1.0, -1.0}) {
      const ego::Egomotion& r = estimator.estimate(field(s, sign * T, Eigen::Vector3d(0, 0, 0.02)));
      ASSERT_EQ(r.status, Status::ok);
      EXPECT_GT(r.T.dot(sign * T), 0.999999);
    }
  }
}

TEST(EgomotionEstimator, DegenerateInputsReturnAStatus) {
  std::mt19937_64 rng(9);
  ego::EgomotionEstimator estimator;
  const Scene s = scene(rng, 100);
  ego::SphereFlow f = field(s, Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero());
  ego::SphereFlow few;
  few.points.assign(f.points.begin(), f.points.begin() + 7);
  few.velocities.assign(f.velocities.begin(), f.velocities.begin() + 7);
  EXPECT_EQ(estimator.estimate(few).status, Status::too_few_vectors);
  EXPECT_EQ(estimator.estimate(ego::SphereFlow{}).status, Status::too_few_vectors);

  ego::SphereFlow still = f;
  for (auto& U : still.velocities) U.setZero();
  const ego::Egomotion& r = estimator.estimate(still);
  EXPECT_EQ(r.status, Status::no_motion);
  EXPECT_EQ(r.T, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.Omega, Eigen::Vector3d::Zero());

  // Every ray on the horizon (one great circle).
  const Scene horizon = scene(rng, 200, 0.0, 0.0);
  const ego::Egomotion& h = estimator.estimate(field(horizon, Eigen::Vector3d::UnitY(), Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_EQ(h.status, Status::degenerate_geometry);
  EXPECT_TRUE(h.T.allFinite() && h.Omega.allFinite());
  // ... and on a tilted one.
  ego::SphereFlow tilted;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (std::size_t i = 0; i < horizon.rays.size(); ++i) {
    tilted.points.push_back(R * horizon.rays[i]);
    tilted.velocities.push_back(ego::motion_field(tilted.points.back(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero(), 2.0));
  }
  EXPECT_EQ(estimator.estimate(tilted).status, Status::degenerate_geometry);
}

TEST(EgomotionEstimator, BadInputThrows) {
  ego::EgomotionEstimator estimator;
  ego::SphereFlow f;
  f.points.assign(10, Eigen::Vector3d::UnitX());
  f.velocities.assign(9, Eigen::Vector3d::UnitY());
  SM_EXPECT_INVALID((void)estimator.estimate(f), "EgomotionEstimator::estimate", "velocities", "as many");
  f.velocities.assign(10, Eigen::Vector3d::UnitY());
  f.velocities[3].x() = std::nan("");
  SM_EXPECT_INVALID((void)estimator.estimate(f), "EgomotionEstimator::estimate", "velocities", "finite");
  f.velocities[3] = Eigen::Vector3d::UnitY();
  f.points[4] = Eigen::Vector3d(1, 1, 0);
  SM_EXPECT_INVALID((void)estimator.estimate(f), "EgomotionEstimator::estimate", "points", "unit");
  f.points[4] = Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0);
  SM_EXPECT_INVALID((void)estimator.estimate(f), "EgomotionEstimator::estimate", "points", "finite");

  using P = ego::EgomotionEstimator::Params;
  P p;
  p.loss_constant = 0.0;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "loss_constant");
  p = {};
  p.max_iterations = 0;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "max_iterations");
  p = {};
  p.starts = 17;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "starts");
  p = {};
  p.min_vectors = 4;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "min_vectors");
  p = {};
  p.translation_ratio = 0.5;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "translation_ratio");
  p = {};
  p.min_flow = -1.0;
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "min_flow");
  p = {};
  p.tolerance = std::nan("");
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "tolerance");
  p = {};
  p.mode = static_cast<ego::EgomotionEstimator::Mode>(7);
  SM_EXPECT_INVALID(ego::EgomotionEstimator{p}, "EgomotionEstimator::Params::validate", "mode");
}

TEST(EgomotionEstimator, AKeptCopySurvivesTheNextCall) {
  std::mt19937_64 rng(10);
  ego::EgomotionEstimator estimator;
  const Scene s = scene(rng, 200);
  const ego::Egomotion kept = estimator.estimate(field(s, Eigen::Vector3d::UnitY(), Eigen::Vector3d(0, 0, 0.03)));
  const ego::Egomotion& next = estimator.estimate(field(s, Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, -0.03)));
  EXPECT_LE(angle_deg(kept.T, Eigen::Vector3d::UnitY()), 1e-4);
  EXPECT_NEAR(kept.Omega.z(), 0.03, 1e-6);
  EXPECT_LE(angle_deg(next.T, Eigen::Vector3d::UnitX()), 1e-4);
  ego::Egomotion mine;
  estimator.estimate(field(s, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()), mine);
  EXPECT_LE(angle_deg(mine.T, Eigen::Vector3d::UnitZ()), 1e-4);
  EXPECT_LE(angle_deg(next.T, Eigen::Vector3d::UnitX()), 1e-4);  // the member result is untouched
}
