// Fuzz target: sensorimotor::VisuomotorMemory (memory/visuomotor_memory.hpp), in memory.
//
// Fuzzed Params (including absurd capacities and joint counts), then a sequence of add()
// of fuzzed records (valid or not in every field: NaN, huge points and offsets, empty,
// mistyped or mis-sized images, wrong posture sizes; also re-adding a record the memory
// returned), nearest_head / nearest_posture / nearest_arm, recall_arm, both anticipate()
// overloads, anticipate_linear, anticipate_compensated, record(i), clear, copies and moves.
// A model (a deque of deep copies) gives the expected answer of every call: InvalidArgument
// exactly on a documented violation; otherwise the FIFO contents, the brute-force nearest
// record (ties to the newest), the paste of eq. (18) done pixel by pixel, finite predicted
// points, an independent least-squares slope where it is well conditioned, and copies that
// stay independent of the original.

#include "fuzz_support.hpp"

#include <sensorimotor/memory/visuomotor_memory.hpp>

#include <Eigen/SVD>

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;
using sm::VisuomotorMemory;
using sm::VisuomotorRecord;

namespace {

constexpr double kMaxPixel = 1e7;

bool params_valid(const VisuomotorMemory::Params& p) {
  using P = VisuomotorMemory::Params;
  if (p.capacity < 1 || p.capacity > P::max_capacity || p.head_joints < 1 || p.head_joints > P::max_joints ||
      p.arm_joints < 1 || p.arm_joints > P::max_joints) {
    return false;
  }
  return p.capacity * static_cast<std::size_t>(p.head_joints + p.arm_joints) <= P::max_posture_elements;
}

bool posture_valid(const Eigen::VectorXd& q, Eigen::Index n) { return q.size() == n && fz::all_finite(q); }

bool record_valid(const VisuomotorRecord& r, const VisuomotorMemory::Params& p) {
  const auto in_pixels = [](double v) { return v >= -kMaxPixel && v <= kMaxPixel; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  return in_pixels(r.salient_point.x) && in_pixels(r.salient_point.y) && non_negative(r.salient_speed) &&
         !r.body_image.empty() && r.body_image.type() == CV_8UC3 && !r.body_mask.empty() &&
         r.body_mask.type() == CV_8UC1 && r.body_mask.size() == r.body_image.size() && in_pixels(r.crop_offset.x) &&
         in_pixels(r.crop_offset.y) && posture_valid(r.head_posture, p.head_joints) &&
         posture_valid(r.arm_posture, p.arm_joints) && non_negative(r.arm_speed) && std::isfinite(r.time_s) &&
         r.correlation >= -1.0 && r.correlation <= 1.0;
}

VisuomotorRecord deep(const VisuomotorRecord& r) {
  VisuomotorRecord c = r;
  c.body_image = r.body_image.clone();
  c.body_mask = r.body_mask.clone();
  return c;
}

VisuomotorRecord fuzz_record(fz::Input& in, const VisuomotorMemory::Params& p) {
  VisuomotorRecord r;
  r.salient_point = {in.number(-40.0, 100.0), in.number(-40.0, 100.0)};
  r.salient_speed = in.number(0.0, 100.0);
  const cv::Size crop(in.integer(0, 12), in.integer(0, 12));
  r.body_image = in.image(in.image_type(CV_8UC3), crop);
  r.body_mask = in.chance(16) ? in.image(in.image_type(CV_8UC1), cv::Size(in.integer(0, 12), in.integer(0, 12)))
                              : in.image(CV_8UC1, crop);
  r.crop_offset = {in.count_int(-12, 2), in.count_int(-12, 2)};
  r.head_posture = in.vector(in.size_like(p.head_joints), -1.5, 1.5);
  r.arm_posture = in.vector(in.size_like(p.arm_joints), -1.5, 1.5);
  r.arm_speed = in.number(0.0, 3.0);
  r.time_s = in.number(0.0, 100.0);
  r.correlation = in.number(-1.0, 1.0);
  return r;
}

bool same_record(const VisuomotorRecord& a, const VisuomotorRecord& b) {
  return a.salient_point == b.salient_point && a.salient_speed == b.salient_speed && a.crop_offset == b.crop_offset &&
         a.head_posture == b.head_posture && a.arm_posture == b.arm_posture && a.arm_speed == b.arm_speed &&
         a.time_s == b.time_s && a.correlation == b.correlation && fz::same_pixels(a.body_image, b.body_image) &&
         fz::same_pixels(a.body_mask, b.body_mask);
}

void check_contents(const VisuomotorMemory& m, const std::deque<VisuomotorRecord>& model) {
  fz::require(m.size() == model.size(), "size() = records held (FIFO with capacity)");
  fz::require(m.empty() == model.empty() && m.full() == (model.size() == m.capacity()), "empty() and full() follow size()");
  for (std::size_t i = 0; i < model.size(); ++i) {
    fz::require(same_record(m.record(i), model[i]), "record(i) is the i-th oldest record, as added");
  }
}

// Brute-force k of eq. (16), (19)/(20) or the arm search, in the library's summation order
// (head joints, then arm joints), the newest of equal distances.
std::size_t brute_nearest(const std::deque<VisuomotorRecord>& model, const Eigen::VectorXd* q_h, const Eigen::VectorXd* q_a) {
  double best = std::numeric_limits<double>::infinity();
  std::size_t k = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    double d2 = 0.0;
    if (q_h != nullptr) {
      for (Eigen::Index j = 0; j < q_h->size(); ++j) {
        const double t = model[i].head_posture[j] - (*q_h)[j];
        d2 += t * t;
      }
    }
    if (q_a != nullptr) {
      for (Eigen::Index j = 0; j < q_a->size(); ++j) {
        const double t = model[i].arm_posture[j] - (*q_a)[j];
        d2 += t * t;
      }
    }
    if (d2 <= best) best = d2, k = i;
  }
  return k;
}

// The paste of eq. (18) pixel by pixel: the record's crop with X_s at `at` (rounded half to
// even, as cvRound), clipped to the frame; black everywhere else.
void check_paste(const sm::Anticipation& a, const VisuomotorRecord& r, cv::Point2d at, cv::Size frame) {
  fz::require(a.image.type() == CV_8UC3 && a.image.size() == frame, "anticipated image is CV_8UC3 of frame_size");
  fz::require(a.mask.type() == CV_8UC1 && a.mask.size() == frame, "anticipated mask is CV_8UC1 of frame_size");
  fz::require(std::isfinite(a.predicted_point.x) && std::isfinite(a.predicted_point.y), "the predicted point is finite");
  fz::require(a.predicted_point == at, "the predicted point is where the crop is pasted");
  cv::Mat mask = cv::Mat::zeros(frame, CV_8UC1), image = cv::Mat::zeros(frame, CV_8UC3);
  if (std::abs(at.x) <= 1e9 && std::abs(at.y) <= 1e9) {  // (beyond: documented to paste nothing)
    const long long left = static_cast<long long>(std::nearbyint(at.x)) + r.crop_offset.x;
    const long long top = static_cast<long long>(std::nearbyint(at.y)) + r.crop_offset.y;
    for (int y = 0; y < r.body_image.rows; ++y) {
      for (int x = 0; x < r.body_image.cols; ++x) {
        const long long fx = left + x, fy = top + y;
        if (fx < 0 || fy < 0 || fx >= frame.width || fy >= frame.height) continue;
        const std::uint8_t m = r.body_mask.at<std::uint8_t>(y, x);
        mask.at<std::uint8_t>(static_cast<int>(fy), static_cast<int>(fx)) = m;
        if (m != 0) image.at<cv::Vec3b>(static_cast<int>(fy), static_cast<int>(fx)) = r.body_image.at<cv::Vec3b>(y, x);
      }
    }
  }
  fz::require(fz::same_pixels(a.mask, mask), "anticipated mask = the record's mask pasted at X^p, zero elsewhere");
  fz::require(fz::same_pixels(a.image, image), "anticipated image = the record's blob pixels pasted at X^p, black elsewhere");
}

// X_s ≈ c + Ĵ q by an SVD least squares, when the design is well conditioned; else nullopt.
std::optional<Eigen::MatrixXd> reference_slope(const std::deque<VisuomotorRecord>& model, const Eigen::MatrixXd* J_x_qh) {
  const Eigen::Index nh = J_x_qh != nullptr ? 0 : model.front().head_posture.size();
  const Eigen::Index na = model.front().arm_posture.size();
  Eigen::MatrixXd A(static_cast<Eigen::Index>(model.size()), 1 + nh + na), Y(static_cast<Eigen::Index>(model.size()), 2);
  for (std::size_t i = 0; i < model.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    Eigen::Vector2d x(model[i].salient_point.x, model[i].salient_point.y);
    if (J_x_qh != nullptr) x -= *J_x_qh * model[i].head_posture;
    A(row, 0) = 1.0;
    if (nh > 0) A.block(row, 1, 1, nh) = model[i].head_posture.transpose();
    A.block(row, 1 + nh, 1, na) = model[i].arm_posture.transpose();
    Y.row(row) = x.transpose();
  }
  if (!fz::all_finite(A) || !fz::all_finite(Y) || fz::max_abs(A) > 1e6 || fz::max_abs(Y) > 1e9) {
    return std::nullopt;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || !(s[s.size() - 1] > 1e-6 * s[0])) return std::nullopt;
  return Eigen::MatrixXd(svd.solve(Y).bottomRows(nh + na).transpose());
}

double largest_posture(const std::deque<VisuomotorRecord>& model, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a) {
  double largest = std::max(fz::max_abs(q_h), fz::max_abs(q_a));
  for (const VisuomotorRecord& r : model) largest = std::max({largest, fz::max_abs(r.head_posture), fz::max_abs(r.arm_posture)});
  return largest;
}

cv::Size fuzz_frame_size(fz::Input& in) {
  if (in.chance(12)) {
    return in.pick<cv::Size>({cv::Size(0, 10), cv::Size(10, 0), cv::Size(-1, 5), cv::Size(100000, 100000),
                              cv::Size(std::numeric_limits<int>::max(), 2), cv::Size(40000, 40000),
                              cv::Size(std::numeric_limits<int>::min(), std::numeric_limits<int>::min())});
  }
  return {in.integer(1, 64), in.integer(1, 64)};
}

bool frame_size_valid(cv::Size s) {
  return s.width > 0 && s.height > 0 && static_cast<long long>(s.width) * s.height <= VisuomotorMemory::max_frame_pixels;
}

Eigen::VectorXd fuzz_posture(fz::Input& in, Eigen::Index n) {
  if (in.chance(64)) return in.finite_vector(in.size_like(n), -1.5, 1.5);
  return in.vector(in.size_like(n), -1.5, 1.5);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  VisuomotorMemory::Params p;
  p.capacity = in.count_size(1, 10);
  p.head_joints = in.count(1, 4);
  p.arm_joints = in.count(1, 5);
  if (params_valid(p) && (p.capacity > 64 || p.head_joints > 16 || p.arm_joints > 16)) {
    // Valid but slow to build (up to a million slots): validate() only, to keep exec/s high.
    fz::require(fz::attempt([&] { p.validate(); }), "Params::validate accepts valid Params");
    return 0;
  }
  std::optional<VisuomotorMemory> memory;
  const bool constructed = fz::attempt([&] { memory.emplace(p); }, {"VisuomotorMemory::Params::validate"});
  fz::require(constructed == params_valid(p), "VisuomotorMemory(params) throws exactly on invalid Params");
  if (!constructed) return 0;
  fz::require(memory->capacity() == p.capacity && memory->empty(), "a new memory is empty with its capacity");

  std::deque<VisuomotorRecord> model;
  sm::Anticipation kept;  // reused by the out-parameter overload
  VisuomotorRecord kept_record, kept_model;  // record(i, out) into caller storage, and what it must keep
  bool have_kept = false;
  const int ops = in.integer(1, 24);
  for (int op = 0; op < ops && !in.empty(); ++op) {
    VisuomotorMemory& m = *memory;
    if (have_kept) fz::require(same_record(kept_record, kept_model), "a record kept by record(i, out) survives later calls");
    const int action = in.integer(0, 19);
    if (action <= 5) {  // add a fuzzed record, or one the memory returned
      const bool own = action == 5 && !model.empty();
      const VisuomotorRecord fuzzed = own ? VisuomotorRecord{} : fuzz_record(in, p);
      const VisuomotorRecord& r = own ? m.record(in.index(model.size())) : fuzzed;
      const bool valid = record_valid(r, p);
      VisuomotorRecord expected = valid ? deep(r) : VisuomotorRecord{};
      const bool ok = fz::attempt([&] { m.add(r); }, {"VisuomotorMemory::add"});
      fz::require(ok == valid, "add throws exactly on an invalid record");
      if (ok) {
        model.push_back(expected);
        if (model.size() > p.capacity) model.pop_front();
      }
      check_contents(m, model);
    } else if (action <= 9) {  // the nearest searches and the body attraction of eq. (15)
      const Eigen::VectorXd q_h = fuzz_posture(in, p.head_joints), q_a = fuzz_posture(in, p.arm_joints);
      std::optional<std::size_t> k;
      std::optional<Eigen::VectorXd> arm;
      bool ok = false, valid = false;
      std::size_t expected = 0;
      if (action == 6) {
        ok = fz::attempt([&] { k = m.nearest_head(q_h); }, {"VisuomotorMemory::nearest_head"});
        valid = posture_valid(q_h, p.head_joints);
        if (valid && !model.empty()) expected = brute_nearest(model, &q_h, nullptr);
      } else if (action == 7) {
        ok = fz::attempt([&] { k = m.nearest_posture(q_h, q_a); }, {"VisuomotorMemory::nearest_posture"});
        valid = posture_valid(q_h, p.head_joints) && posture_valid(q_a, p.arm_joints);
        if (valid && !model.empty()) expected = brute_nearest(model, &q_h, &q_a);
      } else if (action == 8) {
        ok = fz::attempt([&] { k = m.nearest_arm(q_a); }, {"VisuomotorMemory::nearest_arm"});
        valid = posture_valid(q_a, p.arm_joints);
        if (valid && !model.empty()) expected = brute_nearest(model, nullptr, &q_a);
      } else {
        ok = fz::attempt([&] { arm = m.recall_arm(q_h); }, {"VisuomotorMemory::recall_arm"});
        valid = posture_valid(q_h, p.head_joints);
        if (valid && !model.empty()) expected = brute_nearest(model, &q_h, nullptr);
      }
      fz::require(ok == valid, "a nearest search throws exactly on a bad posture");
      if (!ok) continue;
      if (action == 9) {
        fz::require(arm.has_value() == !model.empty(), "recall_arm answers exactly when the memory holds records");
        if (arm) fz::require(*arm == model[expected].arm_posture, "recall_arm = q_a of the nearest head posture (eq. 15-17)");
      } else {
        fz::require(k.has_value() == !model.empty(), "a nearest search answers exactly when the memory holds records");
        if (k) fz::require(*k == expected, "nearest index = brute-force argmin, ties to the newest");
      }
    } else if (action <= 13) {  // body anticipation, eq. (18)-(20) and the two corrections
      const Eigen::VectorXd q_h = fuzz_posture(in, p.head_joints), q_a = fuzz_posture(in, p.arm_joints);
      const cv::Size frame = fuzz_frame_size(in);
      const bool commands = posture_valid(q_h, p.head_joints) && posture_valid(q_a, p.arm_joints) && frame_size_valid(frame);
      if (action == 10 || action == 11) {
        std::optional<sm::Anticipation> a;
        bool answered = false;
        const cv::Mat kept_image = kept.image, kept_mask = kept.mask;
        const cv::Mat kept_image_copy = kept.image.clone();
        const bool reuse = kept.image.size() == frame && kept.image.type() == CV_8UC3 && kept.mask.size() == frame;
        const bool ok = action == 10 ? fz::attempt([&] { a = m.anticipate(q_h, q_a, frame); }, {"VisuomotorMemory::anticipate"})
                                     : fz::attempt([&] { answered = m.anticipate(q_h, q_a, frame, kept); },
                                                   {"VisuomotorMemory::anticipate"});
        fz::require(ok == commands, "anticipate throws exactly on a bad command or frame size");
        if (!ok) continue;
        if (action == 11) {
          fz::require(answered == !model.empty(), "anticipate(out) returns true exactly when the memory holds records");
          if (!answered) {
            fz::require(kept.image.data == kept_image.data && fz::same_pixels(kept.image, kept_image_copy),
                        "anticipate(out) leaves out untouched on an empty memory");
            continue;
          }
          if (reuse) fz::require(kept.image.data == kept_image.data && kept.mask.data == kept_mask.data,
                                 "anticipate(out) reuses buffers of frame_size");
          a = kept;
        }
        fz::require(a.has_value() == !model.empty(), "anticipate answers exactly when the memory holds records");
        if (!a) continue;
        const std::size_t k = brute_nearest(model, &q_h, &q_a);
        fz::require(a->record_index == k, "anticipation uses the nearest [q_h, q_a] record (eq. 19-20)");
        check_paste(*a, model[k], model[k].salient_point, frame);
      } else if (action == 12) {
        std::optional<sm::Anticipation> a;
        std::string message;
        const bool ok = fz::attempt([&] { a = m.anticipate_linear(q_h, q_a, frame); },
                                    {"VisuomotorMemory::anticipate", "VisuomotorMemory::anticipate_linear"}, &message);
        if (!ok && commands) {  // documented: an X^p beyond double's range, only from postures near 1e308
          fz::require(message.find("finite predicted point") != std::string::npos && largest_posture(model, q_h, q_a) > 1e100,
                      "anticipate_linear rejects valid commands only when X^p overflows", message);
          continue;
        }
        fz::require(ok == commands, "anticipate_linear throws exactly on a bad command or frame size");
        if (!ok) continue;
        fz::require(a.has_value() == !model.empty(), "anticipate_linear answers exactly when the memory holds records");
        if (!a) continue;
        const std::size_t k = brute_nearest(model, &q_h, &q_a);
        fz::require(a->record_index == k, "anticipate_linear anchors on the nearest [q_h, q_a] record");
        check_paste(*a, model[k], a->predicted_point, frame);
        const auto n = static_cast<std::size_t>(p.head_joints + p.arm_joints);
        if (model.size() < n + 2) {
          fz::require(a->predicted_point == model[k].salient_point, "with fewer than n + 2 records it equals anticipate()");
        } else if (const auto J = reference_slope(model, nullptr); J && fz::max_abs(q_h) < 1e6 &&
                                                                   fz::max_abs(q_a) < 1e6) {
          Eigen::VectorXd dq(static_cast<Eigen::Index>(n));
          dq << q_h - model[k].head_posture, q_a - model[k].arm_posture;
          const Eigen::Vector2d x = Eigen::Vector2d(model[k].salient_point.x, model[k].salient_point.y) + *J * dq;
          const double tol = 1e-6 * (1.0 + fz::max_abs(x));
          fz::require(std::abs(a->predicted_point.x - x.x()) <= tol && std::abs(a->predicted_point.y - x.y()) <= tol,
                      "X^p = X_s + J (q - q_k) with J the least-squares slope");
        }
      } else {
        const Eigen::MatrixXd J = in.chance(16) ? in.matrix(in.integer(0, 3), in.size_like(p.head_joints), -20, 20)
                                                : in.matrix(2, p.head_joints, -20.0, 20.0);
        const bool valid = commands && J.rows() == 2 && J.cols() == p.head_joints && fz::all_finite(J);
        std::optional<sm::Anticipation> a;
        std::string message;
        const bool ok = fz::attempt([&] { a = m.anticipate_compensated(q_h, q_a, J, frame); },
                                    {"VisuomotorMemory::anticipate_compensated"}, &message);
        if (!ok && valid) {  // documented: an X^p beyond double's range, only from huge postures or J_x_qh
          fz::require(message.find("finite predicted point") != std::string::npos &&
                          std::max(largest_posture(model, q_h, q_a), fz::max_abs(J)) > 1e100,
                      "anticipate_compensated rejects valid commands only when X^p overflows", message);
          continue;
        }
        fz::require(ok == valid, "anticipate_compensated throws exactly on a bad command, J_x_qh or frame size");
        if (!ok) continue;
        fz::require(a.has_value() == !model.empty(), "anticipate_compensated answers exactly when the memory holds records");
        if (!a) continue;
        const std::size_t k = brute_nearest(model, nullptr, &q_a);
        fz::require(a->record_index == k, "anticipate_compensated anchors on the nearest arm posture");
        check_paste(*a, model[k], a->predicted_point, frame);
        if (model.size() < static_cast<std::size_t>(p.arm_joints) + 2 && fz::max_abs(q_h) < 1e6) {
          const Eigen::Vector2d x =
              Eigen::Vector2d(model[k].salient_point.x, model[k].salient_point.y) + J * (q_h - model[k].head_posture);
          const double tol = 1e-9 * (1.0 + fz::max_abs(x));
          fz::require(std::abs(a->predicted_point.x - x.x()) <= tol && std::abs(a->predicted_point.y - x.y()) <= tol,
                      "with fewer than n_a + 2 records X^p = X_s + J_x_qh (q_h - q_h^k)");
        } else if (model.size() >= static_cast<std::size_t>(p.arm_joints) + 2) {
          if (const auto Ja = reference_slope(model, &J); Ja && fz::max_abs(q_h) < 1e6 && fz::max_abs(q_a) < 1e6) {
            const Eigen::Vector2d x = Eigen::Vector2d(model[k].salient_point.x, model[k].salient_point.y) +
                                      J * (q_h - model[k].head_posture) + *Ja * (q_a - model[k].arm_posture);
            const double tol = 1e-6 * (1.0 + fz::max_abs(x));
            fz::require(std::abs(a->predicted_point.x - x.x()) <= tol && std::abs(a->predicted_point.y - x.y()) <= tol,
                        "X^p = X_s + J_x_qh dq_h + J_a dq_a with J_a the least-squares slope");
          }
        }
      }
    } else if (action == 14) {  // record(i), or record(i, out) into a record kept across calls
      const std::size_t i = in.chance(200) ? in.index(model.size() + 1) : static_cast<std::size_t>(in.count_size(0, 20));
      const bool into_kept = in.boolean();
      const bool ok = fz::attempt(
          [&] {
            if (into_kept) {
              m.record(i, kept_record);
            } else {
              (void)m.record(i);
            }
          },
          {"VisuomotorMemory::record"});
      fz::require(ok == (i < model.size()), "record(i) throws exactly when i >= size()");
      if (ok && into_kept) {
        fz::require(same_record(kept_record, model[i]), "record(i, out) writes the i-th oldest record");
        kept_model = model[i];
        have_kept = true;
      }
    } else if (action == 19 && in.boolean()) {  // reserve_images keeps every record
      const cv::Size crop(in.count_int(1, 48), in.count_int(1, 48));
      const bool valid = crop.width >= 1 && crop.height >= 1 && crop.width <= 4096 && crop.height <= 4096;
      if (!valid || static_cast<double>(crop.area()) * static_cast<double>(p.capacity) <= 1e6) {  // (a few MB at most)
        const bool ok = fz::attempt([&] { m.reserve_images(crop); }, {"VisuomotorMemory::reserve_images"});
        fz::require(ok == valid, "reserve_images throws exactly on a crop outside [1, 4096]^2");
      }
      check_contents(m, model);
    } else if (action == 15) {  // a copy is deep: changing it leaves the original alone
      VisuomotorMemory copy(m);
      check_contents(copy, model);
      if (in.boolean()) {
        copy.clear();
      } else {
        VisuomotorRecord r = fuzz_record(in, p);
        (void)fz::attempt([&] { copy.add(r); });
        if (!model.empty()) {  // scribble over the copy's pixels through its own views
          cv::Mat view = copy.record(0).body_image;
          view.setTo(cv::Scalar::all(in.byte()));
        }
      }
      check_contents(m, model);
    } else if (action == 16) {  // copy assignment over another memory
      VisuomotorMemory::Params q = p;
      q.capacity = static_cast<std::size_t>(in.integer(1, 4));
      VisuomotorMemory other(q);
      other = m;
      check_contents(other, model);
      fz::require(other.capacity() == m.capacity(), "a copy has the original's capacity");
      const VisuomotorMemory& self = other;
      other = self;  // self-assignment
      check_contents(other, model);
      other.clear();
      check_contents(m, model);
    } else if (action == 17) {  // moves
      VisuomotorMemory moved(std::move(*memory));
      memory.emplace(std::move(moved));
      check_contents(*memory, model);
    } else if (action == 18) {
      m.clear();
      model.clear();
      check_contents(m, model);
    } else {
      check_contents(m, model);
    }
  }
  return 0;
}
