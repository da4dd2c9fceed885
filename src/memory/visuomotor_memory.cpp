#include <sensorimotor/memory/visuomotor_memory.hpp>

#include <sensorimotor/core/storage.hpp>
#include <sensorimotor/core/validate.hpp>

#include <Eigen/QR>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

namespace sensorimotor {
namespace {

constexpr double kMaxPixel = 1e7;  // |X_s|, |crop_offset| bound: keeps cvRound and sums in int
constexpr const char* kFormatName = "sensorimotor.VisuomotorMemory";

// Nearest-posture scan over slots [begin, end). Postures are stored joint-major: joint r of
// slot j is packed[r * stride + j], so each joint is one contiguous row over the slots and
// the distance sum vectorises across slots. Slots go by blocks of 64 whose squared
// distances accumulate on the stack, joint after joint (head rows, then the arm rows of
// eq. 20 when `packed_a` is not null); then the block's minimum updates (best, best_slot),
// `<=` handing ties to the later slot.
void scan(const double* packed_h, Eigen::Index dh, const double* q_h, const double* packed_a, Eigen::Index da,
          const double* q_a, std::size_t stride, std::size_t begin, std::size_t end, double& best,
          std::size_t& best_slot) {
  constexpr std::size_t block = 64;
  alignas(64) double d2[block];
  const auto accumulate = [&d2](const double* row, double q, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      const double t = row[k] - q;
      d2[k] += t * t;
    }
  };
  const Eigen::Index rows_a = packed_a != nullptr ? da : 0;
  for (std::size_t base = begin; base < end; base += block) {
    const std::size_t n = std::min(block, end - base);
    std::fill(d2, d2 + n, 0.0);
    for (Eigen::Index r = 0; r < dh; ++r) accumulate(packed_h + static_cast<std::size_t>(r) * stride + base, q_h[r], n);
    for (Eigen::Index r = 0; r < rows_a; ++r) accumulate(packed_a + static_cast<std::size_t>(r) * stride + base, q_a[r], n);
    for (std::size_t k = 0; k < n; ++k) {
      if (d2[k] <= best) {
        best = d2[k];
        best_slot = base + k;
      }
    }
  }
}

void check_posture(const Eigen::VectorXd& q, Eigen::Index n, const char* function, std::string_view argument) {
  check::vector_size(q, n, function, argument);
  check::finite(q, function, argument);
}

void check_frame_size(cv::Size frame_size, const char* function) {
  if (frame_size.width <= 0 || frame_size.height <= 0) {
    check::fail(function, "frame_size", "must be positive", check::to_text(frame_size));
  }
  // The anticipated image and mask are allocated at this size (8192 x 8192: 256 MB).
  if (static_cast<long long>(frame_size.width) * frame_size.height > VisuomotorMemory::max_frame_pixels) {
    check::fail(function, "frame_size", "must have at most " + std::to_string(VisuomotorMemory::max_frame_pixels) + " pixels",
                check::to_text(frame_size));
  }
}

// The checks of one record with bare field names (no string is built unless one fails).
void check_record_fields(const VisuomotorRecord& r, const VisuomotorMemory::Params& p, const char* function) {
  check::in_range(r.salient_point.x, -kMaxPixel, kMaxPixel, function, "salient_point.x");
  check::in_range(r.salient_point.y, -kMaxPixel, kMaxPixel, function, "salient_point.y");
  check::non_negative(r.salient_speed, function, "salient_speed");
  check::image_type(r.body_image, CV_8UC3, function, "body_image");
  check::image_type_size(r.body_mask, CV_8UC1, r.body_image.size(), function, "body_mask");
  check::in_range(r.crop_offset.x, -kMaxPixel, kMaxPixel, function, "crop_offset.x");
  check::in_range(r.crop_offset.y, -kMaxPixel, kMaxPixel, function, "crop_offset.y");
  check_posture(r.head_posture, p.head_joints, function, "head_posture");
  check_posture(r.arm_posture, p.arm_joints, function, "arm_posture");
  check::non_negative(r.arm_speed, function, "arm_speed");
  check::finite(r.time_s, function, "time_s");
  check::in_range(r.correlation, -1.0, 1.0, function, "correlation");
}

// The same, the failing field named `prefix` + field (e.g. "record.salient_speed"): a valid
// record costs no allocation, so add() stays allocation-free.
void check_record(const VisuomotorRecord& r, const VisuomotorMemory::Params& p, const char* function,
                  const std::string& prefix) {
  try {
    check_record_fields(r, p, function);
  } catch (const InvalidArgument& e) {
    std::string message = e.what();  // "<function>: <field> ..."
    message.insert(std::char_traits<char>::length(function) + 2, prefix);
    throw InvalidArgument(message);
  }
}

// Copies `src` into the grow-only `buffer` and points `view` at the copy.
void copy_into(const cv::Mat& src, cv::Mat& buffer, cv::Mat& view) {
  if (buffer.empty() || buffer.type() != src.type() || src.rows > buffer.rows || src.cols > buffer.cols) {
    buffer.create(std::max(src.rows, buffer.rows), std::max(src.cols, buffer.cols), src.type());
  }
  cv::Mat target = buffer(cv::Rect(0, 0, src.cols, src.rows));
  src.copyTo(target);
  view = target;
}

// --- FileStorage reading helpers: every missing or mistyped node is an InvalidArgument. ---

constexpr const char* kLoad = "VisuomotorMemory::load";

double read_real(const cv::FileNode& node, const std::string& name) {
  if (node.empty() || !(node.isReal() || node.isInt())) check::fail(kLoad, name, "must be a number", "none");
  return static_cast<double>(node);
}

int read_int(const cv::FileNode& node, const std::string& name) {
  if (node.empty() || !node.isInt()) check::fail(kLoad, name, "must be an integer", "none");
  return static_cast<int>(node);
}

cv::Mat read_mat(const cv::FileNode& node, const std::string& name) {
  if (node.empty() || !node.isMap()) check::fail(kLoad, name, "must be a matrix", "none");
  // cv::read allocates rows x cols before it reads the data: a mutated size would ask for
  // gigabytes. Every element must be present in the file, so rows * cols <= the data's length.
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 0 || static_cast<int>(cols) < 0) {
    check::fail(kLoad, name, "must be a matrix with integer rows and cols >= 0", "another node");
  }
  const double elements = static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols);
  const double stored = data.isSeq() ? static_cast<double>(data.size()) : 0.0;
  if (elements > stored) {
    check::fail(kLoad, name, "must hold rows * cols elements in its data",
                check::to_text(elements) + " elements for " + check::to_text(stored) + " stored");
  }
  cv::Mat m;
  node >> m;
  return m;
}

Eigen::VectorXd read_vector(const cv::FileNode& node, const std::string& name) {
  const cv::Mat m = read_mat(node, name);
  if (m.type() != CV_64FC1 || (m.rows != 1 && !m.empty())) {
    check::fail(kLoad, name, "must be a 1xn CV_64F matrix",
                std::to_string(m.rows) + "x" + std::to_string(m.cols) + " " + cv::typeToString(m.type()));
  }
  // A 0 x n matrix is empty but keeps its n columns: no element to read.
  Eigen::VectorXd v(m.empty() ? 0 : m.cols);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = m.at<double>(0, static_cast<int>(i));
  return v;
}

cv::Point2d read_point2d(const cv::FileNode& node, const std::string& name) {
  if (node.empty() || !node.isSeq() || node.size() != 2) check::fail(kLoad, name, "must be a [x, y] pair", "another node");
  return {read_real(node[0], name + ".x"), read_real(node[1], name + ".y")};
}

cv::Point read_point(const cv::FileNode& node, const std::string& name) {
  if (node.empty() || !node.isSeq() || node.size() != 2) check::fail(kLoad, name, "must be a [x, y] pair", "another node");
  return {read_int(node[0], name + ".x"), read_int(node[1], name + ".y")};
}

void write_vector(cv::FileStorage& fs, const char* name, const Eigen::VectorXd& v) {
  // A 1xn CV_64F header over the vector's storage (written, never modified).
  const cv::Mat m(1, static_cast<int>(v.size()), CV_64F, const_cast<double*>(v.data()));
  fs << name << m;
}

}  // namespace

void VisuomotorMemory::Params::validate() const {
  constexpr const char* f = "VisuomotorMemory::Params::validate";
  if (capacity < 1 || capacity > max_capacity) {
    check::fail(f, "capacity", "must be in [1, " + std::to_string(max_capacity) + "]", std::to_string(capacity));
  }
  for (const auto& [joints, name] : {std::pair{head_joints, "head_joints"}, std::pair{arm_joints, "arm_joints"}}) {
    if (joints < 1 || joints > max_joints) {
      check::fail(f, name, "must be in [1, " + std::to_string(max_joints) + "]", std::to_string(joints));
    }
  }
  // The packed postures (two copies) stay small: capacity * joints <= max_posture_elements.
  const std::size_t elements = capacity * static_cast<std::size_t>(head_joints + arm_joints);
  if (elements > max_posture_elements) {
    check::fail(f, "capacity * (head_joints + arm_joints)", "must be <= " + std::to_string(max_posture_elements),
                std::to_string(elements));
  }
}

VisuomotorMemory::VisuomotorMemory() : VisuomotorMemory(Params{}) {}

VisuomotorMemory::VisuomotorMemory(const Params& params)
    : params_((params.validate(), params)),
      heads_(JointMajor::Zero(params.head_joints, static_cast<Eigen::Index>(params.capacity))),
      arms_(JointMajor::Zero(params.arm_joints, static_cast<Eigen::Index>(params.capacity))),
      slots_(params.capacity),
      image_buffers_(params.capacity),
      mask_buffers_(params.capacity) {
  for (VisuomotorRecord& slot : slots_) {
    slot.head_posture = Eigen::VectorXd::Zero(params.head_joints);
    slot.arm_posture = Eigen::VectorXd::Zero(params.arm_joints);
  }
}

VisuomotorMemory::VisuomotorMemory(const VisuomotorMemory& other)
    : params_(other.params_),
      heads_(other.heads_),
      arms_(other.arms_),
      slots_(other.slots_),
      image_buffers_(other.image_buffers_.size()),
      mask_buffers_(other.mask_buffers_.size()),
      size_(other.size_),
      next_(other.next_) {
  for (std::size_t j = 0; j < image_buffers_.size(); ++j) {
    image_buffers_[j] = other.image_buffers_[j].clone();
    mask_buffers_[j] = other.mask_buffers_[j].clone();
  }
  rebind_views();
}

VisuomotorMemory& VisuomotorMemory::operator=(const VisuomotorMemory& other) {
  if (this != &other) {
    VisuomotorMemory copy(other);
    *this = std::move(copy);
  }
  return *this;
}

// Points every slot's image views at this object's own buffers (after a deep copy).
void VisuomotorMemory::rebind_views() {
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    VisuomotorRecord& slot = slots_[j];
    if (slot.body_image.empty()) continue;
    const cv::Rect roi(0, 0, slot.body_image.cols, slot.body_image.rows);
    slot.body_image = image_buffers_[j](roi);
    slot.body_mask = mask_buffers_[j](roi);
  }
}

std::size_t VisuomotorMemory::physical(std::size_t i) const {
  const std::size_t start = full() ? next_ : 0;
  const std::size_t j = start + i;
  return j >= params_.capacity ? j - params_.capacity : j;
}

std::size_t VisuomotorMemory::logical(std::size_t slot) const {
  const std::size_t start = full() ? next_ : 0;
  return slot >= start ? slot - start : slot + params_.capacity - start;
}

// Stores a validated record. Every double gets + 0.0, which turns −0.0 into +0.0 and changes
// nothing else: cv::FileStorage writes zeros unsigned, so this keeps save/load bit-exact.
void VisuomotorMemory::store(const VisuomotorRecord& record) {
  const std::size_t j = next_;
  VisuomotorRecord& slot = slots_[j];
  copy_into(record.body_image, image_buffers_[j], slot.body_image);
  copy_into(record.body_mask, mask_buffers_[j], slot.body_mask);
  slot.salient_point = {record.salient_point.x + 0.0, record.salient_point.y + 0.0};
  slot.salient_speed = record.salient_speed + 0.0;
  slot.crop_offset = record.crop_offset;
  slot.head_posture.array() = record.head_posture.array() + 0.0;  // same size: no allocation
  slot.arm_posture.array() = record.arm_posture.array() + 0.0;
  slot.arm_speed = record.arm_speed + 0.0;
  slot.time_s = record.time_s + 0.0;
  slot.correlation = record.correlation + 0.0;
  heads_.col(static_cast<Eigen::Index>(j)) = slot.head_posture;  // a column of the row-major matrix: strided
  arms_.col(static_cast<Eigen::Index>(j)) = slot.arm_posture;
  next_ = j + 1 == params_.capacity ? 0 : j + 1;
  if (size_ < params_.capacity) ++size_;
}

void VisuomotorMemory::add(const VisuomotorRecord& record) {
  check_record(record, params_, "VisuomotorMemory::add", "record.");
  store(record);
}

void VisuomotorMemory::reserve_images(cv::Size max_crop) {
  constexpr const char* f = "VisuomotorMemory::reserve_images";
  if (max_crop.width <= 0 || max_crop.height <= 0 || max_crop.width > 4096 || max_crop.height > 4096) {
    check::fail(f, "max_crop", "must be positive and at most 4096x4096", check::to_text(max_crop));
  }
  const auto grow = [&max_crop](cv::Mat& buffer, int type, cv::Mat& view) {
    if (!buffer.empty() && buffer.cols >= max_crop.width && buffer.rows >= max_crop.height) return;
    cv::Mat grown(std::max(max_crop.height, buffer.rows), std::max(max_crop.width, buffer.cols), type);
    if (!view.empty()) {  // the slot's record moves into the new buffer
      cv::Mat target = grown(cv::Rect(0, 0, view.cols, view.rows));
      view.copyTo(target);
      view = target;
    }
    buffer = grown;
  };
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    grow(image_buffers_[j], CV_8UC3, slots_[j].body_image);
    grow(mask_buffers_[j], CV_8UC1, slots_[j].body_mask);
  }
}

void VisuomotorMemory::clear() {
  size_ = 0;
  next_ = 0;
}

const VisuomotorRecord& VisuomotorMemory::record(std::size_t i) const {
  if (i >= size_) {
    check::fail("VisuomotorMemory::record", "i", "must be < size() = " + std::to_string(size_), std::to_string(i));
  }
  return slots_[physical(i)];
}

std::size_t VisuomotorMemory::nearest_slot(const JointMajor& first, const double* q_first, const JointMajor* second,
                                           const double* q_second) const {
  const std::size_t start = full() ? next_ : 0;
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_slot = start;
  // Oldest to newest: [start, end of the filled part) then [0, start).
  const std::size_t stride = params_.capacity;
  const double* packed_second = second != nullptr ? second->data() : nullptr;
  const Eigen::Index rows_second = second != nullptr ? second->rows() : 0;
  scan(first.data(), first.rows(), q_first, packed_second, rows_second, q_second, stride, start,
       full() ? params_.capacity : size_, best, best_slot);
  scan(first.data(), first.rows(), q_first, packed_second, rows_second, q_second, stride, 0, start, best, best_slot);
  return logical(best_slot);
}

std::optional<std::size_t> VisuomotorMemory::nearest_head(const Eigen::VectorXd& q_h) const {
  check_posture(q_h, params_.head_joints, "VisuomotorMemory::nearest_head", "q_h");
  if (size_ == 0) return std::nullopt;
  return nearest_slot(heads_, q_h.data(), nullptr, nullptr);
}

std::optional<std::size_t> VisuomotorMemory::nearest_posture(const Eigen::VectorXd& q_h,
                                                             const Eigen::VectorXd& q_a) const {
  check_posture(q_h, params_.head_joints, "VisuomotorMemory::nearest_posture", "q_h");
  check_posture(q_a, params_.arm_joints, "VisuomotorMemory::nearest_posture", "q_a");
  if (size_ == 0) return std::nullopt;
  return nearest_slot(heads_, q_h.data(), &arms_, q_a.data());
}

std::optional<std::size_t> VisuomotorMemory::nearest_arm(const Eigen::VectorXd& q_a) const {
  check_posture(q_a, params_.arm_joints, "VisuomotorMemory::nearest_arm", "q_a");
  if (size_ == 0) return std::nullopt;
  return nearest_slot(arms_, q_a.data(), nullptr, nullptr);
}

std::optional<Eigen::VectorXd> VisuomotorMemory::recall_arm(const Eigen::VectorXd& q_h_command) const {
  Eigen::VectorXd q_a;
  if (!recall_arm(q_h_command, q_a)) return std::nullopt;
  return q_a;
}

bool VisuomotorMemory::recall_arm(const Eigen::VectorXd& q_h_command, Eigen::VectorXd& q_a) const {
  check_posture(q_h_command, params_.head_joints, "VisuomotorMemory::recall_arm", "q_h_command");
  const std::optional<std::size_t> k = nearest_head(q_h_command);  // eq. (16)-(17)
  if (!k) return false;
  q_a = slots_[physical(*k)].arm_posture;  // eq. (15)
  return true;
}

bool VisuomotorMemory::anticipate(const Eigen::VectorXd& q_h_command, const Eigen::VectorXd& q_a_command,
                                  cv::Size frame_size, Anticipation& out) const {
  constexpr const char* function = "VisuomotorMemory::anticipate";
  check_posture(q_h_command, params_.head_joints, function, "q_h_command");
  check_posture(q_a_command, params_.arm_joints, function, "q_a_command");
  check_frame_size(frame_size, function);
  if (size_ == 0) return false;
  out.record_index = nearest_slot(heads_, q_h_command.data(), &arms_, q_a_command.data());  // eq. (19)-(20)
  const VisuomotorRecord& k = slots_[physical(out.record_index)];
  paste(k, k.salient_point, frame_size, out);  // eq. (18)
  return true;
}

// I_b^p: the record's crop pasted with X_s at `at` on a black frame, clipped to it.
void VisuomotorMemory::paste(const VisuomotorRecord& r, cv::Point2d at, cv::Size frame_size, Anticipation& out) const {
  out.predicted_point = at;
  out.image.create(frame_size, CV_8UC3);
  out.mask.create(frame_size, CV_8UC1);
  out.image.setTo(cv::Scalar::all(0));
  out.mask.setTo(cv::Scalar::all(0));
  // A (corrected) point beyond ±1e9 px pastes nothing, and would overflow cvRound's int.
  if (!(std::abs(at.x) <= 1e9 && std::abs(at.y) <= 1e9)) return;
  const cv::Point top_left(cvRound(at.x) + r.crop_offset.x, cvRound(at.y) + r.crop_offset.y);
  const cv::Rect placed(top_left, r.body_image.size());
  const cv::Rect visible = placed & cv::Rect(cv::Point(0, 0), frame_size);
  if (visible.area() > 0) {
    const cv::Rect source(visible.tl() - top_left, visible.size());
    r.body_image(source).copyTo(out.image(visible), r.body_mask(source));
    r.body_mask(source).copyTo(out.mask(visible));
  }
}

Eigen::MatrixXd VisuomotorMemory::posture_slope(const Eigen::MatrixXd* J_x_qh) const {
  const Eigen::Index nh = J_x_qh != nullptr ? 0 : params_.head_joints, na = params_.arm_joints;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(size_), 1 + nh + na);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(size_), 2);
  for (std::size_t i = 0; i < size_; ++i) {
    const VisuomotorRecord& r = slots_[physical(i)];
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    Eigen::Vector2d x(r.salient_point.x, r.salient_point.y);
    if (J_x_qh != nullptr) x -= *J_x_qh * r.head_posture;
    A(row, 0) = 1.0;
    if (nh > 0) A.block(row, 1, 1, nh) = r.head_posture.transpose();
    A.block(row, 1 + nh, 1, na) = r.arm_posture.transpose();
    Y.row(row) = x.transpose();
  }
  // Least squares, minimum norm when rank deficient; row 0 of the solution is c.
  return A.completeOrthogonalDecomposition().solve(Y).bottomRows(nh + na).transpose();
}

std::optional<Anticipation> VisuomotorMemory::anticipate_linear(const Eigen::VectorXd& q_h_command,
                                                                const Eigen::VectorXd& q_a_command,
                                                                cv::Size frame_size) const {
  std::optional<Anticipation> out = anticipate(q_h_command, q_a_command, frame_size);  // checks the input
  const Eigen::Index nh = params_.head_joints, na = params_.arm_joints, n = nh + na;
  if (!out || static_cast<Eigen::Index>(size_) < n + 2) return out;
  const VisuomotorRecord& k = slots_[physical(out->record_index)];
  Eigen::VectorXd dq(n);
  dq << q_h_command - k.head_posture, q_a_command - k.arm_posture;
  const Eigen::Vector2d shift = posture_slope(nullptr) * dq;  // Ĵ of X_s ≈ c + Ĵ [q_h, q_a]
  if (!shift.allFinite()) {  // postures near 1e308 overflow the posture difference or the fit
    check::fail("VisuomotorMemory::anticipate_linear", "q_h_command, q_a_command", "must give a finite predicted point",
                "a correction of (" + check::to_text(shift.x()) + ", " + check::to_text(shift.y()) + ")");
  }
  paste(k, k.salient_point + cv::Point2d(shift.x(), shift.y()), frame_size, *out);
  return out;
}

std::optional<Anticipation> VisuomotorMemory::anticipate_compensated(const Eigen::VectorXd& q_h_command,
                                                                    const Eigen::VectorXd& q_a_command,
                                                                    const Eigen::MatrixXd& J_x_qh,
                                                                    cv::Size frame_size) const {
  constexpr const char* function = "VisuomotorMemory::anticipate_compensated";
  check_posture(q_h_command, params_.head_joints, function, "q_h_command");
  check_posture(q_a_command, params_.arm_joints, function, "q_a_command");
  check::matrix_size(J_x_qh, 2, params_.head_joints, function, "J_x_qh");
  check::finite(J_x_qh, function, "J_x_qh");
  check_frame_size(frame_size, function);
  if (size_ == 0) return std::nullopt;
  Anticipation out;
  out.record_index = nearest_slot(arms_, q_a_command.data(), nullptr, nullptr);
  const VisuomotorRecord& anchor = slots_[physical(out.record_index)];
  Eigen::Vector2d shift = J_x_qh * (q_h_command - anchor.head_posture);
  if (static_cast<Eigen::Index>(size_) >= params_.arm_joints + 2) {
    shift += posture_slope(&J_x_qh) * (q_a_command - anchor.arm_posture);  // Ĵ_a of X_s − J_x_qh q_h ≈ c + Ĵ_a q_a
  }
  if (!shift.allFinite()) {  // postures near 1e308 overflow the posture difference or the fit
    check::fail(function, "q_h_command, q_a_command", "must give a finite predicted point",
                "a correction of (" + check::to_text(shift.x()) + ", " + check::to_text(shift.y()) + ")");
  }
  paste(anchor, anchor.salient_point + cv::Point2d(shift.x(), shift.y()), frame_size, out);
  return out;
}

std::optional<Anticipation> VisuomotorMemory::anticipate(const Eigen::VectorXd& q_h_command,
                                                         const Eigen::VectorXd& q_a_command,
                                                         cv::Size frame_size) const {
  Anticipation out;
  if (!anticipate(q_h_command, q_a_command, frame_size, out)) return std::nullopt;
  return out;
}

void VisuomotorMemory::save(const std::string& path) const {
  cv::FileStorage fs;
  detail::storage::open_for_writing(fs, path, "VisuomotorMemory::save");
  fs << "format" << kFormatName;
  fs << "version" << format_version;
  fs << "capacity" << static_cast<int>(params_.capacity);
  fs << "head_joints" << static_cast<int>(params_.head_joints);
  fs << "arm_joints" << static_cast<int>(params_.arm_joints);
  fs << "records" << "[";
  for (std::size_t i = 0; i < size_; ++i) {
    const VisuomotorRecord& r = record(i);
    fs << "{";
    fs << "salient_point" << "[" << r.salient_point.x << r.salient_point.y << "]";
    fs << "salient_speed" << r.salient_speed;
    fs << "crop_offset" << "[" << r.crop_offset.x << r.crop_offset.y << "]";
    write_vector(fs, "head_posture", r.head_posture);
    write_vector(fs, "arm_posture", r.arm_posture);
    fs << "arm_speed" << r.arm_speed;
    fs << "time_s" << r.time_s;
    fs << "correlation" << r.correlation;
    fs << "body_image" << r.body_image;
    fs << "body_mask" << r.body_mask;
    fs << "}";
  }
  fs << "]";
  fs.release();
}

VisuomotorMemory VisuomotorMemory::load(const std::string& path) {
  cv::FileStorage fs;
  detail::storage::open_for_reading(fs, path, kLoad);
  try {
    detail::storage::check_header(fs, kFormatName, format_version, kLoad);
    Params params;
    const int capacity = read_int(fs["capacity"], "capacity");
    check::at_least(capacity, 1, kLoad, "capacity");
    params.capacity = static_cast<std::size_t>(capacity);
    params.head_joints = read_int(fs["head_joints"], "head_joints");
    params.arm_joints = read_int(fs["arm_joints"], "arm_joints");
    check::at_least(params.head_joints, 1, kLoad, "head_joints");
    check::at_least(params.arm_joints, 1, kLoad, "arm_joints");
    VisuomotorMemory memory(params);

    const cv::FileNode records = fs["records"];
    // XML writes an empty sequence as an empty element, read back as a present NONE node.
    const bool no_records = records.isNone() && !records.empty();
    if (!records.isSeq() && !no_records) {
      check::fail(kLoad, "records", "must be a sequence", records.empty() ? "none" : "another node");
    }
    if (records.size() > params.capacity) {
      check::fail(kLoad, "records", "must hold at most capacity = " + std::to_string(params.capacity) + " records",
                  std::to_string(records.size()));
    }
    for (std::size_t i = 0; i < records.size(); ++i) {
      const cv::FileNode n = records[static_cast<int>(i)];
      const std::string p = "records[" + std::to_string(i) + "].";
      if (!n.isMap()) check::fail(kLoad, "records[" + std::to_string(i) + "]", "must be a map", "another node");
      VisuomotorRecord r;
      r.salient_point = read_point2d(n["salient_point"], p + "salient_point");
      r.salient_speed = read_real(n["salient_speed"], p + "salient_speed");
      r.crop_offset = read_point(n["crop_offset"], p + "crop_offset");
      r.head_posture = read_vector(n["head_posture"], p + "head_posture");
      r.arm_posture = read_vector(n["arm_posture"], p + "arm_posture");
      r.arm_speed = read_real(n["arm_speed"], p + "arm_speed");
      r.time_s = read_real(n["time_s"], p + "time_s");
      r.correlation = read_real(n["correlation"], p + "correlation");
      r.body_image = read_mat(n["body_image"], p + "body_image");
      r.body_mask = read_mat(n["body_mask"], p + "body_mask");
      check_record(r, params, kLoad, p);
      memory.store(r);
    }
    return memory;
  } catch (const cv::Exception& e) {
    check::fail(kLoad, "path", "must name a well-formed visuomotor memory file", "'" + path + "' (" + e.what() + ")");
  }
}

}  // namespace sensorimotor
