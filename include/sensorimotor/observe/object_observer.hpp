#pragma once
/// \file
/// The object-observation loop of 001 §II–III: bring a grasped object to the image centre at
/// the right size, rotate it in depth over the view sphere, take a segmented snapshot every N
/// degrees of view change, through the robot interfaces.

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/robot/arm_kinematics.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>
#include <sensorimotor/segmentation/snapshot_segmenter.hpp>
#include <sensorimotor/servo/types.hpp>
#include <sensorimotor/servo/view_angles.hpp>
#include <sensorimotor/servo/view_controller.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstddef>
#include <functional>
#include <vector>

namespace sensorimotor {

/// One snapshot of the held object: its appearance from one direction of view. Copies are deep.
struct Snapshot {
  DeepMat window;              ///< the object warped into the constant window (Segmentation::window), CV_8UC3
  DeepMat window_probability;  ///< P(Θ_o | I_u, u) warped likewise, CV_32F
  /// The object's orientation relative to its orientation at the first snapshot, in camera
  /// axes, as azimuth, elevation and rotation about the camera ray (001 §IV-A, Fig. 7).
  servo::ViewAngles angles;
  /// Unit direction from the object's centre to the camera, in the object's frame (the point
  /// of the view sphere this snapshot covers).
  Eigen::Vector3d view_direction = Eigen::Vector3d::UnitZ();
  double stamp = 0.0;          ///< the frame's time, s
  Eigen::VectorXd q;           ///< arm joint positions read with the frame, rad
  cv::RotatedRect ellipse;     ///< Segmentation::ellipse, px
  // Segmentation quality.
  double fill = 0.0;           ///< Segmentation::fill: mean object probability inside the ellipse, [0, 1]
  double object_mass = 0.0;    ///< Segmentation::object_mass, px
  int iterations = 0;          ///< EM iterations of the frame
  bool converged = false;      ///< the frame's EM converged
};

/// What ObjectObserver::run() did. Copies are deep.
struct ObservationReport {
  std::vector<Snapshot> snapshots;   ///< in the order taken
  std::size_t frames = 0;            ///< camera frames processed
  std::size_t lost_frames = 0;       ///< frames in which the segmenter did not find the object
  /// |uv − goal| at the end of the placement phase, px: uv from the segmentation, or, when the
  /// object is lost in that frame, the kinematic projection (the last estimate when that is not
  /// finite or beyond 1e6 px). Always finite.
  double placement_error_px = 0.0;
  double placement_size_px = 0.0;    ///< the object's image size at the end of the placement phase, px
  int reversals = 0;                 ///< reversals of the fast rotation (joint limit or singularity)
  double duration_s = 0.0;           ///< from the first grab to the end, s
  bool camera_ended = false;         ///< the camera stream ended before the planned end
  bool full = false;                 ///< stopped taking snapshots at Params::max_snapshots
  /// The run stopped because the kinematics put the object at or behind the camera plane
  /// (s <= 0 in eq. 1), where the servo has no image of it.
  bool behind_camera = false;
};

/// Object observation (001 §II–III): a placement phase brings the held object's image to the
/// image centre at Params::goal_size (servo::ViewController, the centring rows of eq. 7–8
/// with the depth rotations held at zero), then a rotation phase turns it in depth about j_u
/// at ±fast_rate and about j_v at slow_rate (eq. 11, servo's method 3 by default: the rotation
/// about the camera ray left free, joint limits avoided in the null space), reversing the fast
/// rotation when a joint would pass its limit within the next frame or the task becomes
/// singular (as in 001 §IV-A), or the view has turned more than max_view_angle_deg from the
/// view at the start of the rotation (the hand would hide the object). Every frame is segmented (SnapshotSegmenter, EM tracked from
/// frame to frame); the servo measures the object with it: uv = ū, size = 2k (λ₁λ₂)^{1/4} (the
/// enclosing ellipse's mean diameter, k = ellipse_scale). A snapshot is stored when the
/// direction of view, v = R_objᵀ (C − p)/|C − p| (C the optical centre of A, p and R_obj the
/// tool's pose from the kinematics), has turned by at least Params::snapshot_angle_deg from
/// the last snapshot's, and the object was found with Segmentation::fill >= min_fill.
///
/// The loop talks to the robot only through robot::Camera, robot::JointGroup (the arm),
/// robot::ArmKinematics (the tool = the held object's centre) and robot::Clock; it waits
/// frame_interval before each grab. What it cannot read there is given as callbacks: the part
/// of the image the arm covers, from proprioception (`arm_mask`, excluded from the EM), and a
/// disparity image of the frame (`disparity`, when the robot has stereo). Calibration A
/// (3×4, base frame → px, eq. 1) is fixed during a run (the head is still, as in §IV).
///
/// Storage: frames, encoders and the Jacobian are read into the observer's own buffers
/// (Camera::grab_into, JointGroup::read_positions, ArmKinematics::jacobian_into), the
/// segmentation writes into the observer's own result and the report's Params::max_snapshots
/// snapshots are allocated when run() starts: after its first frames a step allocates nothing
/// (tests/observe/allocation_test.cpp counts it, apart from what the robot behind the
/// interfaces allocates).
class ObjectObserver {
 public:
  struct Params {
    double frame_interval = 1.0 / 30;  ///< s, > 0: waited before each grab
    double placement_time = 4.0;       ///< s, >= 0: length of the placement phase
    double rotation_time = 30.0;       ///< s, >= 0: length of the rotation phase (at most)
    /// Goal of the object's image size (the ellipse's mean diameter) as a fraction of the
    /// image height, in (0, 1]: "a significant portion of the image, away from its boundary".
    double goal_size = 0.4;
    double fast_rate = 0.2;            ///< s_u, rad/s, about j_u (001 §IV-A), > 0
    double slow_rate = 0.02;           ///< s_v, rad/s, about j_v (001 §IV-A), >= 0
    int max_reversals = 8;             ///< the rotation ends after this many reversals, >= 1
    double singular_sigma = 0.02;      ///< the task's smallest singular value that counts as singular, >= 0
    /// The fast rotation also reverses when the direction of view has turned more than this
    /// from where the rotation started (and is still turning away), in (0, 180]: beyond it
    /// the hand holding the object comes between the object and the camera.
    double max_view_angle_deg = 50.0;
    double snapshot_angle_deg = 10.0;  ///< N: a snapshot every N degrees of view change, in (0, 180]
    double min_fill = 0.5;             ///< snapshots need Segmentation::fill >= this, in [0, 1]
    std::size_t max_snapshots = 120;   ///< storage allocated at the start of run(), in [1, 100000]
    /// The servo. Default: method 3 of 001 §IV (ViewTask::depth_rotation), image-size depth
    /// law, joint-limit avoidance gain 0.3 rad/s, variable damping below σ = 0.05.
    servo::ViewController::Params controller = default_controller();
    /// \throws InvalidArgument when a field is outside its range.
    void validate() const;
    [[nodiscard]] static servo::ViewController::Params default_controller();
  };

  /// Writes the excluded part of the image (non-zero = arm) for joint positions q into
  /// `excluded` (a CV_8UC1 image of the camera's size, preallocated by the observer).
  using ArmMask = std::function<void(const Eigen::VectorXd& q, cv::Mat& excluded)>;
  /// Writes the disparity of `frame` (CV_32F of its size, NaN or <= 0 where none) into `disparity`.
  using Disparity = std::function<void(const robot::Frame& frame, cv::Mat& disparity)>;
  /// Sees each snapshot as it is stored, with the frame's segmentation (valid during the call).
  using SnapshotCallback = std::function<void(const Snapshot& snapshot, const Segmentation& segmentation)>;

  /// All references must outlive the observer. The arm group and the kinematics must have the
  /// same number of joints (<= servo::kMaxJoints), the camera the segmenter's image size.
  /// \throws InvalidArgument on invalid params, sizes that disagree, a non-finite A or one
  ///         whose left 3×3 block is singular.
  ObjectObserver(robot::Camera& camera, robot::JointGroup& arm, const robot::ArmKinematics& kinematics, robot::Clock& clock,
                 SnapshotSegmenter& segmenter, const servo::Calibration& A, const Params& params, ArmMask arm_mask = {},
                 Disparity disparity = {});

  /// Runs the placement and rotation phases; the report is the observer's own, valid until
  /// the next run() (copy it to keep it).
  /// \throws InvalidArgument when a robot interface hands over data that disagrees with it
  ///         (a frame of another size, joint positions of another length) or the servo rejects
  ///         the state (e.g. non-finite joint positions or Jacobian). An object at or behind
  ///         the camera plane ends the run with ObservationReport::behind_camera.
  const ObservationReport& run(const SnapshotCallback& on_snapshot = {});

  /// The same into a caller-owned report (its snapshot buffers are reused).
  void run(ObservationReport& out, const SnapshotCallback& on_snapshot = {});

  [[nodiscard]] const Params& params() const { return params_; }
  /// The camera's rotation cam_R_base from A = K [cam_R_base | t] (up to scale).
  [[nodiscard]] const Eigen::Matrix3d& camera_rotation() const { return cam_R_base_; }

 private:
  robot::Camera* camera_;
  robot::JointGroup* arm_;
  const robot::ArmKinematics* kinematics_;
  robot::Clock* clock_;
  SnapshotSegmenter* segmenter_;
  servo::Calibration A_;
  Params params_;
  ArmMask arm_mask_;
  Disparity disparity_;
  servo::ViewController controller_;
  Eigen::Matrix3d cam_R_base_;
  Eigen::Vector3d camera_centre_;
  // Per-step storage, sized in the constructor.
  Eigen::VectorXd q_, dq_, q_min_, q_max_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_;
  robot::Frame frame_;
  cv::Mat excluded_, disparity_image_;
  Segmentation segmentation_;
  ObservationReport report_;
};

}  // namespace sensorimotor
