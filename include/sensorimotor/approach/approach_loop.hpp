#pragma once
/// \file
/// The approach loop of 002 §3–5: camera → colour blobs → features → naive-Bayes net →
/// deliberation → walk and look-at commands, through the robot interfaces.

#include <sensorimotor/approach/colour_blobs.hpp>
#include <sensorimotor/approach/control.hpp>
#include <sensorimotor/approach/deliberation.hpp>
#include <sensorimotor/approach/ego.hpp>
#include <sensorimotor/approach/face_localiser.hpp>
#include <sensorimotor/bayes/anticipation_features.hpp>
#include <sensorimotor/bayes/discretizer.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>
#include <sensorimotor/robot/camera.hpp>
#include <sensorimotor/robot/clock.hpp>
#include <sensorimotor/robot/joint_group.hpp>
#include <sensorimotor/robot/walking_base.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <functional>
#include <optional>

namespace sensorimotor {

/// What one step of ApproachLoop did.
enum class StepStatus {
  identified,     ///< the helper gave the first identification; the object is localised
  unidentified,   ///< no first identification yet (no answer, or it could not be localised: recovery as for not_localised)
  walking,        ///< a blob was chosen and localised; walk and look-at commands were sent
  arrived,        ///< the stop rule holds (and the gaze is centred): the base is stopped
  paused,         ///< the network was not confident and the helper gave no answer: the base is stopped
  no_candidates,  ///< no blob in the frame: the neck turns to where the object should be now (ζ̂ carried over the motion since)
  not_localised,  ///< the chosen blob gave no localisation (e.g. cut by the border): the neck turns to centre it (or, too close, the base steps back)
  camera_ended,   ///< the camera stream ended
};

/// The walk policies of 002 §5.
enum class WalkPolicy {
  step_by_step,  ///< each displacement is finished before the next frame is taken
  continuous,    ///< the robot walks while the next frame is processed
};

/// One step's record (a plain value: copies are independent).
struct StepReport {
  static constexpr std::size_t max_candidates = ColourBlobDetector::max_blobs_limit;
  StepStatus status = StepStatus::unidentified;
  double stamp = 0.0;            ///< exposure time of the frame, s (robot clock)
  double time = 0.0;             ///< when the step ended, s
  std::size_t candidates = 0;    ///< blobs in the frame
  std::optional<Selection> selection;  ///< the network's eq. (7) (empty on the first step or with no blob)
  bool asked = false;            ///< the helper was asked (the first identification not counted)
  bool answered = false;         ///< … and gave a blob
  std::optional<std::size_t> chosen;  ///< the blob acted on
  std::array<cv::Point2d, max_candidates> centroids{};            ///< F1 of each candidate, px
  std::array<AnticipationVector, max_candidates> features{};      ///< Table 2 features of each candidate
  std::array<Eigen::Matrix<int, 5, 1>, max_candidates> levels{};  ///< their observation levels O_i
  std::array<double, max_candidates> posteriors{};                ///< P(Object = 1 | O), −1 when none
  EgoLocation observed;          ///< ζ̂ of the chosen blob at the frame's time
  ApproachError error;           ///< ê at the time of the command (ζ̂ carried over the motion since the frame)
  robot::PlanarDisplacement command;  ///< the displacement sent (zero when none)
  Eigen::Vector2d neck_target = Eigen::Vector2d::Zero();  ///< the neck position commanded, rad
};

/// How a run ended.
struct ApproachReport {
  bool arrived = false;
  double elapsed = 0.0;           ///< s from the start to the end
  std::size_t steps = 0;
  std::size_t help_requests = 0;  ///< times the helper was asked (the first identification not counted)
  std::size_t selections = 0;     ///< steps with a network selection
  double sum_p_d = 0.0;           ///< Σ p_d over them
  bool camera_ended = false;
};

/// The approach of 002 as a loop over the robot interfaces: a camera on a 2-joint neck (pitch α,
/// yaw β; position-controlled), a walking base taking displacements, and the robot's clock.
///
/// Per step: the neck posture is read and a frame grabbed (its stamp is the exposure time; with
/// a perception delay the frame arrives later); the colour blobs of the frame are found with
/// F1–F5 (Table 1). The motion of G between the last observation and this frame is taken from
/// the commands sent (the ideal constant-velocity robot of §4: each displacement d walked at the
/// walk's mean speeds v, in T = max_i |d_i| / v_i) and anticipates ζ̃ from ζ̂ (constant_velocity_motion,
/// anticipate). Each blob's centroid is projected on the ego-cylinder of radius ζ̂_ρ (F1', Fig.
/// 4), the neck posture that would centre it and the one centring ζ̃ come from the look-at law,
/// and Table 2's features are discretised and fed to the network (eq. 7). The choice is acted on
/// when confident() (or deliberation is off); otherwise the base is stopped and the helper asked
/// (002 Fig. 3), and its answer replaces the choice. The chosen blob's face trapezoid gives ζ̂,
/// carried over the motion made since the frame to the approach error ê (eq. 2). When the stop
/// rule holds and the gaze is centred the base stops; otherwise the walk law (eq. 3), saturated
/// at v, is sent as the displacement u·Δ with Δ the expected perception delay (step-by-step) or
/// `continuous_margin` times it (continuous: "the actual displacement sent considered a larger
/// delay (e.g. 1.5 times the expected value)"; within `step_switch_distance` of the goal the
/// continuous policy switches to step-by-step, §5), and the neck is sent to the posture that
/// centres the object where it will be (eq. 4). The very first identification comes from the
/// helper (§5: "the first detection of the object … provided remotely").
///
/// Recovery (ours; 002 does not say): a chosen blob that cannot be localised — its face cut by
/// the image border, or no trapezoid fitted — gets the neck turned to centre it and no walk
/// command, or, when it runs off the bottom with the neck at its lowest gaze (too close), a step
/// back of v_x · Δ; a frame without blobs turns the neck to where ζ̂, carried over the motion since, puts
/// the object. Without them a slip that pushes the target's face to the border stalled the loop
/// until max_duration (example 05, seed 53 with three times the testbed's walk noise).
///
/// Storage is sized in the constructor and on the first frame: once running a step allocates
/// nothing (tests/approach: a whole approach on an allocation-free robot). The report returned
/// by step() is the loop's own, valid until the next step; step(out) writes into a caller's.
/// The loop holds references to the robot, the net and the discretiser, which must outlive it;
/// it cannot be copied.
class ApproachLoop {
 public:
  struct Params {
    WalkPolicy policy = WalkPolicy::step_by_step;
    EgoLocation desired{0.35, 0.0, 0.30, 0.0};  ///< ζ*: the object's localisation seen from the goal
    NeckCamera camera;
    FaceModel face;
    ColourBlobDetector::Params detector;
    WalkLaw::Params walk;
    LookAt::Params look_at;
    DeliberationParams deliberation;
    StopTolerances stop;
    AnticipationParams anticipation;
    robot::PlanarVelocity walk_speed{0.022, 0.04, 0.106};  ///< v: the walk's mean speeds (002 §5), > 0
    double expected_delay = 0.3;        ///< s, the perception delay a displacement is planned for, > 0
    double continuous_margin = 1.5;     ///< continuous: the displacement covers this many delays, >= 1
    double step_switch_distance = 0.1;  ///< m: continuous switches to step-by-step below this ê_ρ, >= 0
    double neck_settle = 0.1;           ///< s waited after a neck command before the next frame, >= 0
    double max_wait = 10.0;             ///< s a step waits at most for the base to stop (step-by-step), > 0
    double poll_interval = 0.02;        ///< s between checks of WalkingBase::moving(), > 0
    double max_duration = 300.0;        ///< s: run() gives up after this long, > 0
    /// \throws InvalidArgument when a field is invalid.
    void validate() const;
  };

  /// Called after every step of run() with its report (valid during the call).
  using StepCallback = std::function<void(const StepReport&)>;

  /// \param discretizer and net must both have 5 features (Table 2) with the same level counts.
  /// \param neck must have 2 joints (α, β).
  /// \throws InvalidArgument on invalid params, feature or level counts that disagree, or a neck
  /// of another size.
  ApproachLoop(robot::Camera& camera, robot::JointGroup& neck, robot::WalkingBase& base, robot::Clock& clock,
               const Discretizer& discretizer, const NaiveBayesNet& net, const Params& params, HelpCallback help = {});
  ApproachLoop(const ApproachLoop&) = delete;
  ApproachLoop& operator=(const ApproachLoop&) = delete;
  ~ApproachLoop() = default;

  /// Forgets the object (the next step asks for the first identification) and the commands sent.
  void reset();

  /// One perception–action step. The report is the loop's own, valid until the next step.
  const StepReport& step();
  /// The same into `out` (no allocation).
  void step(StepReport& out);

  /// Steps until arrival, max_duration or the end of the camera stream; `on_step` sees each report.
  ApproachReport run(const StepCallback& on_step = {});

  /// ζ̂ of the object, if it has been localised.
  [[nodiscard]] std::optional<EgoLocation> observed() const;
  [[nodiscard]] const Params& params() const { return params_; }
  [[nodiscard]] const ColourBlobDetector& detector() const { return detector_; }

 private:
  struct Segment {
    double start = 0.0, end = 0.0;
    robot::PlanarVelocity v;
  };
  static constexpr std::size_t kSegments = 16;

  [[nodiscard]] PlanarMotion commanded_motion(double from, double to) const;
  void record_command(double now, const robot::PlanarDisplacement& d);
  void stop_base(double now);
  void wait_until_ready();
  bool localise(std::size_t blob, EgoLocation& out);
  void act(std::size_t blob, StepReport& out);
  void recover_view(std::size_t blob, const Eigen::Vector2d& neck, double rho, StepReport& out);
  void command_neck(const Eigen::Vector2d& target, double now, StepReport& out);

  robot::Camera* camera_;
  robot::JointGroup* neck_;
  robot::WalkingBase* base_;
  robot::Clock* clock_;
  const Discretizer* discretizer_;
  const NaiveBayesNet* net_;
  Params params_;
  HelpCallback help_;
  ColourBlobDetector detector_;
  FaceLocaliser localiser_;
  WalkLaw walk_;
  LookAt look_at_;

  robot::Frame frame_;
  Eigen::VectorXd q_;                  // neck positions read
  Eigen::VectorXd neck_command_;       // neck position commanded
  Eigen::VectorXd neck_lo_, neck_hi_;  // neck limits
  Eigen::MatrixXi candidates_;         // max_blobs × 5 observation levels
  Eigen::VectorXd posteriors_;
  Eigen::VectorXd feature_;
  Eigen::VectorXi level_;
  StepReport report_;

  bool tracking_ = false;
  EgoLocation last_;          // ζ̂
  BlobFeatures last_blob_;    // F(k−1)
  double last_stamp_ = 0.0;
  std::array<Segment, kSegments> segments_{};
  std::size_t segment_count_ = 0, segment_next_ = 0;
  double motion_end_ = 0.0;       // when the last displacement sent ends (ideal robot)
  double neck_ready_ = 0.0;       // when the last neck command has settled
  bool continuous_now_ = false;   // the continuous policy is in force (not yet switched to step-by-step)
};

}  // namespace sensorimotor
