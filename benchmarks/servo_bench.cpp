// servo: one step of the depth-rotation controller (001 eq. 11 with eq. 9 in the null space)
// for the 7-DOF testbed arm, against the same step written with OpenCV's SVD-based
// inverse (cv::invert(DECOMP_SVD)) and explicit projector products.
#include "bench_common.hpp"

#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <opencv2/core.hpp>

#include <cmath>

namespace sensorimotor::bench {
namespace {

// The inputs of one control cycle of the testbed arm at its home pose.
struct StepInputs {
  testbed::Arm7 arm;
  Eigen::VectorXd q = arm.home();
  Eigen::VectorXd q_min = arm.lower_limits(), q_max = arm.upper_limits();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
  servo::ViewObservation observation;
  servo::ViewGoal goal;
  StepInputs() {
    observation.A = arm.camera().calibration();
    observation.p = arm.position(q);
    observation.uv = *arm.camera().project(observation.p);
    observation.size = *arm.ball_image_size(q);
    goal.uv = arm.camera().principal_point();
    goal.depth = 100.0;
    goal.s_u = 0.2;
    goal.s_v = 0.02;
  }
};

servo::ViewController::Params controller_params() {
  servo::ViewController::Params p;
  p.task = servo::ViewTask::depth_rotation;
  return p;
}

// The peer: the same step (eq. 11, eq. 9 in the null space) as a user tuning it would write it
// with OpenCV: Matx for the small pieces, every cv::Mat preallocated and written by cv::gemm in
// place, cv::invert(DECOMP_SVD) for J^# (its SVD buffers are OpenCV's own), and the null-space
// term as q_n − J^# (J q_n) rather than a 7×7 projector: dq = J^# (e − J q_n) + q_n.
class OpenCvStep {
 public:
  explicit OpenCvStep(const StepInputs& in) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) A_(r, c) = in.observation.A(r, c);
      p_[r] = in.observation.p[r];
    }
    J_pos_.create(3, 7, CV_64F);
    J_rot_.create(3, 7, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 7; ++c) {
        J_pos_.at<double>(r, c) = in.J(r, c);
        J_rot_.at<double>(r, c) = in.J(r + 3, c);
      }
    }
    q_.create(7, 1, CV_64F);
    q_min_.create(7, 1, CV_64F);
    q_max_.create(7, 1, CV_64F);
    for (int i = 0; i < 7; ++i) {
      q_.at<double>(i) = in.q[i];
      q_min_.at<double>(i) = in.q_min[i];
      q_max_.at<double>(i) = in.q_max[i];
    }
    uv_ = cv::Vec2d(in.observation.uv.x(), in.observation.uv.y());
    size_ = in.observation.size;
    goal_ = cv::Vec2d(in.goal.uv.x(), in.goal.uv.y());
    goal_size_ = in.goal.depth;
    s_u_ = in.goal.s_u;
    s_v_ = in.goal.s_v;
    J_.create(5, 7, CV_64F);
    e_.create(5, 1, CV_64F);
    q_n_.create(7, 1, CV_64F);
    J_pinv_.create(7, 5, CV_64F);
    Jq_.create(5, 1, CV_64F);
    r_.create(5, 1, CV_64F);
    dq_.create(7, 1, CV_64F);
  }

  const cv::Mat& run() {
    const cv::Vec3d h = cv::Matx33d(A_.get_minor<3, 3>(0, 0)) * p_ + cv::Vec3d(A_(0, 3), A_(1, 3), A_(2, 3));
    const double u = h[0] / h[2], v = h[1] / h[2];
    cv::Matx23d J_im;
    for (int c = 0; c < 3; ++c) {
      J_im(0, c) = (A_(0, c) - u * A_(2, c)) / h[2];
      J_im(1, c) = (A_(1, c) - v * A_(2, c)) / h[2];
    }
    const cv::Vec3d j_u = cv::normalize(cv::Vec3d(J_im(0, 0), J_im(0, 1), J_im(0, 2)));
    const cv::Vec3d j_v = cv::normalize(cv::Vec3d(J_im(1, 0), J_im(1, 1), J_im(1, 2)));
    cv::Vec3d N = cv::normalize(j_u.cross(j_v));
    cv::Matx32d B(j_u[0], j_v[0], j_u[1], j_v[1], j_u[2], j_v[2]);
    cv::Matx23d B_pinv;
    cv::invert(B, B_pinv, cv::DECOMP_SVD);

    cv::Mat image_rows = J_.rowRange(0, 2), depth_row = J_.row(2), rotation_rows = J_.rowRange(3, 5);
    cv::gemm(cv::Mat(2, 3, CV_64F, J_im.val), J_pos_, 1.0, cv::noArray(), 0.0, image_rows);
    cv::gemm(cv::Mat(3, 1, CV_64F, N.val), J_pos_, 1.0, cv::noArray(), 0.0, depth_row, cv::GEMM_1_T);
    cv::gemm(cv::Mat(2, 3, CV_64F, B_pinv.val), J_rot_, 1.0, cv::noArray(), 0.0, rotation_rows);

    e_.at<double>(0) = goal_[0] - uv_[0];
    e_.at<double>(1) = goal_[1] - uv_[1];
    e_.at<double>(2) = -0.002 * (goal_size_ - size_);
    e_.at<double>(3) = s_u_;
    e_.at<double>(4) = s_v_;

    for (int i = 0; i < 7; ++i) {
      const double lo = q_min_.at<double>(i), hi = q_max_.at<double>(i);
      const double x = 3.0 * (q_.at<double>(i) - 0.5 * (hi + lo)) / (hi - lo);
      q_n_.at<double>(i) = -0.1 * std::tan(std::min(std::max(x, -1.5), 1.5));
    }

    cv::invert(J_, J_pinv_, cv::DECOMP_SVD);
    cv::gemm(J_, q_n_, 1.0, cv::noArray(), 0.0, Jq_);
    cv::subtract(e_, Jq_, r_);
    cv::gemm(J_pinv_, r_, 1.0, q_n_, 1.0, dq_);
    return dq_;
  }

 private:
  cv::Matx34d A_;
  cv::Vec3d p_;
  cv::Mat J_pos_, J_rot_, q_, q_min_, q_max_;
  cv::Vec2d uv_, goal_;
  double size_ = 0, goal_size_ = 0, s_u_ = 0, s_v_ = 0;
  cv::Mat J_, e_, q_n_, J_pinv_, Jq_, r_, dq_;
};

double max_rel_diff(const servo::JointVector& ours, const cv::Mat& theirs) {
  double diff = 0.0;
  for (int i = 0; i < 7; ++i) diff = std::max(diff, std::abs(ours[i] - theirs.at<double>(i)));
  return diff / ours.cwiseAbs().maxCoeff();
}

const bool registered = [] {
  add("BM_ViewControllerStep/7dof", [](benchmark::State& state) {
    const StepInputs in;
    servo::ViewController controller(controller_params(), in.q_min, in.q_max);
    const servo::ViewCommand& first =
        controller.step(in.observation, in.goal, in.J.topRows<3>(), in.J.bottomRows<3>(), in.q);
    OpenCvStep peer(in);
    const Eigen::VectorXd e = first.task;
    const bool task_met = (controller.task_matrix() * first.dq - e).norm() <= 1e-9 * e.norm();
    if (!check(state, task_met && first.full_rank() && max_rel_diff(first.dq, peer.run()) <= 1e-9,
               "ViewController step differs from the OpenCV step or misses the task")) {
      return;
    }
    for (auto _ : state) {
      const servo::ViewCommand& cmd =
          controller.step(in.observation, in.goal, in.J.topRows<3>(), in.J.bottomRows<3>(), in.q);
      benchmark::DoNotOptimize(cmd.dq.data());
      benchmark::ClobberMemory();
    }
  });
  // Peer: OpenCvStep above, the same step with preallocated cv::Mat, cv::gemm and cv::invert(DECOMP_SVD).
  add("BM_ViewControllerStep_Peer/7dof", [](benchmark::State& state) {
    const StepInputs in;
    OpenCvStep peer(in);
    const cv::Mat& dq = peer.run();
    if (!check(state, dq.rows == 7 && cv::checkRange(dq), "OpenCV step gave no finite command")) return;
    for (auto _ : state) {
      const cv::Mat& out = peer.run();
      benchmark::DoNotOptimize(out.data);
      benchmark::ClobberMemory();
    }
  });
  // The bytes a step must read: J_pos, J_rot, A, p, q, q_min, q_max, uv, size, goal (uv, size, s_u, s_v).
  add("BM_ViewControllerStep_Floor/7dof", [](benchmark::State& state) {
    memcpy_floor(state, sizeof(double) * (6 * 7 + 12 + 3 + 3 * 7 + 3 + 4));
  });
  return true;
}();

}  // namespace
}  // namespace sensorimotor::bench
