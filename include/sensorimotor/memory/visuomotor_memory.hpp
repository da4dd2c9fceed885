#pragma once
/// \file
/// Visuomotor memory: a fixed-capacity ring of records, nearest-posture recall and body
/// anticipation (000 §III-D–E, eq. 15-20).

#include <sensorimotor/core/deep_mat.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace sensorimotor {

/// One memorised visuomotor event: what moved with the arm, where, and in which posture.
///
/// 000 §III-D lists {X_s, I_b, q_h, V_a, q_a, V_a}; V_a appears twice (docs/memory.md, "Readings of the paper"). The record
/// keeps X_s, V_s, I_b, q_h, q_a, V_a, the time and the correlation C(t) that stored it.
/// Postures are in whatever units the caller uses consistently (000 uses joint positions
/// normalised to [−1, 1], §IV-A); distances of eq. (17) and (20) are Euclidean in them.
/// Copies are deep (DeepMat images).
struct VisuomotorRecord {
  cv::Point2d salient_point;     ///< X_s, px in the frame it was seen in (x right, y down).
  double salient_speed = 0.0;    ///< V_s = |Ẋ_s|, px/s (>= 0).
  DeepMat body_image;            ///< I_b, a BGR crop of the frame around X_s, CV_8UC3.
  DeepMat body_mask;             ///< Blob pixels of the crop (nonzero = blob), CV_8UC1, size of body_image.
  cv::Point crop_offset;         ///< Crop top-left minus cvRound(X_s), px (usually <= 0).
  Eigen::VectorXd head_posture;  ///< q_h, Params::head_joints elements.
  Eigen::VectorXd arm_posture;   ///< q_a, Params::arm_joints elements.
  double arm_speed = 0.0;        ///< V_a = |q̇_a| (000 eq. 8), posture units/s (>= 0).
  double time_s = 0.0;           ///< When it was stored, s.
  double correlation = 0.0;      ///< C(t) when stored (000 eq. 12), in [−1, 1].
};

/// The body image expected for a motor command (000 eq. 18-20, Fig. 7). Copies are deep.
struct Anticipation {
  cv::Point2d predicted_point;    ///< X_s^p = X_s^{m_k}, px (eq. 18).
  DeepMat image;                  ///< I_b^p: black frame, the stored blob pixels pasted at X_s^p, CV_8UC3.
  DeepMat mask;                   ///< The stored blob mask pasted at the same place, CV_8UC1.
  std::size_t record_index = 0;   ///< k of eq. (19), 0 = oldest record.
};

/// Visuomotor memory: a ring of at most N_l records; when full, adding forgets the oldest.
///
/// Body attraction (000 eq. 15-17): q_a^i = q_a^{m_k}, k = argmin_j |q_h^c − q_h^{m_j}|
/// (eq. 16 writes argmin over i; the index is j: docs/memory.md). Body anticipation (eq. 18-20):
/// k = argmin_j |[q_h^c, q_a^c] − [q_h^{m_j}, q_a^{m_j}]|, X_s^p = X_s^{m_k}, and I_b^p is
/// I_b^{m_k} pasted on a blank frame so that the crop's top-left lands at
/// cvRound(X_s^p) + crop_offset (so a record reproduces the place it was cut from).
/// |·| is the Euclidean norm; equal distances go to the newest record.
///
/// Storage is allocated in the constructor: head and arm postures packed in two matrices,
/// joint-major (each joint one contiguous row over the slots, so a search is one pass over
/// contiguous memory that vectorises across records), and per slot image buffers that only
/// grow, so add() allocates nothing once each slot has held a crop as large as the new one.
/// The record returned by record() is the memory's own (its images are views into those
/// buffers), valid until the record is forgotten or the memory destroyed; a copy of it is
/// deep (DeepMat), and record(i, out) writes one into caller-owned storage. Copies of the
/// memory are deep.
class VisuomotorMemory {
 public:
  /// Parameters. 000 stores 25 records per trial (Exp. 1-2) and 100 for anticipation
  /// (Exp. 3(b)); the default capacity is the latter. Joint counts default to iCub's head
  /// (neck 3 + eyes 3) and arm (shoulder 3, elbow, wrist 3) of 000 Fig. 6.
  struct Params {
    std::size_t capacity = 100;  ///< N_l, records, in [1, max_capacity].
    Eigen::Index head_joints = 6;  ///< Size of q_h, in [1, max_joints].
    Eigen::Index arm_joints = 7;   ///< Size of q_a, in [1, max_joints].

    static constexpr std::size_t max_capacity = 1000000;
    static constexpr Eigen::Index max_joints = 1000;
    /// Largest capacity * (head_joints + arm_joints) (the packed postures, 80 MB).
    static constexpr std::size_t max_posture_elements = 10000000;

    /// \throws InvalidArgument when a field is outside its range or capacity * (head_joints +
    /// arm_joints) exceeds max_posture_elements.
    void validate() const;
  };

  /// Version written by save() and required by load().
  static constexpr int format_version = 1;

  /// Largest frame_size.width * frame_size.height of an anticipation (8192 x 8192).
  static constexpr long long max_frame_pixels = 1LL << 26;

  /// Default parameters.
  VisuomotorMemory();
  /// \throws InvalidArgument when `params` is invalid.
  explicit VisuomotorMemory(const Params& params);
  VisuomotorMemory(const VisuomotorMemory& other);
  VisuomotorMemory& operator=(const VisuomotorMemory& other);
  VisuomotorMemory(VisuomotorMemory&&) noexcept = default;
  VisuomotorMemory& operator=(VisuomotorMemory&&) noexcept = default;
  ~VisuomotorMemory() = default;

  /// Stores a copy of `record` as the newest; forgets the oldest when full. A −0.0 is stored
  /// as +0.0 (so that save/load is bit-exact).
  /// \throws InvalidArgument when a posture has the wrong size or a non-finite element, a
  /// number is not finite, a speed is negative, the correlation is outside [−1, 1], |X_s| or
  /// |crop_offset| exceeds 1e7 px, body_image is not a non-empty CV_8UC3 image or body_mask
  /// is not CV_8UC1 of the same size.
  void add(const VisuomotorRecord& record);

  /// Forgets every record (keeps the storage).
  void clear();

  /// Grows every slot's image and mask buffers to hold crops up to `max_crop` (keeping the
  /// records they hold), so that add() allocates nothing for crops that fit. BodyDefinition
  /// reserves its log-polar window (2R + 3 px square). Allocates up to capacity × 4 bytes per
  /// pixel of max_crop.
  /// \throws InvalidArgument when max_crop is not positive or exceeds 4096 x 4096 px.
  void reserve_images(cv::Size max_crop);

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return params_.capacity; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool full() const { return size_ == params_.capacity; }
  [[nodiscard]] const Params& params() const { return params_; }

  /// Record i, 0 = oldest, size() − 1 = newest; valid until it is forgotten (copies are deep).
  /// \throws InvalidArgument when i >= size().
  [[nodiscard]] const VisuomotorRecord& record(std::size_t i) const;

  /// Record i copied into the caller-owned `out`, reusing its buffers (no allocation once they
  /// are as large as the record's).
  /// \throws InvalidArgument when i >= size(); `out` is then unchanged.
  void record(std::size_t i, VisuomotorRecord& out) const { out = record(i); }

  /// k of eq. (16)-(17): the record whose head posture is nearest `q_h`; empty when the
  /// memory is empty. Allocates nothing.
  /// \throws InvalidArgument when q_h has the wrong size or a non-finite element.
  [[nodiscard]] std::optional<std::size_t> nearest_head(const Eigen::VectorXd& q_h) const;

  /// k of eq. (19)-(20): the record whose [q_h, q_a] is nearest; empty when the memory is empty.
  /// \throws InvalidArgument when a posture has the wrong size or a non-finite element.
  [[nodiscard]] std::optional<std::size_t> nearest_posture(const Eigen::VectorXd& q_h,
                                                           const Eigen::VectorXd& q_a) const;

  /// The record whose arm posture is nearest `q_a` (beyond 000: the k of
  /// anticipate_compensated()); empty when the memory is empty. Allocates nothing.
  /// \throws InvalidArgument when q_a has the wrong size or a non-finite element.
  [[nodiscard]] std::optional<std::size_t> nearest_arm(const Eigen::VectorXd& q_a) const;

  /// Body attraction, eq. (15): q_a^{m_k} for the head command `q_h_command`; empty when the
  /// memory is empty.
  /// \throws InvalidArgument as nearest_head().
  [[nodiscard]] std::optional<Eigen::VectorXd> recall_arm(const Eigen::VectorXd& q_h_command) const;

  /// The same into `q_a` (resized to arm_joints; no allocation when it has that size);
  /// returns false, leaving `q_a` unchanged, when the memory is empty.
  /// \throws InvalidArgument as nearest_head().
  bool recall_arm(const Eigen::VectorXd& q_h_command, Eigen::VectorXd& q_a) const;

  /// Body anticipation, eq. (18)-(20), for the command [q_h_command, q_a_command] in a frame of
  /// `frame_size`; the pasted crop is clipped to the frame (it may fall entirely outside:
  /// then the image is all black). Empty when the memory is empty.
  /// \throws InvalidArgument as nearest_posture(), or when frame_size is not positive or has more
  /// than max_frame_pixels pixels.
  [[nodiscard]] std::optional<Anticipation> anticipate(const Eigen::VectorXd& q_h_command,
                                                       const Eigen::VectorXd& q_a_command,
                                                       cv::Size frame_size) const;

  /// The same into `out`, reusing its buffers (no allocation once they have frame_size);
  /// returns false (and leaves `out` untouched) when the memory is empty.
  bool anticipate(const Eigen::VectorXd& q_h_command, const Eigen::VectorXd& q_a_command,
                  cv::Size frame_size, Anticipation& out) const;

  /// Body anticipation with a first-order correction (beyond 000): the record k of eq. (19)
  /// anchors the prediction and the memory's own average visuomotor slope moves it to the
  /// command,
  ///   X^p = X_s^{m_k} + Ĵ ([q_h^c, q_a^c] − [q_h^{m_k}, q_a^{m_k}]),
  /// where Ĵ (2 × (n_h + n_a), px per posture unit) is the least-squares slope of the
  /// stored X_s over the stored postures, X_s ≈ c + Ĵ [q_h, q_a] (minimum-norm solution when
  /// some joint never varied). The nearest record misses by the posture it differs by; the
  /// slope mostly removes the head's part (a shift of the whole view) and much of the arm's.
  /// With fewer than n_h + n_a + 2 records it equals anticipate(). The crop is pasted at X^p.
  /// Allocates (the fit is solved per call; O(N (n_h + n_a)²)). A point beyond ±1e9 px pastes
  /// nothing (an all-black image).
  /// \throws InvalidArgument as anticipate(), or when postures near 1e308 make X^p not finite.
  [[nodiscard]] std::optional<Anticipation> anticipate_linear(const Eigen::VectorXd& q_h_command,
                                                              const Eigen::VectorXd& q_a_command,
                                                              cv::Size frame_size) const;

  /// Body anticipation with the head's image shift known (beyond 000). A head turn moves the
  /// whole view, X ↦ X + J_x_qh Δq_h, so the body's shape in the image depends on the arm
  /// alone: the record k nearest the command in arm posture anchors the prediction,
  ///   k   = argmin_j |q_a^c − q_a^{m_j}|,
  ///   X^p = X_s^{m_k} + J_x_qh (q_h^c − q_h^{m_k}) + Ĵ_a (q_a^c − q_a^{m_k}),
  /// where Ĵ_a (2 × n_a) is the least-squares slope of the head-compensated points
  /// X_s − J_x_qh q_h over the arm postures, X_s − J_x_qh q_h ≈ c + Ĵ_a q_a (minimum norm when
  /// some joint never varied; Ĵ_a = 0 with fewer than n_a + 2 records). J_x_qh comes from the
  /// view's own motion (ViewShiftEstimator in the body module). The crop is pasted at X^p.
  /// Allocates (the fit is solved per call; O(N n_a²)).
  /// \param J_x_qh 2 × head_joints, px per posture unit, finite.
  /// \throws InvalidArgument as anticipate(), or when J_x_qh has the wrong shape or a
  /// non-finite element, or when postures near 1e308 make X^p not finite.
  [[nodiscard]] std::optional<Anticipation> anticipate_compensated(const Eigen::VectorXd& q_h_command,
                                                                   const Eigen::VectorXd& q_a_command,
                                                                   const Eigen::MatrixXd& J_x_qh,
                                                                   cv::Size frame_size) const;

  /// Writes the parameters and every record (oldest first) through cv::FileStorage; the
  /// format follows the extension (.yml/.yaml, .json, .xml, optionally + .gz). Doubles
  /// (written with 17 significant digits) and images round-trip bit for bit.
  /// \throws InvalidArgument when the file cannot be opened for writing.
  void save(const std::string& path) const;

  /// Reads a file written by save() (any format_version-1 file).
  /// \throws InvalidArgument when the file cannot be read, is not a visuomotor memory, has
  /// another format version, or holds an invalid field or record.
  [[nodiscard]] static VisuomotorMemory load(const std::string& path);

 private:
  void paste(const VisuomotorRecord& r, cv::Point2d at, cv::Size frame_size, Anticipation& out) const;
  [[nodiscard]] std::size_t physical(std::size_t i) const;
  [[nodiscard]] std::size_t logical(std::size_t slot) const;
  void store(const VisuomotorRecord& record);
  void rebind_views();

  Params params_;
  using JointMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  JointMajor heads_;  // head_joints x capacity, row = joint over all slots (contiguous), column = slot
  JointMajor arms_;   // arm_joints x capacity
  // Logical index of the record nearest q over the rows of `first` (and of `second` when not
  // null), the newest of equals; the memory must not be empty. No allocation.
  [[nodiscard]] std::size_t nearest_slot(const JointMajor& first, const double* q_first, const JointMajor* second,
                                         const double* q_second) const;
  // Ĵ of (X_s − J_x_qh q_h) ≈ c + Ĵ q over every record: q = [q_h, q_a] and no compensation
  // when J_x_qh is null (2 × (n_h + n_a)), q = q_a otherwise (2 × n_a).
  [[nodiscard]] Eigen::MatrixXd posture_slope(const Eigen::MatrixXd* J_x_qh) const;
  std::vector<VisuomotorRecord> slots_;
  std::vector<cv::Mat> image_buffers_, mask_buffers_;  // per slot, grow only
  std::size_t size_ = 0;
  std::size_t next_ = 0;  // slot written by the next add()
};

}  // namespace sensorimotor
