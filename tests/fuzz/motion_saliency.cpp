// Fuzz target: sensorimotor::MotionSaliency (saliency/motion_saliency.hpp).
//
// Fuzzed Params (including absurd ones), then a sequence of frames — a moving synthetic scene
// or arbitrary images of any type, size and stride — with stamps that advance, repeat, go
// back, jump by tiny or huge steps or are not finite, and resets. Contract per call:
// InvalidArgument exactly when the frame or stamp breaks the documented rules (the model
// below tracks the previous frame's size and stamp); otherwise the result of eq. (1)–(3),
// checked against a naive recomputation of I_g, I_f, the optical mass and the centre of
// mass, and the documented invariants of the tracked regions.

#include "fuzz_support.hpp"

#include <sensorimotor/saliency/motion_saliency.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace fz = sensorimotor::fuzz;
using sensorimotor::MotionSaliency;

namespace {

bool params_valid(const MotionSaliency::Params& p) {
  const auto finite_ge0 = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto finite_gt0 = [](double v) { return std::isfinite(v) && v > 0.0; };
  return finite_ge0(p.min_mean_difference) && p.noise_floor >= 0 && p.noise_floor <= 254 && p.max_regions >= 0 &&
         p.max_regions <= 256 && finite_gt0(p.region_cell_mean) && p.region_link >= 0 && p.region_link <= 100 &&
         p.region_min_cells >= 1 &&
         finite_gt0(p.region_gate) && p.region_hold_frames >= 0;
}

void check_result(const MotionSaliency& s, const sensorimotor::SaliencyResult& r, const cv::Mat& frame,
                  const cv::Mat& previous_gray, bool first, double stamp, int& max_id) {
  const MotionSaliency::Params& p = s.params();
  const cv::Size size = frame.size();
  fz::require(&r == &s.result(), "update returns result()");
  fz::require(r.stamp == stamp, "result.stamp is the frame's stamp");
  fz::require(s.gray().type() == CV_8UC1 && s.gray().size() == size, "gray() is CV_8UC1 of the frame's size");
  fz::require(s.difference().type() == CV_8UC1 && s.difference().size() == size,
              "difference() is CV_8UC1 of the frame's size");
  // eq. (1) recomputed naively: I_g = round((b + g + r) / 3), I_f = |I_g − I_g'|, 0 at or below the noise floor.
  double mass = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < size.height; ++y) {
    const auto* bgr = frame.ptr<cv::Vec3b>(y);
    const auto* g = s.gray().ptr<std::uint8_t>(y);
    const auto* d = s.difference().ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const int gray = (bgr[x][0] + bgr[x][1] + bgr[x][2] + 1) / 3;
      fz::require(g[x] == gray, "I_g = round((b + g + r) / 3) (eq. 1)");
      int diff = 0;
      if (!first) {
        diff = std::abs(gray - previous_gray.ptr<std::uint8_t>(y)[x]);
        if (diff <= p.noise_floor) diff = 0;
      }
      fz::require(d[x] == diff, "I_f = |I_g(t) - I_g(t - dt)|, 0 at or below noise_floor (eq. 1)");
      mass += diff;
      sx += static_cast<double>(x) * diff;
      sy += static_cast<double>(y) * diff;
    }
  }
  fz::require(r.mass == mass, "optical mass = sum of I_f");
  fz::require(static_cast<double>(s.cells().total_mass) == mass, "cells().total_mass = sum of I_f");
  const bool fresh = mass > 0.0 && mass >= p.min_mean_difference * static_cast<double>(size.area());
  fz::require(r.fresh == fresh, "fresh exactly when the mass reaches the threshold (eq. 2)");
  fz::require(!r.fresh || r.valid, "a fresh point is valid");
  fz::require(std::isfinite(r.position.x) && std::isfinite(r.position.y), "X_s is finite");
  if (r.fresh) {
    fz::require(fz::near(r.position.x, sx / mass, 1e-9) && fz::near(r.position.y, sy / mass, 1e-9),
                "a fresh X_s is the centre of mass of I_f (eq. 2)");
  }
  if (r.valid) {
    fz::require(r.position.x >= 0.0 && r.position.y >= 0.0 && r.position.x <= size.width - 1 &&
                    r.position.y <= size.height - 1,
                "a valid X_s lies inside the frame");
  } else {
    fz::require(r.position == cv::Point2d(0.5 * (size.width - 1), 0.5 * (size.height - 1)),
                "X_s is the image centre until a first point exists");
  }
  fz::require(std::isfinite(r.velocity) && r.velocity >= 0.0, "V_s is finite and >= 0");
  fz::require(std::isfinite(r.velocity_vector.x) && std::isfinite(r.velocity_vector.y), "dX_s/dt is finite");
  fz::require(fz::near(r.velocity, std::hypot(r.velocity_vector.x, r.velocity_vector.y), 1e-12),
              "V_s = |dX_s/dt| (eq. 3)");
  if (!r.fresh) fz::require(r.velocity == 0.0, "V_s is 0 while the point is held");

  // Regions.
  fz::require(r.regions.size() <= static_cast<std::size_t>(p.max_regions), "at most max_regions regions");
  const cv::Rect frame_rect(cv::Point(0, 0), size);
  int previous_id = 0;
  for (const sensorimotor::MotionRegion& m : r.regions) {
    fz::require(m.id > previous_id, "regions are sorted by strictly increasing id");
    previous_id = m.id;
    fz::require(m.id >= 1, "region ids are >= 1");
    fz::require(std::isfinite(m.position.x) && std::isfinite(m.position.y), "region position is finite");
    fz::require(m.position.x >= 0.0 && m.position.y >= 0.0 && m.position.x <= size.width - 1 &&
                    m.position.y <= size.height - 1,
                "region position lies inside the frame");
    fz::require(std::isfinite(m.velocity.x) && std::isfinite(m.velocity.y), "region velocity is finite");
    fz::require(std::isfinite(m.speed) && m.speed >= 0.0 &&
                    fz::near(m.speed, std::hypot(m.velocity.x, m.velocity.y), 1e-12),
                "region speed = |velocity|, finite");
    fz::require(std::isfinite(m.mass) && m.mass >= 0.0 && m.mass <= mass, "region mass in [0, total mass]");
    fz::require(m.fresh == (m.missed == 0), "fresh exactly when not missed");
    fz::require(m.missed >= 0 && m.missed <= p.region_hold_frames, "missed <= region_hold_frames");
    fz::require(m.age >= 0 && m.age >= m.missed, "age >= missed >= 0");
    fz::require((m.bbox & frame_rect) == m.bbox && !m.bbox.empty(), "region bbox is non-empty and inside the frame");
    fz::require(m.cells >= p.region_min_cells, "a region has at least region_min_cells moving cells");
    if (!m.fresh) {
      fz::require(m.mass == 0.0 && m.speed == 0.0, "a held region has no mass and no motion");
    } else {
      fz::require(m.mass > 0.0, "a seen region has mass");
    }
    if (m.id > max_id) {
      fz::require(m.age == 0, "a new id appears with age 0");
      max_id = m.id;
    }
  }
}

// Two results with the same fields and regions.
bool same_result(const sensorimotor::SaliencyResult& a, const sensorimotor::SaliencyResult& b) {
  if (a.regions.size() != b.regions.size()) return false;
  for (std::size_t i = 0; i < a.regions.size(); ++i) {
    const sensorimotor::MotionRegion &x = a.regions[i], &y = b.regions[i];
    if (!(x.id == y.id && x.position == y.position && x.velocity == y.velocity && x.speed == y.speed && x.mass == y.mass &&
          x.bbox == y.bbox && x.cells == y.cells && x.age == y.age && x.missed == y.missed && x.fresh == y.fresh)) {
      return false;
    }
  }
  return a.stamp == b.stamp && a.position == b.position && a.velocity_vector == b.velocity_vector && a.velocity == b.velocity &&
         a.mass == b.mass && a.fresh == b.fresh && a.valid == b.valid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  MotionSaliency::Params p;
  if (in.boolean()) {
    p.min_mean_difference = in.number(0.0, 2.0);
    p.noise_floor = in.count_int(0, 40);
    p.max_regions = in.count_int(0, 8);
    p.region_cell_mean = in.number(0.0, 8.0);
    p.region_link = in.count_int(0, 4);
    p.region_min_cells = in.count_int(0, 4);
    p.region_gate = in.number(0.0, 60.0);
    p.region_hold_frames = in.count_int(0, 6);
  }
  std::optional<MotionSaliency> saliency;
  const bool constructed = fz::attempt([&] { saliency.emplace(p); }, {"MotionSaliency::Params"});
  fz::require(constructed == params_valid(p), "MotionSaliency(params) throws exactly on invalid Params");
  if (!constructed) return 0;

  const cv::Size scene_size(in.integer(1, 64), in.integer(1, 48));
  const fz::Scene scene(in, scene_size);
  // The model: the previous frame's size, stamp and grey image.
  bool have = false;
  cv::Size have_size;
  double last_stamp = 0.0;
  cv::Mat previous_gray;
  int max_id = 0;
  sensorimotor::SaliencyResult kept, kept_before;  // caller-owned results
  double stamp = in.number(-10.0, 10.0);
  const int frames = in.integer(1, 16);
  for (int k = 0; k < frames && !in.empty(); ++k) {
    const int action = in.integer(0, 15);
    if (action == 0) {
      saliency->reset();
      have = false;
      fz::require(!saliency->result().valid && saliency->result().regions.empty(), "reset() forgets the point and regions");
      continue;
    }
    cv::Mat frame;
    if (action <= 11) {
      scene.render(k, cv::Point2d(), in.uniform(-1.0, 1.0), frame);
    } else {
      const int type = in.image_type(CV_8UC3);
      const cv::Size other = in.boolean() ? scene_size : cv::Size(in.integer(0, 64), in.integer(0, 48));
      frame = in.image(type, other);
    }
    switch (in.integer(0, 7)) {
      case 0: stamp = in.number(-1e3, 1e3); break;                          // anything
      case 1: break;                                                         // repeated
      case 2: stamp = std::nextafter(stamp, std::numeric_limits<double>::infinity()); break;
      case 3: stamp += in.number(-1.0, 1.0); break;
      default: stamp += in.pick<double>({1.0 / 30, 0.02, 0.1, 1e-6, 1e-12, 1e6}); break;
    }
    const cv::Mat before = frame.clone();
    const bool valid = !frame.empty() && frame.type() == CV_8UC3 && std::isfinite(stamp) &&
                       (!have || (frame.size() == have_size && stamp - last_stamp >= 1e-9));
    const sensorimotor::SaliencyResult* result = nullptr;
    const bool into_kept = in.boolean();  // half the calls through the caller-owned overload
    const bool ok = fz::attempt(
        [&] {
          if (into_kept) {
            saliency->update(frame, stamp, kept);
            result = &kept;
          } else {
            result = &saliency->update(frame, stamp);
          }
        },
        {"MotionSaliency::update"});
    fz::require(ok == valid, "update throws exactly on a bad frame or stamp");
    if (!(into_kept && ok)) fz::require(same_result(kept, kept_before), "a kept result survives later update() calls");
    if (ok && into_kept) {
      fz::require(same_result(kept, saliency->result()), "update(frame, stamp, out) writes what update(frame, stamp) returns");
      kept_before = kept;
    }
    fz::require(fz::same_pixels(frame, before), "update does not modify the frame");
    if (!ok) continue;
    fz::require(result == (into_kept ? &kept : &saliency->result()), "update returns result(), or writes the caller's result");
    check_result(*saliency, saliency->result(), before, previous_gray, !have, stamp, max_id);  // a kept result must equal it
    have = true;
    have_size = frame.size();
    last_stamp = stamp;
    previous_gray = saliency->gray().clone();
  }
  return 0;
}
