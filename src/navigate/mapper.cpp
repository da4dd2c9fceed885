// The map image, the egomotion sampler and the mapper of the navigate loop (003 §2-4).
#include <sensorimotor/navigate/mapper.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor::navigate {

void MapImageParams::validate() const {
  constexpr const char* fn = "MapImageParams::validate";
  if (size.width < 1 || size.height < 1 || size.width > 4096 || size.height > 4096) {
    check::fail(fn, "size", "must be 1 to 4096 px a side", check::to_text(size));
  }
  check::finite(blur_sigma, fn, "blur_sigma");
  check::in_range(blur_sigma, 0.0, 64.0, fn, "blur_sigma");
}

void MapImager::convert(const cv::Mat& frame, cv::Mat& out) {
  constexpr const char* fn = "MapImager::convert";
  check::image_not_empty(frame, fn, "frame");
  if (frame.type() != CV_8UC3 && frame.type() != CV_8UC1) {
    check::fail(fn, "frame", "must be CV_8UC3 (BGR) or CV_8UC1", cv::typeToString(frame.type()));
  }
  const cv::Mat* gray = &frame;
  if (frame.type() == CV_8UC3) {
    cv::cvtColor(frame, gray_, cv::COLOR_BGR2GRAY);
    gray = &gray_;
  }
  const cv::Mat* sized = gray;
  if (gray->size() != p_.size) {
    cv::resize(*gray, resized_, p_.size, 0.0, 0.0, cv::INTER_AREA);
    sized = &resized_;
  }
  if (p_.blur_sigma > 0.0) {
    cv::GaussianBlur(*sized, out, cv::Size(), p_.blur_sigma, p_.blur_sigma, cv::BORDER_REPLICATE);
  } else {
    sized->copyTo(out);
  }
}

EgomotionSampler::EgomotionSampler(const egomotion::UnifiedCamera& camera, const Params& params)
    : camera_(camera), tracker_(camera_, params.flow), estimator_(params.estimator) {}

std::optional<Eigen::Vector2d> EgomotionSampler::observe(const robot::Frame& frame) {
  constexpr const char* fn = "EgomotionSampler::observe";
  const cv::Mat& image = frame.image;
  check::image_not_empty(image, fn, "frame.image");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    check::fail(fn, "frame.image", "must be CV_8UC3 (BGR) or CV_8UC1", cv::typeToString(image.type()));
  }
  // The tracker's bounds, here so that the first frame is refused in this function's name too.
  const int min_side = tracker_.params().window + 2;
  if (image.cols < min_side || image.rows < min_side || image.cols > 16384 || image.rows > 16384) {
    check::fail(fn, "frame.image", "must be between " + std::to_string(min_side) + " and 16384 px a side", check::to_text(image.size()));
  }
  check::finite(frame.stamp, fn, "frame.stamp");
  if (has_prev_) {
    check::image_size(image, prev_.size(), fn, "frame.image");
    // At least 1e-9 s (flow / dt stays finite) and a finite difference (to_sphere's dt).
    const double dt = frame.stamp - prev_stamp_;
    if (!(frame.stamp > prev_stamp_) || !(dt >= 1e-9) || !std::isfinite(dt)) {
      check::fail(fn, "frame.stamp", "must be after the previous frame's (" + check::to_text(prev_stamp_) + ") by 1e-9 s to 1e308 s",
                  check::to_text(frame.stamp));
    }
  }
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, next_, cv::COLOR_BGR2GRAY);
  } else {
    image.copyTo(next_);
  }
  std::optional<Eigen::Vector2d> sample;
  estimate_ = egomotion::Egomotion{};
  if (has_prev_) {
    const double dt = frame.stamp - prev_stamp_;
    const egomotion::ImageFlow& flow = tracker_.track(prev_, next_);
    egomotion::to_sphere(camera_, flow.points, flow.flows, sphere_, dt);
    estimator_.estimate(sphere_, estimate_);
    switch (estimate_.status) {
      case egomotion::EgomotionStatus::ok:
        sample = Eigen::Vector2d(estimate_.T.y(), estimate_.Omega.z());
        break;
      case egomotion::EgomotionStatus::rotation_only:
        sample = Eigen::Vector2d(0.0, estimate_.Omega.z());
        break;
      case egomotion::EgomotionStatus::no_motion:
        sample = Eigen::Vector2d(0.0, 0.0);
        break;
      case egomotion::EgomotionStatus::too_few_vectors:
      case egomotion::EgomotionStatus::degenerate_geometry:
        break;
    }
  }
  std::swap(prev_, next_);
  prev_stamp_ = frame.stamp;
  has_prev_ = true;
  return sample;
}

namespace {

std::vector<std::optional<int>> duals_of(const vocabulary::MotorVocabulary& vocabulary) {
  if (vocabulary.size() < 1) check::fail("Mapper", "vocabulary", "must hold at least one word", "0 words");
  std::vector<std::optional<int>> duals(static_cast<std::size_t>(vocabulary.size()));
  for (int w = 0; w < vocabulary.size(); ++w) duals[static_cast<std::size_t>(w)] = vocabulary.dual(w);
  return duals;
}

}  // namespace

Mapper::Mapper(const egomotion::UnifiedCamera& camera, const vocabulary::MotorVocabulary& vocabulary, const Params& params)
    : vocabulary_(vocabulary),
      sampler_(camera, params.egomotion),
      imager_(params.image),
      builder_(params.image.size, duals_of(vocabulary_), params.builder) {
  if (params.compass) {
    if (params.compass->image_size != params.image.size) {
      check::fail("Mapper", "params.compass.image_size", "must equal params.image.size (" + check::to_text(params.image.size) + ")",
                  check::to_text(params.compass->image_size));
    }
    compass_.emplace(*params.compass);
  }
}

std::optional<int> Mapper::observe(const robot::Frame& frame) {
  const std::optional<Eigen::Vector2d> sample = sampler_.observe(frame);
  word_ = sample ? vocabulary_.classify(*sample) : std::nullopt;
  imager_.convert(frame.image, last_image_);
  std::optional<int> id;
  if (compass_ && !node_strip_.empty()) {
    compass_->unwrap(last_image_, live_strip_);
    const std::optional<topomap::CompassReading> r = compass_->rotation(live_strip_, node_strip_);
    // A rotation beyond the compass's range counts as a new place (the largest distance, 1).
    id = builder_.observe(last_image_, word_, r ? r->ssd : 1.0);
  } else {
    id = builder_.observe(last_image_, word_);
  }
  if (id && compass_) compass_->unwrap(builder_.map().node(*id).image, node_strip_);
  return id;
}

std::optional<int> Mapper::finish() {
  if (last_image_.empty()) return std::nullopt;
  return builder_.finish(last_image_);  // the run ends: no later frame compares with this node
}

std::size_t Mapper::run(robot::Camera& camera, std::size_t max_frames) {
  robot::Frame frame;
  std::size_t frames = 0;
  while (frames < max_frames && camera.grab_into(frame)) {
    observe(frame);
    ++frames;
  }
  finish();
  return frames;
}

}  // namespace sensorimotor::navigate
