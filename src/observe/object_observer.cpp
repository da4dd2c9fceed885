#include <sensorimotor/observe/object_observer.hpp>

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/servo/detail.hpp>
#include <sensorimotor/servo/image_jacobian.hpp>

#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

namespace sensorimotor {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCorneredTime = 1.0;  // a stop this soon after a reversal: the slow rotation is exhausted too

// cam_R_base of A = s K [R | t] (K upper triangular with a positive diagonal): the RQ
// decomposition of A's left 3×3 block, from the QR decomposition of its row-reversed transpose.
Eigen::Matrix3d camera_rotation_of(const servo::Calibration& A) {
  const Eigen::Matrix3d M = A.leftCols<3>();
  Eigen::Matrix3d P;
  P << 0, 0, 1, 0, 1, 0, 1, 0, 0;
  // (P M)ᵀ = Q U ⇒ M = (P Uᵀ P)(P Qᵀ) with P Uᵀ P upper triangular.
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr((P * M).transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = P * U.transpose() * P;
  Eigen::Matrix3d R = P * Q.transpose();
  for (int i = 0; i < 3; ++i) {
    if (K(i, i) < 0.0) {
      K.col(i) = -K.col(i);
      R.row(i) = -R.row(i);
    }
  }
  if (R.determinant() < 0.0) R = -R;  // A of a negative scale s
  return R;
}

}  // namespace

servo::ViewController::Params ObjectObserver::Params::default_controller() {
  servo::ViewController::Params p;
  p.task = servo::ViewTask::depth_rotation;
  p.depth_law = servo::DepthLaw::size;
  p.gain_size = 0.006;
  p.joint_limit_gain = 0.3;
  p.solver.damping_band = 0.05;
  p.solver.max_damping = 0.05;
  return p;
}

void ObjectObserver::Params::validate() const {
  constexpr const char* fn = "ObjectObserver::Params::validate";
  check::positive(frame_interval, fn, "frame_interval");
  check::in_range(frame_interval, 0.0, 10.0, fn, "frame_interval");
  check::in_range(placement_time, 0.0, 1e6, fn, "placement_time");
  check::in_range(rotation_time, 0.0, 1e6, fn, "rotation_time");
  if (!(goal_size > 0.0 && goal_size <= 1.0)) check::fail(fn, "goal_size", "must be in (0, 1]", check::to_text(goal_size));
  check::positive(fast_rate, fn, "fast_rate");
  check::in_range(fast_rate, 0.0, 100.0, fn, "fast_rate");
  check::in_range(slow_rate, 0.0, 100.0, fn, "slow_rate");
  check::at_least(max_reversals, 1, fn, "max_reversals");
  check::in_range(singular_sigma, 0.0, 1e6, fn, "singular_sigma");
  if (!(max_view_angle_deg > 0.0 && max_view_angle_deg <= 180.0)) {
    check::fail(fn, "max_view_angle_deg", "must be in (0, 180]", check::to_text(max_view_angle_deg));
  }
  if (!(snapshot_angle_deg > 0.0 && snapshot_angle_deg <= 180.0)) {
    check::fail(fn, "snapshot_angle_deg", "must be in (0, 180]", check::to_text(snapshot_angle_deg));
  }
  check::in_range(min_fill, 0.0, 1.0, fn, "min_fill");
  if (max_snapshots < 1 || max_snapshots > 100000) {
    check::fail(fn, "max_snapshots", "must be in [1, 100000]", std::to_string(max_snapshots));
  }
  controller.validate();
}

ObjectObserver::ObjectObserver(robot::Camera& camera, robot::JointGroup& arm, const robot::ArmKinematics& kinematics,
                               robot::Clock& clock, SnapshotSegmenter& segmenter, const servo::Calibration& A,
                               const Params& params, ArmMask arm_mask, Disparity disparity)
    : camera_(&camera),
      arm_(&arm),
      kinematics_(&kinematics),
      clock_(&clock),
      segmenter_(&segmenter),
      A_(A),
      params_((params.validate(), params)),
      arm_mask_(std::move(arm_mask)),
      disparity_(std::move(disparity)),
      controller_(params.controller, arm.lower_limits(), arm.upper_limits()) {
  constexpr const char* fn = "ObjectObserver";
  const Eigen::Index n = arm.size();
  if (kinematics.dof() != n) {
    check::fail(fn, "kinematics", "must have the arm's " + std::to_string(n) + " joints", std::to_string(kinematics.dof()) + " joints");
  }
  if (camera.size() != segmenter.size()) {
    check::fail(fn, "camera", "must have the segmenter's image size " + check::to_text(segmenter.size()), check::to_text(camera.size()));
  }
  camera_centre_ = servo::camera_centre(A);  // checks A: finite, invertible left 3×3 block
  cam_R_base_ = camera_rotation_of(A);
  q_ = Eigen::VectorXd::Zero(n);
  dq_ = Eigen::VectorXd::Zero(n);
  q_min_ = arm.lower_limits();
  q_max_ = arm.upper_limits();
  J_.setZero(6, n);
  frame_.image.create(camera.size(), CV_8UC3);
  if (arm_mask_) excluded_ = cv::Mat::zeros(camera.size(), CV_8UC1);
  if (disparity_) disparity_image_.create(camera.size(), CV_32FC1);
}

const ObservationReport& ObjectObserver::run(const SnapshotCallback& on_snapshot) {
  run(report_, on_snapshot);
  return report_;
}

void ObjectObserver::run(ObservationReport& out, const SnapshotCallback& on_snapshot) {
  constexpr const char* fn = "ObjectObserver::run";
  const cv::Size size = segmenter_->size();
  const cv::Size window = segmenter_->params().window_size;
  const Eigen::Index n = q_.size();
  // Storage for every snapshot, so that taking one allocates nothing.
  out.snapshots.resize(params_.max_snapshots);
  for (Snapshot& s : out.snapshots) {
    s.window.create(window, CV_8UC3);
    s.window_probability.create(window, CV_32FC1);
    s.q.resize(n);
  }
  out.frames = out.lost_frames = 0;
  out.placement_error_px = out.placement_size_px = 0.0;
  out.reversals = 0;
  out.camera_ended = out.full = out.behind_camera = false;
  segmenter_->reset();

  const double goal_px = params_.goal_size * size.height;
  const double k = segmenter_->params().ellipse_scale;
  const double cos_step = std::cos(params_.snapshot_angle_deg * kPi / 180.0);
  servo::ViewGoal goal;
  goal.uv = Eigen::Vector2d(0.5 * (size.width - 1), 0.5 * (size.height - 1));
  goal.depth = goal_px;
  double fast = params_.fast_rate, slow = params_.slow_rate;
  double last_reversal = -1e300, previous_sigma = 0.0;
  bool slow_reversed = false, need_prior = true;
  std::size_t count = 0;
  Eigen::Vector3d last_direction = Eigen::Vector3d::Zero(), start_direction = Eigen::Vector3d::UnitZ();
  const double max_turn = params_.max_view_angle_deg * kPi / 180.0;
  double previous_turn = 0.0;
  bool have_start = false;
  Eigen::Matrix3d base_R_obj0 = Eigen::Matrix3d::Identity();
  double image_size = goal_px;
  Eigen::Vector2d uv = goal.uv;

  const double t0 = clock_->now();
  // Frame i starts at t0 + i dt (counted, not accumulated: no drift over a long run); the
  // placement phase has ceil(placement_time / dt) frames, the run ceil(end / dt) at the most.
  const double dt = params_.frame_interval;
  const auto frames_for = [dt](double seconds) { return static_cast<std::size_t>(std::ceil(seconds / dt - 1e-9)); };
  const std::size_t placement_frames = frames_for(params_.placement_time);
  const std::size_t total_frames = frames_for(params_.placement_time + params_.rotation_time);
  for (std::size_t i = 0; i < total_frames; ++i) {
    const double t = static_cast<double>(i) * dt;  // time of this frame since the start
    const bool rotating = i >= placement_frames;
    clock_->sleep_until(t0 + static_cast<double>(i + 1) * dt);
    if (!camera_->grab_into(frame_)) {
      out.camera_ended = true;
      break;
    }
    check::image_type_size(frame_.image, CV_8UC3, size, fn, "camera frame");
    arm_->read_positions(q_);
    check::vector_size(q_, n, fn, "arm positions");
    const Eigen::Isometry3d base_T_obj = kinematics_->pose(q_);
    kinematics_->jacobian_into(q_, J_);
    check::matrix_size(J_, 6, n, fn, "kinematics Jacobian");
    if (arm_mask_) arm_mask_(q_, excluded_);
    if (disparity_) disparity_(frame_, disparity_image_);

    // Where the kinematics put the object, the start of the EM when not tracking.
    const Eigen::Vector3d p = base_T_obj.translation();
    const Eigen::Vector3d h = A_.leftCols<3>() * p + A_.col(3);
    std::optional<ObjectPrior> prior;
    const bool in_front = h.z() > servo::detail::in_front_tolerance(A_, p);  // as the servo's check
    const Eigen::Vector2d projected = in_front ? Eigen::Vector2d(h.head<2>() / h.z()) : goal.uv;
    // A projection beyond 1e6 px (or past double's range) is no estimate of where the object is.
    const bool projection_usable = in_front && projected.allFinite() && projected.cwiseAbs().maxCoeff() <= 1e6;
    if (need_prior && projection_usable) {
      prior = ObjectPrior{projected, Eigen::Matrix2d::Identity() * std::pow(0.25 * goal_px, 2)};
    }
    segmenter_->segment(frame_.image, disparity_ ? disparity_image_ : cv::Mat(), arm_mask_ ? excluded_ : cv::Mat(), prior,
                        segmentation_);
    ++out.frames;
    if (segmentation_.found) {
      need_prior = false;
      uv = segmentation_.mean;
      image_size = 2.0 * k * std::pow(std::max(segmentation_.covariance.determinant(), 1e-12), 0.25);
    } else {
      ++out.lost_frames;
      need_prior = true;
      if (projection_usable) uv = projected;  // otherwise the last estimate is kept
    }

    // The direction of view, in the object's frame.
    const Eigen::Vector3d to_camera = camera_centre_ - p;
    const double distance = to_camera.stableNorm();  // |c − p| without overflow (a camera 1e289 m away)
    const bool in_view = distance > 0.0 && std::isfinite(distance);
    const Eigen::Vector3d direction =
        in_view ? Eigen::Vector3d(base_T_obj.linear().transpose() * (to_camera / distance)) : Eigen::Vector3d::UnitZ();

    if (!in_front && p.allFinite()) {  // at or behind the camera plane: the servo has no image of it
      out.behind_camera = true;
      break;
    }
    servo::ViewObservation o;
    o.A = A_;
    o.p = p;
    o.uv = uv;
    o.size = image_size;
    goal.s_u = rotating ? fast : 0.0;
    goal.s_v = rotating ? slow : 0.0;
    const servo::ViewCommand& cmd = controller_.step(o, goal, J_.topRows<3>(), J_.bottomRows<3>(), q_);
    dq_ = cmd.dq;
    if (rotating) {
      bool into_limit = false;
      for (Eigen::Index j = 0; j < n; ++j) {
        const double q_next = q_[j] + dq_[j] * params_.frame_interval;
        into_limit = into_limit || q_next > q_max_[j] || q_next < q_min_[j];
      }
      const bool singular = cmd.sigma_min < params_.singular_sigma && cmd.sigma_min < previous_sigma;
      previous_sigma = cmd.sigma_min;
      // The view's turn from where the rotation started, growing past max_view_angle_deg.
      bool too_far = false;
      if (in_view) {
        if (!have_start) {
          start_direction = direction;
          have_start = true;
        }
        const double turned = std::acos(std::clamp(direction.dot(start_direction), -1.0, 1.0));
        too_far = turned > max_turn && turned > previous_turn;
        previous_turn = turned;
      }
      if (into_limit || singular || too_far) {
        if (t - last_reversal < kCorneredTime) {
          if (slow_reversed) break;  // cornered in both slow directions
          slow = -slow;
          slow_reversed = true;
        }
        fast = -fast;
        last_reversal = t;
        if (++out.reversals >= params_.max_reversals) break;
        dq_.setZero();  // hold this frame; the next one moves with the new rates
      }
    } else if (i + 1 == placement_frames) {
      out.placement_error_px = (uv - goal.uv).norm();
      out.placement_size_px = image_size;
    }
    arm_->command_velocities(dq_);

    // A snapshot every snapshot_angle_deg of view change.
    if (!rotating || !segmentation_.found || segmentation_.fill < params_.min_fill) continue;
    if (!in_view) continue;
    if (count > 0 && direction.dot(last_direction) > cos_step) continue;
    if (count == params_.max_snapshots) {
      out.full = true;
      continue;
    }
    if (count == 0) base_R_obj0 = base_T_obj.linear();
    Snapshot& s = out.snapshots[count];
    s.window = segmentation_.window;
    s.window_probability = segmentation_.window_probability;
    const Eigen::Matrix3d relative = cam_R_base_ * base_T_obj.linear() * base_R_obj0.transpose() * cam_R_base_.transpose();
    s.angles = servo::view_angles(relative);
    s.view_direction = direction;
    s.stamp = frame_.stamp;
    s.q = q_;
    s.ellipse = segmentation_.ellipse;
    s.fill = segmentation_.fill;
    s.object_mass = segmentation_.object_mass;
    s.iterations = segmentation_.iterations;
    s.converged = segmentation_.converged;
    last_direction = direction;
    ++count;
    if (on_snapshot) on_snapshot(s, segmentation_);
  }
  dq_.setZero();
  arm_->command_velocities(dq_);
  out.snapshots.resize(count);
  out.duration_s = clock_->now() - t0;
}

}  // namespace sensorimotor
