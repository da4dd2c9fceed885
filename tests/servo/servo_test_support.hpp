#pragma once
// Shared fixtures of the servo tests: seeded random cameras, rotations and Jacobians.

#include <sensorimotor/servo/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <random>

namespace sensorimotor::servo::test {

// A pinhole camera with known parts: A = K [R | t], optical centre C = −Rᵀ t.
struct TestCamera {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;  // cam_R_base
  Eigen::Vector3d t;  // cam_t_base
  [[nodiscard]] Calibration A() const {
    Calibration out;
    out.leftCols<3>() = K * R;
    out.col(3) = K * t;
    return out;
  }
  [[nodiscard]] Eigen::Vector3d centre() const { return -R.transpose() * t; }
  // p = C + depth · (ray through normalised image point (x, y)).
  [[nodiscard]] Eigen::Vector3d point(double x, double y, double depth) const {
    return centre() + R.transpose() * (depth * Eigen::Vector3d(x, y, 1.0));
  }
};

inline Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

inline TestCamera random_camera(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> f(300.0, 900.0), c(100.0, 500.0), s(-2.0, 2.0), t(-1.0, 1.0);
  TestCamera cam;
  cam.K << f(rng), s(rng), c(rng), 0.0, f(rng), c(rng), 0.0, 0.0, 1.0;
  cam.R = random_rotation(rng);
  cam.t = Eigen::Vector3d(t(rng), t(rng), t(rng));
  return cam;
}

// m×n matrix with standard-normal entries.
inline Eigen::MatrixXd random_matrix(std::mt19937_64& rng, Eigen::Index m, Eigen::Index n) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd M(m, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index r = 0; r < m; ++r) M(r, c) = g(rng);
  }
  return M;
}

inline Eigen::VectorXd random_vector(std::mt19937_64& rng, Eigen::Index n) { return random_matrix(rng, n, 1); }

}  // namespace sensorimotor::servo::test
