#include <sensorimotor/approach/approach_loop.hpp>

#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace sensorimotor {

void ApproachLoop::Params::validate() const {
  constexpr const char* fn = "ApproachLoop::Params::validate";
  const int p = static_cast<int>(policy);
  if (p < 0 || p > 1) check::fail(fn, "policy", "must be a WalkPolicy", std::to_string(p));
  detail::check_location(desired, fn, "desired");
  camera.validate();
  face.validate();
  detector.validate();
  walk.validate();
  look_at.validate();
  deliberation.validate();
  stop.validate();
  anticipation.validate();
  check::positive(walk_speed.vx, fn, "walk_speed.vx");
  check::positive(walk_speed.vy, fn, "walk_speed.vy");
  check::positive(walk_speed.omega, fn, "walk_speed.omega");
  check::in_range(expected_delay, 1e-6, 1e4, fn, "expected_delay");
  check::in_range(continuous_margin, 1.0, 100.0, fn, "continuous_margin");
  check::in_range(step_switch_distance, 0.0, 1e3, fn, "step_switch_distance");
  check::in_range(neck_settle, 0.0, 1e3, fn, "neck_settle");
  check::in_range(max_wait, 1e-6, 1e4, fn, "max_wait");
  check::in_range(poll_interval, 1e-6, 1e3, fn, "poll_interval");
  check::in_range(max_duration, 1e-6, 1e7, fn, "max_duration");
}

ApproachLoop::ApproachLoop(robot::Camera& camera, robot::JointGroup& neck, robot::WalkingBase& base, robot::Clock& clock,
                           const Discretizer& discretizer, const NaiveBayesNet& net, const Params& params, HelpCallback help)
    : camera_(&camera),
      neck_(&neck),
      base_(&base),
      clock_(&clock),
      discretizer_(&discretizer),
      net_(&net),
      params_((params.validate(), params)),
      help_(std::move(help)),
      detector_(params.detector),
      localiser_(params.camera, params.face),
      walk_(params.walk),
      look_at_(params.look_at) {
  constexpr const char* fn = "ApproachLoop";
  if (discretizer.features() != 5) {
    check::fail(fn, "discretizer", "must have the 5 features of 002 Table 2", std::to_string(discretizer.features()) + " features");
  }
  if (net.features() != 5) check::fail(fn, "net", "must have the 5 features of 002 Table 2", std::to_string(net.features()) + " features");
  if (discretizer.level_counts() != net.level_counts()) {
    check::fail(fn, "net", "must have the discretizer's level counts", "other level counts");
  }
  if (neck.size() != 2) check::fail(fn, "neck.size()", "must be 2 (pitch, yaw)", std::to_string(neck.size()));
  neck_lo_ = neck.lower_limits();
  neck_hi_ = neck.upper_limits();
  check::vector_size(neck_lo_, 2, fn, "neck.lower_limits()");
  check::vector_size(neck_hi_, 2, fn, "neck.upper_limits()");
  q_ = Eigen::VectorXd::Zero(2);
  neck_command_ = Eigen::VectorXd::Zero(2);
  const auto n = static_cast<Eigen::Index>(params.detector.max_blobs);
  candidates_ = Eigen::MatrixXi::Zero(n, 5);
  posteriors_ = Eigen::VectorXd::Zero(n);
  feature_ = Eigen::VectorXd::Zero(5);
  level_ = Eigen::VectorXi::Zero(5);
  reset();
}

void ApproachLoop::reset() {
  tracking_ = false;
  segment_count_ = 0;
  segment_next_ = 0;
  const double now = clock_->now();
  motion_end_ = now;
  neck_ready_ = now;
  continuous_now_ = params_.policy == WalkPolicy::continuous;
}

std::optional<EgoLocation> ApproachLoop::observed() const {
  if (!tracking_) return std::nullopt;
  return last_;
}

PlanarMotion ApproachLoop::commanded_motion(double from, double to) const {
  PlanarMotion m;
  for (std::size_t k = 0; k < segment_count_; ++k) {
    const Segment& s = segments_[(segment_next_ + kSegments - segment_count_ + k) % kSegments];
    const double a = std::max(from, s.start), b = std::min(to, s.end);
    if (b > a) m = compose(m, constant_velocity_motion(s.v, b - a));
  }
  return m;
}

void ApproachLoop::record_command(double now, const robot::PlanarDisplacement& d) {
  if (segment_count_ > 0) {
    Segment& last = segments_[(segment_next_ + kSegments - 1) % kSegments];
    last.end = std::min(last.end, now);
  }
  // The walk's own pace: the slowest component at its mean speed sets the duration.
  const double T = std::max({std::abs(d.dx) / params_.walk_speed.vx, std::abs(d.dy) / params_.walk_speed.vy,
                             std::abs(d.dyaw) / params_.walk_speed.omega});
  motion_end_ = now + T;
  if (!(T > 0.0)) return;
  // The constant twist that reaches d in T: log(d) / T (the inverse of constant_velocity_motion).
  const double th = d.dyaw;
  double a, b;
  detail::twist_coefficients(th, a, b);
  const double det = a * a + b * b;  // V⁻¹ = [a b; −b a] / det
  Segment s;
  s.start = now;
  s.end = now + T;
  s.v.vx = (a * d.dx + b * d.dy) / det / T;
  s.v.vy = (-b * d.dx + a * d.dy) / det / T;
  s.v.omega = th / T;
  segments_[segment_next_] = s;
  segment_next_ = (segment_next_ + 1) % kSegments;
  segment_count_ = std::min(segment_count_ + 1, kSegments);
}

void ApproachLoop::stop_base(double now) {
  base_->stop();
  if (segment_count_ > 0) {
    Segment& last = segments_[(segment_next_ + kSegments - 1) % kSegments];
    last.end = std::min(last.end, now);
  }
  motion_end_ = std::min(motion_end_, now);
}

void ApproachLoop::wait_until_ready() {
  if (!continuous_now_) {  // step-by-step: the displacement ends before the frame is taken
    clock_->sleep_until(std::max(motion_end_, neck_ready_));
    const double deadline = clock_->now() + params_.max_wait;
    while (base_->moving() && clock_->now() < deadline) clock_->sleep_until(clock_->now() + params_.poll_interval);
  } else {
    clock_->sleep_until(neck_ready_);
  }
}

bool ApproachLoop::localise(std::size_t blob, EgoLocation& out) {
  if (detector_.touches_border(blob)) return false;  // a cut face would be mislocalised
  const std::optional<FaceTrapezoid> t = detector_.face(blob);
  if (!t) return false;
  const std::optional<EgoLocation> z = localiser_.localise(*t, Eigen::Vector2d(q_[0], q_[1]));
  if (!z) return false;
  out = *z;
  return true;
}

const StepReport& ApproachLoop::step() {
  step(report_);
  return report_;
}

void ApproachLoop::step(StepReport& out) {
  out.selection.reset();
  out.chosen.reset();
  out.asked = out.answered = false;
  out.command = robot::PlanarDisplacement{};
  out.candidates = 0;

  wait_until_ready();
  neck_->read_positions(q_);
  const Eigen::Vector2d neck(q_[0], q_[1]);
  out.neck_target = neck;
  if (!camera_->grab_into(frame_)) {
    out.status = StepStatus::camera_ended;
    out.time = clock_->now();
    return;
  }
  out.stamp = frame_.stamp;
  const std::size_t n = detector_.detect(frame_.image, neck);
  out.candidates = n;
  for (std::size_t i = 0; i < n; ++i) {
    out.centroids[i] = detector_.blob(i).centroid;
    out.posteriors[i] = -1.0;
  }

  if (!tracking_) {  // the first identification, provided remotely (002 §5)
    HelpRequest request;
    request.frame = &frame_;
    request.candidates = detector_.blobs();
    request.count = n;
    request.initial = true;
    const std::optional<std::size_t> answer = help_ ? help_(request) : std::nullopt;
    EgoLocation z;
    if (!answer || *answer >= n || !localise(*answer, z)) {
      if (answer && *answer < n) recover_view(*answer, neck, std::max(params_.desired.rho, 0.3), out);  // no distance yet: ρ* as a guess
      out.status = StepStatus::unidentified;
      out.time = clock_->now();
      return;
    }
    tracking_ = true;
    last_ = z;
    last_blob_ = detector_.blob(*answer);
    last_stamp_ = frame_.stamp;
    out.chosen = *answer;
    out.observed = z;
    act(*answer, out);
    if (out.status == StepStatus::walking) out.status = StepStatus::identified;
    return;
  }

  if (n == 0) {  // look where the object should be now (a slip or the walk took it out of view)
    const double now = clock_->now();
    const EgoLocation expected = anticipate(last_, commanded_motion(last_stamp_, now));
    if (expected.rho > 1e-3) command_neck(neck + look_at_.correction(params_.camera, expected, neck), now, out);
    out.status = StepStatus::no_candidates;
    out.time = clock_->now();
    return;
  }

  // ζ̃ from ζ̂ and the motion commanded between the two exposures (Table 2's prediction).
  const EgoLocation predicted = anticipate(last_, commanded_motion(last_stamp_, frame_.stamp));
  Expectation e;
  e.last = last_blob_;
  e.predicted = Eigen::Vector3d(predicted.rho, predicted.theta, predicted.iota);
  e.last_distance = last_.rho;
  e.displacement_rho = predicted.rho - last_.rho;
  const bool geometry_ok = last_.rho > 1e-3 && predicted.rho > 1e-3;
  if (geometry_ok) e.predicted_neck = neck + look_at_.correction(params_.camera, predicted, neck);

  Eigen::Index rows = 0;
  std::array<std::size_t, StepReport::max_candidates> blob_of{};
  for (std::size_t i = 0; i < n && geometry_ok; ++i) {
    const BlobFeatures& b = detector_.blob(i);
    const std::optional<Eigen::Vector3d> ego = ego_cylinder_point(params_.camera, b.centroid, neck, last_.rho);
    if (!ego) continue;  // a ray that misses the ego-cylinder: not a candidate
    BlobCue cue;
    cue.ego = *ego;
    const EgoLocation at{(*ego)[0], (*ego)[1], (*ego)[2], 0.0};
    cue.centring_neck = neck + look_at_.correction(params_.camera, at, neck);
    const AnticipationVector f = anticipation_features(b, cue, e, params_.anticipation);
    out.features[i] = f;
    feature_ = f;
    discretizer_->discretize(feature_, level_);
    out.levels[i] = level_;
    candidates_.row(rows) = level_.transpose();
    blob_of[static_cast<std::size_t>(rows)] = i;
    ++rows;
  }
  std::optional<Selection> s = net_->select(candidates_.topRows(rows), posteriors_.head(rows));
  for (Eigen::Index r = 0; r < rows; ++r) out.posteriors[blob_of[static_cast<std::size_t>(r)]] = posteriors_[r];
  if (!s) {
    out.status = StepStatus::no_candidates;
    out.time = clock_->now();
    return;
  }
  s->index = blob_of[s->index];
  out.selection = s;
  std::size_t chosen = s->index;
  if (!confident(*s, params_.deliberation)) {  // pause and ask the remote process (002 Fig. 3)
    stop_base(clock_->now());
    out.asked = true;
    HelpRequest request;
    request.frame = &frame_;
    request.candidates = detector_.blobs();
    request.count = n;
    request.posteriors = out.posteriors.data();
    request.selection = s;
    const std::optional<std::size_t> answer = help_ ? help_(request) : std::nullopt;
    if (!answer || *answer >= n) {
      out.status = StepStatus::paused;
      out.time = clock_->now();
      return;
    }
    out.answered = true;
    chosen = *answer;
  }
  out.chosen = chosen;
  EgoLocation z;
  if (!localise(chosen, z)) {
    recover_view(chosen, neck, last_.rho, out);
    out.status = StepStatus::not_localised;
    out.time = clock_->now();
    return;
  }
  last_ = z;
  last_blob_ = detector_.blob(chosen);
  last_stamp_ = frame_.stamp;
  out.observed = z;
  act(chosen, out);
}

void ApproachLoop::act(std::size_t, StepReport& out) {
  const double now = clock_->now();
  const Eigen::Vector2d neck(q_[0], q_[1]);
  // ζ̂ carried over the motion made since the frame was exposed (constant velocity).
  const EgoLocation carried = anticipate(last_, commanded_motion(last_stamp_, now));
  const ApproachError e = approach_error(carried, params_.desired);
  out.error = e;
  const Eigen::Vector2d gaze = look_at_.correction(params_.camera, carried, neck);
  const bool there = params_.stop.holds(carried, params_.desired);
  if (there && look_at_.converged(gaze)) {
    stop_base(now);
    out.status = StepStatus::arrived;
    out.time = clock_->now();
    return;
  }
  robot::PlanarDisplacement d;
  double horizon = params_.neck_settle;
  if (!there) {
    if (continuous_now_ && e.rho < params_.step_switch_distance) continuous_now_ = false;  // 002 §5: near the goal
    const double span = params_.expected_delay * (continuous_now_ ? params_.continuous_margin : 1.0);
    d = walk_.step(e, params_.walk_speed, span);
    base_->command_displacement(d);
    record_command(now, d);
    if (!continuous_now_) horizon = motion_end_ - now;  // the next frame comes after the step
  } else {
    stop_base(now);
  }
  out.command = d;
  // The neck centres the object where it will be when the next frame is exposed (eq. 4).
  const EgoLocation future = anticipate(carried, commanded_motion(now, now + horizon));
  Eigen::Vector2d target = neck;
  if (future.rho > 1e-3) target += look_at_.correction(params_.camera, future, neck);
  command_neck(target, now, out);
  out.status = StepStatus::walking;
  out.time = clock_->now();
}

// For a blob that could not be localised: when it runs off the bottom of the frame with the neck
// already at its lowest gaze the robot is too close to see the face whole and steps back by one
// step's length (v_x Δ); otherwise the neck turns to centre the blob (its centroid's ray met on
// the ego-cylinder of radius rho), so that a face cut by the border is seen whole next.
void ApproachLoop::recover_view(std::size_t blob, const Eigen::Vector2d& neck, double rho, StepReport& out) {
  const cv::Rect box = detector_.bounding_box(blob);
  if (box.y + box.height >= frame_.image.rows && neck[0] >= neck_hi_[0] - 1e-3) {
    robot::PlanarDisplacement back;
    back.dx = -params_.walk_speed.vx * params_.expected_delay;
    base_->command_displacement(back);
    record_command(clock_->now(), back);
    out.command = back;
    return;
  }
  const std::optional<Eigen::Vector3d> ego = ego_cylinder_point(params_.camera, detector_.blob(blob).centroid, neck, rho);
  if (!ego) return;
  const EgoLocation at{(*ego)[0], (*ego)[1], (*ego)[2], 0.0};
  command_neck(neck + look_at_.correction(params_.camera, at, neck), clock_->now(), out);
}

void ApproachLoop::command_neck(const Eigen::Vector2d& target, double now, StepReport& out) {
  for (int j = 0; j < 2; ++j) neck_command_[j] = std::clamp(target[j], neck_lo_[j], neck_hi_[j]);
  neck_->command_positions(neck_command_);
  neck_ready_ = now + params_.neck_settle;
  out.neck_target = Eigen::Vector2d(neck_command_[0], neck_command_[1]);
}

ApproachReport ApproachLoop::run(const StepCallback& on_step) {
  ApproachReport r;
  const double start = clock_->now();
  while (clock_->now() - start < params_.max_duration) {
    step(report_);
    ++r.steps;
    if (report_.asked) ++r.help_requests;
    if (report_.selection) {
      ++r.selections;
      r.sum_p_d += report_.selection->p_d;
    }
    if (on_step) on_step(report_);
    if (report_.status == StepStatus::arrived) {
      r.arrived = true;
      break;
    }
    if (report_.status == StepStatus::camera_ended) {
      r.camera_ended = true;
      break;
    }
  }
  r.elapsed = clock_->now() - start;
  return r;
}

}  // namespace sensorimotor
