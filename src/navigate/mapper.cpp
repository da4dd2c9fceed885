// The map image, the egomotion sampler and the mapper of the navigate loop (003 §2-4).
#include <sensorimotor/navigate/mapper.hpp>
#include <sensorimotor/core/image.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

namespace {

// cv::cvtColor's COLOR_BGR2GRAY for 8-bit images, bit for bit: Y = (3735 B + 19235 G + 9798 R +
// 2¹⁴) >> 15, 0.114 B + 0.587 G + 0.299 R in OpenCV 4's 15-bit fixed point (its weights sum to
// 2¹⁵; test MapImager.GreyIsOpenCvsBgr2GrayExactly). Its own loop because cvtColor runs through
// OpenCV's thread pool, whose workers allocate as they start on a large frame.
void bgr_to_gray(const cv::Mat& bgr, cv::Mat& gray) {
  gray.create(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* src = bgr.ptr<std::uint8_t>(y);
    auto* dst = gray.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, src += 3) {
      dst[x] = static_cast<std::uint8_t>((3735 * src[0] + 19235 * src[1] + 9798 * src[2] + (1 << 14)) >> 15);
    }
  }
}

}  // namespace

void MapImager::convert(const cv::Mat& frame, cv::Mat& out) {
  constexpr const char* fn = "MapImager::convert";
  check::image_not_empty(frame, fn, "frame");
  if (frame.type() != CV_8UC3 && frame.type() != CV_8UC1) {
    check::fail(fn, "frame", "must be CV_8UC3 (BGR) or CV_8UC1", cv::typeToString(frame.type()));
  }
  const cv::Mat* gray = &frame;
  if (frame.type() == CV_8UC3) {
    bgr_to_gray(frame, gray_);
    gray = &gray_;
  }
  const cv::Mat* sized = gray;
  if (gray->size() != p_.size) {
    resize_area(*gray, resized_);
    sized = &resized_;
  }
  if (p_.blur_sigma > 0.0) {
    blur(*sized, out);
  } else {
    sized->copyTo(out);
  }
}

MapImager::MapImager(const MapImageParams& params) : p_(params) {
  p_.validate();
  if (p_.blur_sigma <= 0.0) return;
  // The radius of cv::GaussianBlur's kernel for 8-bit images and this σ: ksize = round(6σ + 1) | 1.
  taps_ = gaussian_taps(p_.blur_sigma, (cvRound(6.0 * p_.blur_sigma + 1.0) | 1) / 2);
}

namespace {

// The weights of one axis of an area resize from n_in to n_out pixels: output pixel i covers
// [i s, (i + 1) s) of the input, s = n_in / n_out, and input pixel j (covering [j, j + 1))
// weighs |[j, j + 1) ∩ [i s, (i + 1) s)| / s. first[i] … first[i + 1] index i's (j, w) pairs.
void area_weights(int n_in, int n_out, std::vector<int>& first, std::vector<int>& index, std::vector<float>& weight) {
  const double s = static_cast<double>(n_in) / n_out;
  first.assign(1, 0);
  index.clear();
  weight.clear();
  for (int i = 0; i < n_out; ++i) {
    const double a = i * s, b = std::min<double>(n_in, (i + 1) * s);
    for (int j = static_cast<int>(std::floor(a)); j < n_in && j < b; ++j) {
      const double overlap = std::min<double>(b, j + 1) - std::max<double>(a, j);
      if (overlap <= 0.0) continue;
      index.push_back(j);
      weight.push_back(static_cast<float>(overlap / s));
    }
    first.push_back(static_cast<int>(index.size()));
  }
}

}  // namespace

// out(y, x) = Σ_j Σ_i w_y(j) w_x(i) in(j, i): the mean of `in` over each output pixel's area
// (area_weights on each axis; also for a frame smaller than the map, where cv::resize's
// INTER_AREA interpolates instead), rounded to the nearest grey level. Within one grey level of
// cv::resize(in, out, size, 0, 0, INTER_AREA) when shrinking (tests/navigate/map_image_test.cpp),
// without its per-call tables; allocates nothing after the first frame of a size.
void MapImager::resize_area(const cv::Mat& in, cv::Mat& out) {
  const int w = p_.size.width, h = p_.size.height;
  if (in.size() != area_from_) {
    area_weights(in.cols, w, x_first_, x_index_, x_weight_);
    area_weights(in.rows, h, y_first_, y_index_, y_weight_);
    area_from_ = in.size();
  }
  horizontal_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(in.rows));
  for (int y = 0; y < in.rows; ++y) {
    const auto* src = in.ptr<std::uint8_t>(y);
    float* dst = horizontal_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x) {
      float acc = 0.0f;
      for (int k = x_first_[static_cast<std::size_t>(x)]; k < x_first_[static_cast<std::size_t>(x) + 1]; ++k) {
        acc += x_weight_[static_cast<std::size_t>(k)] * src[x_index_[static_cast<std::size_t>(k)]];
      }
      dst[x] = acc;
    }
  }
  out.create(h, w, CV_8UC1);
  accumulator_.resize(static_cast<std::size_t>(w));
  float* acc = accumulator_.data();
  for (int y = 0; y < h; ++y) {
    std::fill(acc, acc + w, 0.0f);
    for (int k = y_first_[static_cast<std::size_t>(y)]; k < y_first_[static_cast<std::size_t>(y) + 1]; ++k) {
      const float wy = y_weight_[static_cast<std::size_t>(k)];
      const float* row = horizontal_.data() + static_cast<std::size_t>(y_index_[static_cast<std::size_t>(k)]) * static_cast<std::size_t>(w);
      for (int x = 0; x < w; ++x) acc[x] += wy * row[x];
    }
    auto* dst = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) dst[x] = static_cast<std::uint8_t>(std::min(255.0f, acc[x] + 0.5f));
  }
}

// out = G_σ * in, separable: a horizontal pass of each row (borders replicated) into
// horizontal_, then a vertical one (rows replicated), rounded to the nearest grey level. The
// result of cv::GaussianBlur(in, out, {}, σ, σ, BORDER_REPLICATE) up to its fixed-point
// rounding (within one grey level: tests/navigate/map_image_test.cpp), without its per-call
// kernel and filter engine; allocates nothing once the buffers have this size.
void MapImager::blur(const cv::Mat& in, cv::Mat& out) {
  const int w = in.cols, h = in.rows, r = static_cast<int>(taps_.size()) - 1;
  const float* g = taps_.data();
  padded_.resize(static_cast<std::size_t>(w + 2 * r));
  horizontal_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  accumulator_.resize(static_cast<std::size_t>(w));
  for (int y = 0; y < h; ++y) {
    const auto* src = in.ptr<std::uint8_t>(y);
    float* p = padded_.data() + r;
    for (int x = -r; x < w + r; ++x) p[x] = src[std::clamp(x, 0, w - 1)];
    float* dst = horizontal_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = 0; x < w; ++x) {
      float acc = g[0] * p[x];
      for (int k = 1; k <= r; ++k) acc += g[k] * (p[x - k] + p[x + k]);
      dst[x] = acc;
    }
  }
  out.create(h, w, CV_8UC1);
  float* acc = accumulator_.data();
  const auto row = [&](int y) { return horizontal_.data() + static_cast<std::size_t>(std::clamp(y, 0, h - 1)) * static_cast<std::size_t>(w); };
  for (int y = 0; y < h; ++y) {
    const float* centre = row(y);
    for (int x = 0; x < w; ++x) acc[x] = g[0] * centre[x];
    for (int k = 1; k <= r; ++k) {
      const float* above = row(y - k);
      const float* below = row(y + k);
      for (int x = 0; x < w; ++x) acc[x] += g[k] * (above[x] + below[x]);
    }
    auto* dst = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) dst[x] = static_cast<std::uint8_t>(std::min(255.0f, acc[x] + 0.5f));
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
