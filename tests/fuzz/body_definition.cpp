// Fuzz target: sensorimotor::BodyDefinition::observe (body/body_definition.hpp).
//
// Fuzzed Params (the loop's own fields and its modules', small windows, thresholds that let
// records through, absurd values), then a sequence of small frames of a scene whose first
// shape moves with the arm posture and whose view slides with the head, or arbitrary images,
// with stamps and postures (smooth, jumping, astronomically large, not finite, of the wrong
// size), and resets. Contract: construction throws exactly on invalid Params; observe throws
// InvalidArgument — naming observe, or MotionSaliency::update for the frame and stamp it
// delegates — exactly on a bad posture, frame or stamp; otherwise the observation satisfies
// its documented ranges (finite speeds, a correlation in [−1, 1], a stored blob mask of the
// frame's size with a blob error in [0, 1]) and every record that joined the memory is valid.

#include "fuzz_support.hpp"

#include <sensorimotor/body/body_definition.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace fz = sensorimotor::fuzz;
namespace sm = sensorimotor;
using sm::BodyDefinition;

namespace {

bool params_valid(const BodyDefinition::Params& p) {
  // Only the loop's own fields and the joint counts are fuzzed here; the modules' Params keep
  // the values set below (their own targets fuzz them).
  const auto ge0 = [](double v) { return std::isfinite(v) && v >= 0.0; };
  using M = sm::VisuomotorMemory::Params;
  const bool memory = p.memory.head_joints >= 1 && p.memory.head_joints <= M::max_joints && p.memory.arm_joints >= 1 &&
                      p.memory.arm_joints <= M::max_joints &&
                      p.memory.capacity * static_cast<std::size_t>(p.memory.head_joints + p.memory.arm_joints) <=
                          M::max_posture_elements;
  return memory && p.window >= 2 && p.window <= sm::SlidingPearson::Params::max_window && std::isfinite(p.sampling_interval) &&
         p.sampling_interval > 0.0 && p.threshold >= -1.0 && p.threshold <= 1.0 && ge0(p.head_still_speed) &&
         ge0(p.min_arm_speed) && ge0(p.min_record_interval) && ge0(p.rest_arm_speed) && ge0(p.rest_image_speed) &&
         p.min_blob_pixels >= 1 && p.max_blob_error >= 0.0 && p.max_blob_error <= 1.0 && ge0(p.border_margin) &&
         (!p.use_regions || p.saliency.max_regions >= 1);
}

void check_record(const sm::VisuomotorRecord& r, const BodyDefinition::Params& p, cv::Size frame) {
  fz::require(std::isfinite(r.salient_point.x) && std::isfinite(r.salient_point.y) && r.salient_point.x >= 0.0 &&
                  r.salient_point.y >= 0.0 && r.salient_point.x < frame.width && r.salient_point.y < frame.height,
              "a stored X_s lies inside the frame");
  fz::require(std::isfinite(r.salient_speed) && r.salient_speed >= 0.0 && std::isfinite(r.arm_speed) && r.arm_speed >= 0.0,
              "stored speeds are finite and >= 0");
  fz::require(r.correlation >= p.threshold && r.correlation <= 1.0, "a record is stored at C(t) >= threshold");
  fz::require(!r.body_image.empty() && r.body_image.type() == CV_8UC3 && r.body_mask.size() == r.body_image.size(),
              "a stored I_b is a CV_8UC3 crop with its mask");
  fz::require(cv::countNonZero(r.body_mask) >= p.min_blob_pixels, "a stored blob has at least min_blob_pixels pixels");
}

// Two observations with the same fields and mask pixels.
bool same_observation(const sm::BodyObservation& a, const sm::BodyObservation& b) {
  const bool masks = (a.blob_mask.empty() || b.blob_mask.empty())
                         ? a.blob_mask.empty() && b.blob_mask.empty()
                         : a.blob_mask.size() == b.blob_mask.size() && cv::norm(a.blob_mask, b.blob_mask, cv::NORM_INF) == 0.0;
  return masks && a.sampled == b.sampled && a.head_moving == b.head_moving && a.arm_speed == b.arm_speed &&
         a.correlation == b.correlation && a.region_id == b.region_id && a.point == b.point && a.stored == b.stored &&
         a.blob_channel == b.blob_channel && a.blob_error == b.blob_error;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  BodyDefinition::Params p;
  p.logpolar.radius = in.uniform(2.0, 24.0);
  p.logpolar.rho_bins = in.integer(4, 16);
  p.logpolar.theta_bins = in.integer(8, 32);
  p.logpolar.smoothing = in.integer(0, 3);
  p.memory.capacity = static_cast<std::size_t>(in.integer(1, 8));
  p.memory.head_joints = in.count(1, 2);
  p.memory.arm_joints = in.count(1, 3);
  p.saliency.max_regions = in.integer(0, 4);
  p.saliency.noise_floor = in.integer(0, 20);
  p.saliency.min_mean_difference = in.uniform(0.0, 1.0);
  p.view_shift.min_pairs = static_cast<std::size_t>(in.integer(1, 3));
  if (in.boolean()) {
    p.window = in.count_size(2, 4);
    p.sampling_interval = in.number(0.0, 0.2);
    p.threshold = in.number(-1.0, 1.0);
    p.head_still_speed = in.number(0.0, 0.5);
    p.min_arm_speed = in.number(0.0, 0.01);
    p.min_record_interval = in.number(0.0, 0.3);
    p.use_regions = in.boolean();
    p.rest_arm_speed = in.number(0.0, 0.1);
    p.rest_image_speed = in.number(0.0, 100.0);
    p.min_blob_pixels = in.count_int(1, 40);
    p.max_blob_error = in.number(0.0, 1.0);
    p.border_margin = in.number(0.0, 20.0);
    p.learn_view_shift = in.boolean();
  }
  if (params_valid(p) && p.window > 64) {
    // Valid but slow (every candidate refills a window of up to a million): validate() only.
    fz::require(fz::attempt([&] { p.validate(); }), "Params::validate accepts valid Params");
    return 0;
  }
  std::optional<BodyDefinition> body;
  const bool constructed = fz::attempt([&] { body.emplace(p); });
  fz::require(constructed == params_valid(p), "BodyDefinition(params) throws exactly on invalid Params");
  if (!constructed) return 0;

  const Eigen::Index nh = p.memory.head_joints, na = p.memory.arm_joints;
  const cv::Size view(in.integer(1, 48), in.integer(1, 40));
  const fz::Scene scene(in, view);
  const double amplitude = in.uniform(0.0, 1.0), omega = in.uniform(0.5, 12.0), pan = in.uniform(-40.0, 40.0);
  // The model of the frame/stamp rules MotionSaliency applies.
  bool have = false;
  double last_stamp = 0.0;
  cv::Size have_size;
  double t = in.uniform(0.0, 1.0);
  Eigen::VectorXd q_h = Eigen::VectorXd::Zero(nh), q_a = Eigen::VectorXd::Zero(na);
  std::size_t stored = 0;
  sm::BodyObservation kept, kept_before;  // caller-owned observations
  const int frames = in.integer(1, 60);
  for (int k = 0; k < frames && !in.empty(); ++k) {
    if (in.chance(2)) {
      body->reset();
      have = false;
      continue;
    }
    switch (in.integer(0, 9)) {
      case 0: t = in.number(-1.0, 10.0); break;
      case 1: t = std::nextafter(t, std::numeric_limits<double>::infinity()); break;
      case 2: break;
      default: t += in.pick<double>({1.0 / 30, 0.05, 0.1, 0.02}); break;
    }
    // Postures: the arm swings (the first shape follows it), the head steps now and then.
    const int posture = in.integer(0, 15);
    if (posture == 0) {
      q_a = in.vector(in.size_like(na), -2.0, 2.0);
      q_h = in.vector(in.size_like(nh), -2.0, 2.0);
    } else {
      q_a = Eigen::VectorXd::Constant(na, std::isfinite(t) ? amplitude * std::sin(omega * t) : 0.0);
      q_h = Eigen::VectorXd::Zero(nh);
      if (posture == 1) q_h.setConstant(in.uniform(-0.2, 0.2));
    }
    cv::Mat frame;
    if (in.chance(230)) {
      const double head = q_h.size() > 0 && std::isfinite(q_h[0]) ? q_h[0] : 0.0;
      const double arm = q_a.size() > 0 && std::isfinite(q_a[0]) ? q_a[0] : 0.0;
      scene.render(k, cv::Point2d(pan * head, 0.0), arm, frame);
    } else {
      frame = in.image(in.image_type(CV_8UC3), in.boolean() ? view : cv::Size(in.integer(0, 48), in.integer(0, 40)));
    }
    const bool postures_ok = q_h.size() == nh && q_a.size() == na && fz::all_finite(q_h) && fz::all_finite(q_a);
    const bool frame_ok = !frame.empty() && frame.type() == CV_8UC3 && std::isfinite(t) &&
                          (!have || (frame.size() == have_size && t - last_stamp >= 1e-9));
    const sm::BodyObservation* o = nullptr;
    const bool into_kept = in.boolean();  // half the calls through the caller-owned overload
    const bool ok = fz::attempt(
        [&] {
          if (into_kept) {
            body->observe(frame, t, q_h, q_a, kept);
            o = &body->last();
          } else {
            o = &body->observe(frame, t, q_h, q_a);
          }
        },
        {"BodyDefinition::observe", "MotionSaliency::update"});
    fz::require(ok == (postures_ok && frame_ok), "observe throws exactly on a bad posture, frame or stamp");
    if (!(into_kept && ok)) fz::require(same_observation(kept, kept_before), "a kept observation survives later observe() calls");
    if (ok && into_kept) {
      fz::require(same_observation(kept, body->last()), "observe(..., out) writes what observe(...) returns");
      kept_before = kept;
    }
    if (!ok) continue;
    have = true;
    have_size = frame.size();
    last_stamp = t;
    fz::require(o == &body->last(), "observe returns last()");
    fz::require(std::isfinite(o->arm_speed) && o->arm_speed >= 0.0, "V_a is finite and >= 0");
    if (o->correlation) fz::require(*o->correlation >= -1.0 && *o->correlation <= 1.0, "C(t) in [-1, 1]");
    fz::require(!o->region_id || p.use_regions, "a region id only with use_regions");
    fz::require(std::isfinite(o->point.x) && std::isfinite(o->point.y), "the candidate's point is finite");
    if (o->stored) {
      fz::require(o->sampled, "a record is stored only at a sample");
      fz::require(o->blob_mask.type() == CV_8UC1 && o->blob_mask.size() == frame.size(),
                  "a stored blob mask is CV_8UC1 of the frame's size");
      fz::require(o->blob_error >= 0.0 && o->blob_error <= p.max_blob_error, "a stored blob's error is in [0, max_blob_error]");
      fz::require(!o->head_moving, "no record while the head moves");
      ++stored;
    } else {
      fz::require(o->blob_mask.empty(), "no blob mask without a record");
    }
    const sm::VisuomotorMemory& m = body->memory();
    fz::require(m.size() == std::min<std::size_t>(stored, m.capacity()), "the memory holds every stored record (FIFO)");
    if (o->stored) check_record(m.record(m.size() - 1), p, frame.size());
  }
  // Once, and for few head joints: jacobian() solves a head_joints² eigenproblem (1000 joints
  // under the sanitizers took 0.7 s a frame, a libFuzzer timeout over 60 frames).
  if (nh <= 64) {
    if (const auto J = body->view_shift().jacobian()) {
      fz::require(J->rows() == 2 && J->cols() == nh && fz::all_finite(*J), "the learned J_x_qh is finite, 2 x head_joints");
    }
  }
  return 0;
}
