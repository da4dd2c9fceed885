#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace sensorimotor::testbed {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Eigen::Isometry3d dh_transform(const DhJoint& j, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(q + j.offset, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(j.a, 0.0, j.d));
  T.rotate(Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()));
  return T;
}

void check_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const char* fn) {
  check::at_least(lower.size(), 1, fn, "lower.size()");
  check::vector_size(upper, lower.size(), fn, "upper");
  check::finite(lower, fn, "lower");
  check::finite(upper, fn, "upper");
  for (Eigen::Index j = 0; j < lower.size(); ++j) {
    if (!(lower[j] < upper[j])) {
      check::fail(fn, "lower[" + std::to_string(j) + "]", "must be < upper = " + check::to_text(upper[j]),
                  check::to_text(lower[j]));
    }
  }
}

void check_inside(const Eigen::VectorXd& q, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                  const char* fn, const char* name) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    check::in_range(q[j], lower[j], upper[j], fn, std::string(name) + "[" + std::to_string(j) + "]");
  }
}

}  // namespace

Eigen::Matrix<double, 3, 4> PinholeCamera::calibration() const {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = cam_T_base.linear();
  Rt.col(3) = cam_T_base.translation();
  return K * Rt;
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_base) const {
  const Eigen::Vector3d p_cam = cam_T_base * p_base;
  if (!(p_cam.z() > 0.0)) return std::nullopt;
  const Eigen::Vector3d h = K * p_cam;
  return Eigen::Vector2d(h.x() / h.z(), h.y() / h.z());
}

Eigen::Vector3d PinholeCamera::centre_base() const { return cam_T_base.inverse().translation(); }

PinholeCamera PinholeCamera::look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                     const Eigen::Vector3d& up, double f, cv::Size size) {
  constexpr const char* fn = "PinholeCamera::look_at";
  check::finite(eye, fn, "eye");
  check::finite(target, fn, "target");
  check::finite(up, fn, "up");
  check::positive(f, fn, "f");
  if (size.width <= 0 || size.height <= 0) check::fail(fn, "size", "must be non-empty", check::to_text(size));
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 0.0)) check::fail(fn, "target", "must differ from eye", "target == eye");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d down = -(up - up.dot(z) * z);
  if (!(down.norm() > 1e-9 * up.norm())) check::fail(fn, "up", "must not be parallel to the view direction", "a parallel vector");
  const Eigen::Vector3d y = down.normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d base_R_cam;
  base_R_cam << x, y, z;
  Eigen::Isometry3d base_T_cam = Eigen::Isometry3d::Identity();
  base_T_cam.linear() = base_R_cam;
  base_T_cam.translation() = eye;

  PinholeCamera camera;
  camera.K << f, 0.0, 0.5 * (size.width - 1), 0.0, f, 0.5 * (size.height - 1), 0.0, 0.0, 1.0;
  camera.cam_T_base = base_T_cam.inverse();
  camera.size = size;
  return camera;
}

Arm7::Arm7(double link_scale) : ball_radius_(0.04) {
  check::in_range(link_scale, 0.5, 2.0, "Arm7", "link_scale");
  const double h = kPi / 2, l = link_scale;
  //        a    alpha   d     offset  q_min        q_max
  dh_[0] = {0.0, -h, 0.0, 0.0, -40 * kDeg, 140 * kDeg};  // shoulder flexion
  dh_[1] = {0.0, h, 0.0, -h, -15 * kDeg, 110 * kDeg};    // shoulder abduction
  dh_[2] = {0.0, -h, 0.30 * l, -h, -80 * kDeg, 80 * kDeg};   // humeral rotation, upper arm 0.30 m
  dh_[3] = {0.0, h, 0.0, 0.0, 5 * kDeg, 145 * kDeg};     // elbow flexion
  dh_[4] = {0.0, -h, 0.27 * l, -h, -85 * kDeg, 85 * kDeg};   // forearm pronation, forearm 0.27 m
  dh_[5] = {0.0, h, 0.0, -h, -70 * kDeg, 70 * kDeg};     // wrist flexion
  dh_[6] = {0.0, 0.0, 0.0, 0.0, -30 * kDeg, 20 * kDeg};  // wrist deviation

  // Link 0: z along the flexion axis (−y of the base), x up, so that q = 0 hangs the arm
  // straight down with the palm facing the body (+y) and the hand's x axis pointing down.
  Eigen::Matrix3d base_R_link0;
  base_R_link0.col(0) = Eigen::Vector3d::UnitZ();
  base_R_link0.col(1) = -Eigen::Vector3d::UnitX();
  base_R_link0.col(2) = -Eigen::Vector3d::UnitY();
  base_T_link0_ = Eigen::Isometry3d::Identity();
  base_T_link0_.linear() = base_R_link0;

  // Ball centre: 0.12 m along the hand, 0.05 m off the palm (palm normal = −z of the hand).
  hand_T_ball_ = Eigen::Isometry3d::Identity();
  hand_T_ball_.translation() = l * Eigen::Vector3d(0.12, 0.0, -0.05);

  camera_ = PinholeCamera::look_at(Eigen::Vector3d(0.05, 0.17, 0.35), Eigen::Vector3d(0.40, 0.02, -0.02),
                                   Eigen::Vector3d::UnitZ(), 500.0, cv::Size(640, 480));
}

void Arm7::check_q(const Eigen::VectorXd& q, const char* function) const {
  check::vector_size(q, 7, function, "q");
  check::finite(q, function, "q");
}

std::array<Eigen::Isometry3d, 8> Arm7::frames(const Eigen::VectorXd& q) const {
  std::array<Eigen::Isometry3d, 8> T;
  T[0] = base_T_link0_;
  for (std::size_t i = 0; i < 7; ++i) T[i + 1] = T[i] * dh_transform(dh_[i], q[static_cast<Eigen::Index>(i)]);
  return T;
}

Eigen::Isometry3d Arm7::hand_pose(const Eigen::VectorXd& q) const {
  check_q(q, "Arm7::hand_pose");
  return frames(q)[7];
}

Eigen::Isometry3d Arm7::pose(const Eigen::VectorXd& q) const {
  check_q(q, "Arm7::pose");
  return frames(q)[7] * hand_T_ball_;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> Arm7::jacobian(const Eigen::VectorXd& q) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 7);
  jacobian_into(q, J);
  return J;
}

void Arm7::jacobian_into(const Eigen::VectorXd& q, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const {
  check_q(q, "Arm7::jacobian");
  const std::array<Eigen::Isometry3d, 8> T = frames(q);
  const Eigen::Vector3d p = (T[7] * hand_T_ball_).translation();
  J.resize(6, 7);
  for (std::size_t i = 0; i < 7; ++i) {
    const Eigen::Vector3d z = T[i].linear().col(2);
    const Eigen::Vector3d o = T[i].translation();
    const auto c = static_cast<Eigen::Index>(i);
    J.block<3, 1>(0, c) = z.cross(p - o);
    J.block<3, 1>(3, c) = z;
  }
}

std::array<Eigen::Vector3d, 4> Arm7::skeleton(const Eigen::VectorXd& q) const {
  check_q(q, "Arm7::skeleton");
  const std::array<Eigen::Isometry3d, 8> T = frames(q);
  return {T[0].translation(), T[3].translation(), T[5].translation(), (T[7] * hand_T_ball_).translation()};
}

Eigen::VectorXd Arm7::lower_limits() const {
  Eigen::VectorXd v(7);
  for (Eigen::Index i = 0; i < 7; ++i) v[i] = dh_[static_cast<std::size_t>(i)].q_min;
  return v;
}

Eigen::VectorXd Arm7::upper_limits() const {
  Eigen::VectorXd v(7);
  for (Eigen::Index i = 0; i < 7; ++i) v[i] = dh_[static_cast<std::size_t>(i)].q_max;
  return v;
}

Eigen::VectorXd Arm7::home() const {
  Eigen::VectorXd q(7);
  q << 35 * kDeg, 20 * kDeg, 10 * kDeg, 95 * kDeg, 10 * kDeg, 10 * kDeg, 0.0;
  return q;
}

std::optional<double> Arm7::ball_image_size(const Eigen::VectorXd& q) const {
  const Eigen::Vector3d p = pose(q).translation();
  const Eigen::Vector3d p_cam = camera_.cam_T_base * p;
  const double D2 = p_cam.squaredNorm();
  const double r2 = ball_radius_ * ball_radius_;
  if (!(p_cam.z() > 0.0) || !(D2 > r2)) return std::nullopt;
  return 2.0 * camera_.K(0, 0) * ball_radius_ / std::sqrt(D2 - r2);
}

SimulatedJoints::SimulatedJoints(Eigen::VectorXd q0, Eigen::VectorXd lower, Eigen::VectorXd upper)
    : q_(std::move(q0)), lower_(std::move(lower)), upper_(std::move(upper)) {
  constexpr const char* fn = "SimulatedJoints";
  check_limits(lower_, upper_, fn);
  check::vector_size(q_, lower_.size(), fn, "q0");
  check::finite(q_, fn, "q0");
  check_inside(q_, lower_, upper_, fn, "q0");
  dq_ = Eigen::VectorXd::Zero(q_.size());
  achieved_ = dq_;
}

void SimulatedJoints::command_positions(const Eigen::VectorXd& q) {
  constexpr const char* fn = "SimulatedJoints::command_positions";
  check::vector_size(q, q_.size(), fn, "q");
  check::finite(q, fn, "q");
  check_inside(q, lower_, upper_, fn, "q");
  q_ = q;
  dq_.setZero();
  achieved_.setZero();
}

void SimulatedJoints::command_velocities(const Eigen::VectorXd& dq) {
  constexpr const char* fn = "SimulatedJoints::command_velocities";
  check::vector_size(dq, q_.size(), fn, "dq");
  check::finite(dq, fn, "dq");
  dq_ = dq;
}

void SimulatedJoints::advance(double dt) {
  check::non_negative(dt, "SimulatedJoints::advance", "dt");
  for (Eigen::Index j = 0; j < q_.size(); ++j) {
    const double next = std::min(std::max(q_[j] + dq_[j] * dt, lower_[j]), upper_[j]);
    achieved_[j] = dt > 0.0 ? (next - q_[j]) / dt : 0.0;
    q_[j] = next;
  }
}

bool SimulatedJoints::at_limit(Eigen::Index j) const {
  check::in_range(static_cast<double>(j), 0.0, static_cast<double>(q_.size() - 1), "SimulatedJoints::at_limit", "j");
  return q_[j] <= lower_[j] || q_[j] >= upper_[j];
}

}  // namespace sensorimotor::testbed
