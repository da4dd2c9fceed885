// Fuzz target: sensorimotor::ViewShiftEstimator (body/view_shift_estimator.hpp).
//
// Fuzzed joint counts and Params (absurd ones included), then sequences of grey frames — a
// textured view that slides with the head posture through a fuzzed J_x_qh, with a moving
// distractor, or arbitrary images of any type, size and stride — with postures that step,
// stand still, jump astronomically or are not finite, and forget_frame()/reset().
// Contract: construction throws exactly on head_joints < 1 or invalid Params; observe throws
// exactly on a non-CV_8UC1 or empty image, one that does not fit() or changes size within a
// pair, or a bad posture; a kept pair raises pairs() by one with a finite shift inside the
// frame and an agreement in [min_agreement, 1]; jacobian() is empty before min_pairs pairs and
// otherwise a finite 2 × head_joints matrix.

#include "fuzz_support.hpp"

#include <sensorimotor/body/view_shift_estimator.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

namespace fz = sensorimotor::fuzz;
using sensorimotor::ViewShiftEstimator;

namespace {

bool params_valid(const ViewShiftEstimator::Params& p) {
  return p.downscale >= 1 && std::isfinite(p.min_step) && p.min_step > 0.0 && p.peaks >= 1 &&
         std::isfinite(p.match_tolerance) && p.match_tolerance >= 0.0 && p.min_agreement >= 0.0 && p.min_agreement <= 1.0 &&
         p.min_pairs >= 1;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const Eigen::Index joints = in.count(1, 3);
  ViewShiftEstimator::Params p;
  if (in.boolean()) {
    p.downscale = in.count_int(1, 3);
    p.min_step = in.number(0.0, 0.05);
    p.peaks = in.count_int(1, 6);
    p.match_tolerance = in.number(0.0, 30.0);
    p.min_agreement = in.number(0.0, 1.0);
    p.min_pairs = in.count_size(1, 4);
  }
  std::optional<ViewShiftEstimator> estimator;
  const bool constructed = fz::attempt([&] { estimator.emplace(joints, p); },
                                       {"ViewShiftEstimator", "ViewShiftEstimator::Params::validate"});
  fz::require(constructed == (joints >= 1 && joints <= ViewShiftEstimator::max_head_joints && params_valid(p)),
              "ViewShiftEstimator throws exactly on head_joints outside [1, max_head_joints] or invalid Params");
  if (!constructed) return 0;
  fz::require(estimator->head_joints() == joints && estimator->pairs() == 0 && !estimator->jacobian(),
              "a new estimator has learned nothing");

  const cv::Size view(in.integer(8, 64), in.integer(8, 48));
  const fz::Scene scene(in, view);
  Eigen::MatrixXd J_true = Eigen::MatrixXd::Zero(2, joints);
  for (Eigen::Index j = 0; j < joints; ++j) J_true(0, j) = in.uniform(-60, 60), J_true(1, j) = in.uniform(-60, 60);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(joints);
  bool open = false;  // the model: a frame opens a pair
  cv::Size open_size;
  std::size_t pairs = 0;
  const int frames = in.integer(1, 24);
  for (int k = 0; k < frames && !in.empty(); ++k) {
    const int action = in.integer(0, 15);
    if (action == 0) {
      estimator->forget_frame();
      open = false;
      continue;
    }
    if (action == 1) {
      estimator->reset();
      open = false;
      pairs = 0;
      fz::require(estimator->pairs() == 0 && !estimator->jacobian(), "reset() forgets what was learned");
      continue;
    }
    // The next posture.
    Eigen::VectorXd next = q;
    switch (in.integer(0, 5)) {
      case 0: next = in.vector(in.size_like(joints), -1.0, 1.0); break;
      case 1: break;
      default: next[in.index(static_cast<std::size_t>(joints))] += in.uniform(-0.1, 0.1); break;
    }
    cv::Mat gray;
    if (action <= 12) {
      const Eigen::VectorXd shown = next.size() == joints && fz::all_finite(next) ? next : q;
      const Eigen::Vector2d shift = J_true * shown;
      cv::Mat bgr;
      scene.render(k, cv::Point2d(shift.x(), shift.y()), in.uniform(-1.0, 1.0), bgr);
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    } else {
      gray = in.image(in.image_type(CV_8UC1), in.boolean() ? view : cv::Size(in.integer(0, 64), in.integer(0, 48)));
    }
    const bool image_ok = !gray.empty() && gray.type() == CV_8UC1 && estimator->fits(gray.size()) &&
                          (!open || gray.size() == open_size);
    const bool posture_ok = next.size() == joints && fz::all_finite(next);
    fz::require(estimator->fits(gray.size()) ==
                    (gray.cols / p.downscale >= 8 && gray.rows / p.downscale >= 8),
                "fits() = at least 8x8 px after the downscale");
    bool kept = false;
    const bool ok = fz::attempt([&] { kept = estimator->observe(gray, next); }, {"ViewShiftEstimator::observe"});
    fz::require(ok == (image_ok && posture_ok), "observe throws exactly on a bad image, a size change or a bad posture");
    if (!ok) continue;
    fz::require(!kept || open, "the first frame of a pair keeps nothing");
    if (kept) {
      ++pairs;
      const cv::Point2d s = estimator->last_shift();
      fz::require(std::isfinite(s.x) && std::isfinite(s.y), "a kept shift is finite");
      fz::require(std::abs(s.x) <= gray.cols && std::abs(s.y) <= gray.rows, "a kept shift lies within the frame");
      const double a = estimator->last_agreement();
      fz::require(a >= p.min_agreement && a <= 1.0, "a kept pair's agreement is in [min_agreement, 1]");
    }
    fz::require(estimator->pairs() == pairs, "pairs() counts the kept pairs");
    // jacobian() solves a head_joints² eigenproblem: every frame only for few joints (1000
    // joints under the sanitizers cost 0.7 s a call).
    if (joints <= 64 || k + 1 == frames) {
      const std::optional<Eigen::MatrixXd> J = estimator->jacobian();
      if (pairs < p.min_pairs) fz::require(!J, "jacobian() is empty before min_pairs pairs");
      if (J) fz::require(J->rows() == 2 && J->cols() == joints && fz::all_finite(*J), "jacobian() is a finite 2 x head_joints matrix");
    }
    open = true;
    open_size = gray.size();
    q = next;
  }
  return 0;
}
