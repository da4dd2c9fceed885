#pragma once
/// \file
/// The body-definition step of 000 §III-D: visuomotor correlation decides what to remember.

#include <sensorimotor/body/fast_motion.hpp>
#include <sensorimotor/body/view_shift_estimator.hpp>
#include <sensorimotor/correlation/sliding_pearson.hpp>
#include <sensorimotor/logpolar/log_polar_segmenter.hpp>
#include <sensorimotor/memory/visuomotor_memory.hpp>
#include <sensorimotor/saliency/motion_saliency.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace sensorimotor {

/// What BodyDefinition::observe() did with one frame. Copies are deep (DeepMat).
struct BodyObservation {
  bool sampled = false;               ///< a correlation sample was taken with this frame (every Δt_c)
  bool head_moving = false;           ///< at the last sample V_h exceeded Params::head_still_speed
  double arm_speed = 0.0;             ///< V_a = |q̇_a| at the last sample, q units/s (eq. 8)
  std::optional<double> correlation;  ///< C(t) of the best candidate at the last sample (eq. 12)
  std::optional<int> region_id;       ///< its moving region (Params::use_regions)
  cv::Point2d point;                  ///< its salient point X_s, px (the cut point, Params::cut_band, once a record was tried)
  bool stored = false;                ///< a record joined the memory with this frame
  DeepMat blob_mask;                  ///< when stored: the blob, CV_8UC1 of the frame's size (255 inside); else empty
  OpponentChannel blob_channel = OpponentChannel::I;  ///< when stored: the channel that cut it
  double blob_error = 0.0;            ///< when stored: its normalised segmentation error, [0, 1]
};

/// Body definition by visuomotor correlation (000 §III-A–D, Fig. 3).
///
/// Every frame updates the motion saliency (eq. 1–3). Every sampling interval Δt_c the arm
/// speed V_a = |q̇_a| (eq. 8, from the postures of consecutive samples) and the speed V_s of
/// each candidate enter one sliding Pearson correlation C(t) per candidate over the last N_c
/// samples (eq. 12–14). V_s, px/s: for a region seen at both ends of the interval, its
/// displacement over the interval divided by Δt_c, |X_s(t) − X_s(t − Δt_c)| / Δt_c; otherwise
/// the mean of the per-frame |Ẋ_s| (eq. 3) over the frames of the interval, counting 0 for a
/// frame in which its point was held (did not move).
/// The candidate with the highest C(t) is stored when
///   C(t) ≥ threshold (0.8, §IV-A) and the head is still (V_h ≤ head_still_speed, §IV-B),
/// by segmenting the blob around its salient point on a log-polar grid (eq. 4–7) and adding
/// {X_s, V_s, I_b, q_h, q_a, V_a, t, C} to the visuomotor memory (§III-D).
///
/// Beyond the paper (each a Params field, documented in docs/body.md):
/// - Candidates (use_regions): every tracked moving region of the saliency module is a
///   candidate with its own window, so a person moving a ball beside the arm no longer pulls
///   one centre of mass between them (§IV-B, Table IV). A region's window starts empty when
///   it appears and it needs N_c samples of its own. Without use_regions the single candidate
///   is the paper's X_s (eq. 2) with V_s = |Ẋ_s| (eq. 3).
/// - Stillness agreement: the body does not move while the arm rests. A candidate that moved
///   faster than rest_image_speed during a sample of its window whose V_a was at most
///   rest_arm_speed is not stored (something else that moves at times with the arm).
/// - Cut point (cut_band): the blob is cut, and the record's X_s taken, not at the region's
///   centre of mass but at the centre of its fast-moving part (fast_motion_centre(): the
///   pixels of the region's box, grown by 8 px, whose I_f exceeds cut_difference, opened by a
///   square of side 2 · cut_band + 1), when at least 20 such pixels are left. A region that
///   merges the arm with a person next to it (walking behind it, or uncovered by it) has its
///   centre of mass between the two, often on the person; the arm's edges move 5–15 px a
///   frame, the person's 1–4 px, so the fast part lies on the arm.
/// - Blob check: a blob with fewer than min_blob_pixels pixels or a normalised log-polar
///   error above max_blob_error is not stored (the blob perception failed, e.g. a point on
///   the border of a thin link or at the edge of the view). A point closer than
///   border_margin to the frame's edge is not cut at all: most of its log-polar rays leave
///   the frame, and what is left is mostly whatever else is at the edge.
/// - Head motion clears every window (§IV-B: "neglected the motion saliency when the head
///   was turning"); storing resumes once N_c still samples have refilled them.
/// - View shift (learn_view_shift): every sample's gray frame and q_h also feed a
///   ViewShiftEstimator, which learns the head's image Jacobian J_x_qh from how the view
///   slides while the head turns (for VisuomotorMemory::anticipate_compensated); frames under
///   8×8 px after its downscale teach it nothing.
///
/// Units: V_s px/s; V_a, V_h in the units of q per s (rad/s or normalised/s; C(t) does not
/// depend on them); time s; points px (x right, y down).
///
/// Once running (each path taken once: the first frame, the first record, the first view-shift
/// pair) observe() allocates nothing: candidates come from a pool of max_regions, the memory's
/// image buffers are reserved for the log-polar window, the blob mask has a buffer of its own.
/// Not copyable (its saliency and segmenter are not); movable.
class BodyDefinition {
 public:
  struct Params {
    /// The saliency module's defaults, but regions are held for 2 s (60 frames at 30 Hz) and
    /// re-found within 60 px, so an arm keeps its window across the pause between two moves.
    MotionSaliency::Params saliency = default_saliency();
    LogPolarSegmenter::Params logpolar;
    VisuomotorMemory::Params memory;
    std::size_t window = 10;           ///< N_c, samples (000 Table II), in [2, SlidingPearson::Params::max_window]
    double sampling_interval = 0.1;    ///< Δt_c, s (000 Table II)
    double threshold = 0.8;            ///< C(t) needed to store (000 §IV-A)
    double head_still_speed = 0.02;    ///< V_h above this: the head moves, q units/s (>= 0)
    double min_arm_speed = 1e-3;       ///< no record while V_a is below this, q units/s (>= 0)
    double min_record_interval = 0.0;  ///< s between two records (0: every sample, as the paper)
    bool use_regions = true;           ///< per-region candidates (beyond the paper) or the single X_s
    double rest_arm_speed = 0.05;      ///< V_a at or below this: the arm rests, q units/s (>= 0)
    double rest_image_speed = 30.0;    ///< faster than this while the arm rests: not the body, px/s (>= 0)
    int min_blob_pixels = 40;          ///< smallest blob stored, px (>= 1)
    double max_blob_error = 0.10;      ///< largest normalised log-polar error stored, [0, 1]
    double border_margin = 20.0;       ///< no record for a point closer than this to the frame's edge, px (>= 0)
    int cut_band = 4;                  ///< b of the cut point's opening, px, in [0, 100] (0: the region's centre of mass)
    double cut_difference = 20.0;      ///< I_f above which a pixel moves for the cut point, grey levels (finite)
    bool learn_view_shift = true;      ///< feed view_shift() at every sample
    ViewShiftEstimator::Params view_shift;  ///< its parameters (head_joints from memory)
    /// \throws InvalidArgument naming the offending field.
    void validate() const;
    /// MotionSaliency::Params with region_hold_frames = 60 and region_gate = 60.
    static MotionSaliency::Params default_saliency();
  };

  /// \throws InvalidArgument when `params` is invalid.
  explicit BodyDefinition(const Params& params);

  /// One camera frame with the postures read at its time.
  /// \param frame BGR CV_8UC3, every frame of one size.
  /// \param stamp s, increasing.
  /// \param q_h head posture, Params::memory.head_joints elements, finite.
  /// \param q_a arm posture, Params::memory.arm_joints elements, finite.
  /// \returns what was done, valid until the next call (copy it to keep it: copies are deep,
  /// or use the overload below).
  /// \throws InvalidArgument on a bad frame, stamp or posture.
  const BodyObservation& observe(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h,
                                 const Eigen::VectorXd& q_a);

  /// The same, written into the caller-owned `out`, which later calls do not touch (its
  /// buffers are reused, see DeepMat).
  /// \throws InvalidArgument as observe(); `out` is then unchanged.
  void observe(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a,
               BodyObservation& out) {
    out = observe(frame, stamp, q_h, q_a);
  }

  [[nodiscard]] const VisuomotorMemory& memory() const { return memory_; }
  [[nodiscard]] VisuomotorMemory& memory() { return memory_; }
  [[nodiscard]] const MotionSaliency& saliency() const { return saliency_; }
  /// The head's image shift learned so far (Params::learn_view_shift).
  [[nodiscard]] const ViewShiftEstimator& view_shift() const { return view_shift_; }
  [[nodiscard]] const BodyObservation& last() const { return last_; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// Forgets frames, windows and candidates (not the memory nor the view shift learned): the
  /// next frame starts afresh.
  void reset();

 private:
  struct Candidate {
    int id = 0;                       // region id (0: the single centre of mass)
    SlidingPearson pearson;           // C(t) of eq. (12) over (V_s, V_a)
    std::vector<double> speeds;       // V_s of the samples in the window, oldest first
    std::vector<double> arm_speeds;   // V_a of the same samples
    double speed_sum = 0.0;           // V_s summed over the frames of the current interval
    int frames = 0;                   // frames of the current interval
    bool fresh_at_sample = false;     // seen at the last sample
    cv::Point2d position_at_sample;   // its position then
    explicit Candidate(std::size_t window) : pearson(SlidingPearson::Params{window, 0.0}) {
      speeds.reserve(window + 1);
      arm_speeds.reserve(window + 1);
    }
    void restart(int region);  // as a new candidate for `region`, keeping the storage
  };

  void sample(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a);
  [[nodiscard]] bool moved_at_rest(const Candidate& c) const;
  void store(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a,
             cv::Point2d point, double speed, double arm_speed, double correlation);

  Params params_;
  MotionSaliency saliency_;
  LogPolarSegmenter segmenter_;
  VisuomotorMemory memory_;
  ViewShiftEstimator view_shift_;
  std::vector<Candidate> pool_;     // max(1, max_regions) candidates, allocated once
  std::vector<int> candidates_;     // pool indices of the tracked candidates, in the order they appeared
  std::vector<int> free_;           // pool indices not in use
  VisuomotorRecord record_;         // the record being stored
  cv::Mat blob_mask_;               // behind last_.blob_mask
  FastMotionScratch fast_scratch_;  // the cut point's buffers
  std::optional<double> last_sample_;
  std::optional<double> last_record_;
  Eigen::VectorXd q_h_sample_, q_a_sample_;
  BodyObservation last_;
};

}  // namespace sensorimotor
