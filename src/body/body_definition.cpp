#include <sensorimotor/body/body_definition.hpp>
#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor {

MotionSaliency::Params BodyDefinition::Params::default_saliency() {
  MotionSaliency::Params p;
  p.region_hold_frames = 60;
  p.region_gate = 60.0;
  return p;
}

void BodyDefinition::Params::validate() const {
  constexpr const char* f = "BodyDefinition::Params::validate";
  saliency.validate();
  logpolar.validate();
  memory.validate();
  view_shift.validate();
  if (window < 2 || window > SlidingPearson::Params::max_window) {  // each candidate holds a window
    check::fail(f, "window", "must be in [2, " + std::to_string(SlidingPearson::Params::max_window) + "]",
                std::to_string(window));
  }
  check::positive(sampling_interval, f, "sampling_interval");
  check::in_range(threshold, -1.0, 1.0, f, "threshold");
  check::non_negative(head_still_speed, f, "head_still_speed");
  check::non_negative(min_arm_speed, f, "min_arm_speed");
  check::non_negative(min_record_interval, f, "min_record_interval");
  check::non_negative(rest_arm_speed, f, "rest_arm_speed");
  check::non_negative(rest_image_speed, f, "rest_image_speed");
  check::at_least(min_blob_pixels, 1, f, "min_blob_pixels");
  check::in_range(max_blob_error, 0.0, 1.0, f, "max_blob_error");
  check::non_negative(border_margin, f, "border_margin");
  if (cut_band < 0 || cut_band > 100) check::fail(f, "cut_band", "must be in [0, 100]", std::to_string(cut_band));
  check::finite(cut_difference, f, "cut_difference");
  if (use_regions && saliency.max_regions < 1) {
    check::fail(f, "saliency.max_regions", "must be >= 1 when use_regions is set", std::to_string(saliency.max_regions));
  }
}

BodyDefinition::BodyDefinition(const Params& params)
    : params_((params.validate(), params)), saliency_(params.saliency), segmenter_(params.logpolar), memory_(params.memory),
      view_shift_(params.memory.head_joints, params.view_shift) {
  const int pool = params_.use_regions ? std::max(1, params_.saliency.max_regions) : 1;
  pool_.reserve(static_cast<std::size_t>(pool));
  for (int i = 0; i < pool; ++i) pool_.emplace_back(params_.window);  // each with its own reserved storage
  candidates_.reserve(pool_.size());
  free_.reserve(pool_.size());
  for (int i = pool - 1; i >= 0; --i) free_.push_back(i);
  // A blob lies within the log-polar window: |x − c| <= R, so its crop is at most 2R + 1 px
  // wide (2R + 3 with the rounding of the centre and the border).
  const int crop = 2 * static_cast<int>(std::ceil(params_.logpolar.radius)) + 3;
  memory_.reserve_images(cv::Size(crop, crop));
  record_.head_posture = Eigen::VectorXd::Zero(params_.memory.head_joints);
  record_.arm_posture = Eigen::VectorXd::Zero(params_.memory.arm_joints);
}

void BodyDefinition::Candidate::restart(int region) {
  id = region;
  pearson.reset();
  speeds.clear();
  arm_speeds.clear();
  speed_sum = 0.0;
  frames = 0;
  fresh_at_sample = false;
  position_at_sample = cv::Point2d();
}

void BodyDefinition::reset() {
  saliency_.reset();
  view_shift_.forget_frame();
  for (const int i : candidates_) free_.push_back(i);
  candidates_.clear();
  last_sample_.reset();
  last_ = BodyObservation{};
}

const BodyObservation& BodyDefinition::observe(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h,
                                               const Eigen::VectorXd& q_a) {
  constexpr const char* f = "BodyDefinition::observe";
  check::vector_size(q_h, params_.memory.head_joints, f, "q_h");
  check::vector_size(q_a, params_.memory.arm_joints, f, "q_a");
  check::finite(q_h, f, "q_h");
  check::finite(q_a, f, "q_a");
  const SaliencyResult& s = saliency_.update(frame, stamp);  // checks frame and stamp
  last_.sampled = false;
  last_.stored = false;
  last_.blob_mask = cv::Mat();  // the pixels stay in blob_mask_ for the next record

  // Candidates follow the saliency's tracks; each accumulates its speed over the interval.
  if (params_.use_regions) {
    std::size_t kept = 0;  // the candidates whose region is still tracked, in order
    for (const int i : candidates_) {
      const int id = pool_[static_cast<std::size_t>(i)].id;
      if (std::any_of(s.regions.begin(), s.regions.end(), [&](const MotionRegion& r) { return r.id == id; })) {
        candidates_[kept++] = i;
      } else {
        free_.push_back(i);
      }
    }
    candidates_.resize(kept);
    for (const MotionRegion& r : s.regions) {
      auto c = std::find_if(candidates_.begin(), candidates_.end(),
                            [&](int k) { return pool_[static_cast<std::size_t>(k)].id == r.id; });
      if (c == candidates_.end()) {  // a new region: at most max_regions are tracked, so the pool has one
        candidates_.push_back(free_.back());
        free_.pop_back();
        c = candidates_.end() - 1;
        pool_[static_cast<std::size_t>(*c)].restart(r.id);
      }
      Candidate& k = pool_[static_cast<std::size_t>(*c)];
      k.speed_sum += r.fresh ? r.speed : 0.0;  // eq. (3) per region; 0 while it is held
      k.frames += 1;
    }
  } else {
    if (candidates_.empty()) {
      candidates_.push_back(free_.back());
      free_.pop_back();
      pool_[static_cast<std::size_t>(candidates_.front())].restart(0);
    }
    Candidate& c = pool_[static_cast<std::size_t>(candidates_.front())];
    c.speed_sum += s.fresh ? s.velocity : 0.0;  // eq. (3); 0 while X_s is held
    c.frames += 1;
  }

  if (!last_sample_) {  // the first frame opens the first interval
    last_sample_ = stamp;
    q_h_sample_ = q_h;
    q_a_sample_ = q_a;
    for (const int i : candidates_) {
      Candidate& c = pool_[static_cast<std::size_t>(i)];
      c.speed_sum = 0.0;
      c.frames = 0;
    }
  } else if (stamp - *last_sample_ >= params_.sampling_interval * (1.0 - 1e-6)) {
    sample(frame, stamp, q_h, q_a);
  }
  return last_;
}

bool BodyDefinition::moved_at_rest(const Candidate& c) const {
  for (std::size_t i = 0; i < c.speeds.size(); ++i) {
    if (c.arm_speeds[i] <= params_.rest_arm_speed && c.speeds[i] > params_.rest_image_speed) return true;
  }
  return false;
}

void BodyDefinition::sample(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a) {
  const double dt = stamp - *last_sample_;
  // Capped at the correlation's largest sample: absurd posture jumps or intervals overflow. A
  // distance and an interval that both overflow (∞ / ∞) count as the largest speed.
  const auto speed = [dt](double distance) {
    const double v = distance / dt;
    return std::isnan(v) ? SlidingPearson::max_sample : std::min(v, SlidingPearson::max_sample);
  };
  const double v_a = speed((q_a - q_a_sample_).norm());  // eq. (8)
  const double v_h = speed((q_h - q_h_sample_).norm());
  last_sample_ = stamp;
  q_h_sample_ = q_h;
  q_a_sample_ = q_a;
  last_.sampled = true;
  last_.arm_speed = v_a;
  last_.head_moving = v_h > params_.head_still_speed;
  last_.correlation.reset();
  last_.region_id.reset();
  // Frames too small to correlate teach nothing.
  if (params_.learn_view_shift && view_shift_.fits(frame.size())) view_shift_.observe(saliency_.gray(), q_h);

  if (last_.head_moving) {  // 000 §IV-B: the visual motion is not the arm's while the head turns
    for (const int i : candidates_) {
      Candidate& c = pool_[static_cast<std::size_t>(i)];
      c.pearson.reset();
      c.speeds.clear();
      c.arm_speeds.clear();
      c.speed_sum = 0.0;
      c.frames = 0;
    }
    return;
  }

  const SaliencyResult& now = saliency_.result();
  for (const int i : candidates_) {
    Candidate& c = pool_[static_cast<std::size_t>(i)];
    double v_s = c.frames > 0 ? c.speed_sum / c.frames : 0.0;
    if (params_.use_regions) {
      const auto r = std::find_if(now.regions.begin(), now.regions.end(), [&](const MotionRegion& m) { return m.id == c.id; });
      const bool fresh = r != now.regions.end() && r->fresh;
      if (fresh && c.fresh_at_sample) v_s = cv::norm(r->position - c.position_at_sample) / dt;
      c.fresh_at_sample = fresh;
      if (fresh) c.position_at_sample = r->position;
    }
    v_s = std::min(v_s, SlidingPearson::max_sample);
    c.pearson.push(v_s, v_a);  // eq. (12)–(14)
    c.speeds.push_back(v_s);
    c.arm_speeds.push_back(v_a);
    if (c.speeds.size() > params_.window) {
      c.speeds.erase(c.speeds.begin());
      c.arm_speeds.erase(c.arm_speeds.begin());
    }
    c.speed_sum = 0.0;
    c.frames = 0;
  }

  // The best correlated candidate whose point is current.
  const SaliencyResult& s = saliency_.result();
  const Candidate* best = nullptr;
  double best_c = -2.0, best_speed = 0.0;
  cv::Point2d best_point;
  cv::Rect best_box;
  for (const int i : candidates_) {
    const Candidate& c = pool_[static_cast<std::size_t>(i)];
    const std::optional<double> value = c.pearson.value();
    if (!value || *value <= best_c) continue;
    if (params_.use_regions) {
      const auto r = std::find_if(s.regions.begin(), s.regions.end(), [&](const MotionRegion& m) { return m.id == c.id; });
      if (r == s.regions.end() || !r->fresh) continue;
      best_point = r->position;
      best_speed = r->speed;
      best_box = r->bbox;
    } else {
      if (!s.valid) continue;
      best_point = s.position;
      best_speed = s.velocity;
    }
    best = &c;
    best_c = *value;
  }
  if (best == nullptr) return;
  last_.correlation = best_c;
  if (params_.use_regions) last_.region_id = best->id;
  last_.point = best_point;

  if (best_c < params_.threshold || v_a < params_.min_arm_speed || moved_at_rest(*best)) return;
  if (last_record_ && stamp - *last_record_ < params_.min_record_interval) return;
  // The cut point: the centre of the region's fast-moving part (its box grown by one cell).
  if (params_.use_regions && params_.cut_band > 0 && best_box.area() > 0) {
    constexpr int kGrow = 8;
    const cv::Rect roi(best_box.x - kGrow, best_box.y - kGrow, best_box.width + 2 * kGrow, best_box.height + 2 * kGrow);
    const std::optional<cv::Point2d> fast =
        fast_motion_centre(saliency_.difference(), roi, params_.cut_difference, params_.cut_band, fast_scratch_);
    if (fast) best_point = *fast;
    last_.point = best_point;
  }
  const double m = params_.border_margin;  // the log-polar cut needs the point's surroundings in view
  if (!(best_point.x >= m && best_point.y >= m && best_point.x < frame.cols - m && best_point.y < frame.rows - m)) return;
  store(frame, stamp, q_h, q_a, best_point, best_speed, v_a, best_c);
}

void BodyDefinition::store(const cv::Mat& frame, double stamp, const Eigen::VectorXd& q_h, const Eigen::VectorXd& q_a,
                           cv::Point2d point, double speed, double arm_speed, double correlation) {
  const LogPolarBlob& blob = segmenter_.segment(frame, point);  // eq. (4)–(7)
  if (blob.area < params_.min_blob_pixels || blob.error > params_.max_blob_error) return;
  VisuomotorRecord& record = record_;  // the memory copies it: its images are views of the blob
  record.salient_point = point;
  record.salient_speed = speed;
  record.body_image = static_cast<const cv::Mat&>(blob.image);
  record.body_mask = blob.mask(blob.bbox);
  record.crop_offset = blob.bbox.tl() - cv::Point(cvRound(point.x), cvRound(point.y));
  record.head_posture = q_h;  // same sizes: no allocation
  record.arm_posture = q_a;
  record.arm_speed = arm_speed;
  record.time_s = stamp;
  record.correlation = correlation;
  memory_.add(record);
  last_record_ = stamp;
  last_.stored = true;
  blob.mask.copyTo(blob_mask_);
  last_.blob_mask = blob_mask_;
  last_.blob_channel = blob.channel;
  last_.blob_error = blob.error;
}

}  // namespace sensorimotor
