#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/saliency/motion_saliency.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace sensorimotor {
namespace {

constexpr int kCell = detail::MotionCells::kSize;

}  // namespace

void MotionSaliency::Params::validate() const {
  constexpr const char* fn = "MotionSaliency::Params";
  check::non_negative(min_mean_difference, fn, "min_mean_difference");
  if (noise_floor < 0 || noise_floor > 254) check::fail(fn, "noise_floor", "must be in [0, 254]", std::to_string(noise_floor));
  check::at_least(max_regions, 0, fn, "max_regions");
  check::positive(region_cell_mean, fn, "region_cell_mean");
  check::at_least(region_link, 0, fn, "region_link");
  check::at_least(region_min_cells, 1, fn, "region_min_cells");
  check::positive(region_gate, fn, "region_gate");
  check::at_least(region_hold_frames, 0, fn, "region_hold_frames");
}

MotionSaliency::MotionSaliency() : MotionSaliency(Params()) {}

MotionSaliency::MotionSaliency(const Params& params) : params_(params), path_(detail::fastest_simd_path()) {
  params_.validate();
}

void MotionSaliency::reset() {
  have_frame_ = false;
  size_ = cv::Size();
  result_.stamp = 0.0;
  result_.position = cv::Point2d();
  result_.velocity_vector = cv::Point2d();
  result_.velocity = 0.0;
  result_.mass = 0.0;
  result_.fresh = false;
  result_.valid = false;
  result_.regions.clear();
}

const SaliencyResult& MotionSaliency::update(const cv::Mat& frame, double stamp) {
  constexpr const char* fn = "MotionSaliency::update";
  check::image_type(frame, CV_8UC3, fn, "frame");
  check::finite(stamp, fn, "stamp");
  if (have_frame_) {
    check::image_size(frame, size_, fn, "frame");
    if (!(stamp > result_.stamp)) {
      check::fail(fn, "stamp", "must be greater than the previous stamp " + check::to_text(result_.stamp),
                  check::to_text(stamp));
    }
  }

  if (!have_frame_) {
    // First frame: no difference yet. Buffers for the regions are sized once here.
    size_ = frame.size();
    current_ = 0;
    mean_gray(frame, gray_[0]);
    gray_[1].create(size_, CV_8UC1);
    diff_.create(size_, CV_8UC1);
    diff_.setTo(0);
    const int cols = (size_.width + kCell - 1) / kCell;
    const int rows = (size_.height + kCell - 1) / kCell;
    moving_.assign(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows), 0);
    dilated_.assign(moving_.size(), 0);
    linked_.assign(moving_.size(), 0);
    stack_.assign(moving_.size(), 0);
    const auto k = static_cast<std::size_t>(params_.max_regions);
    components_.reserve(k + 1);
    components_.clear();
    pairs_.reserve(k * k);
    pairs_.clear();
    matched_.reserve(k);
    result_.regions.reserve(k);
    result_.regions.clear();
    cells_ = detail::MotionCells();
    cells_.cols = cols;
    cells_.rows = rows;
    have_frame_ = true;
    result_.stamp = stamp;
    result_.position = cv::Point2d(0.5 * (size_.width - 1), 0.5 * (size_.height - 1));
    result_.velocity_vector = cv::Point2d();
    result_.velocity = 0.0;
    result_.mass = 0.0;
    result_.fresh = false;
    result_.valid = false;
    return result_;
  }

  const double dt = stamp - result_.stamp;
  const int previous = current_;
  current_ = 1 - current_;
  detail::motion_pass(path_, frame, gray_[previous], gray_[current_], diff_, params_.noise_floor, cells_, scratch_);

  // eq. (2): centre of mass when the optical mass is enough, else the previous point.
  const double mass = static_cast<double>(cells_.total_mass);
  const double threshold = params_.min_mean_difference * static_cast<double>(size_.area());
  const bool fresh = mass > 0.0 && mass >= threshold;
  const cv::Point2d before = result_.position;
  result_.mass = mass;
  result_.fresh = fresh;
  if (fresh) {
    const cv::Point2d centre(static_cast<double>(cells_.total_x) / mass, static_cast<double>(cells_.total_y) / mass);
    // eq. (3): V_s = |dX_s/dt|; no velocity across the jump from "no point yet".
    result_.velocity_vector = result_.valid ? (centre - before) * (1.0 / dt) : cv::Point2d();
    result_.position = centre;
    result_.valid = true;
  } else {
    result_.velocity_vector = cv::Point2d();
  }
  result_.velocity = std::hypot(result_.velocity_vector.x, result_.velocity_vector.y);
  result_.stamp = stamp;

  if (params_.max_regions > 0) {
    find_components();
    track_regions(dt);
  }
  return result_;
}

// Moving cells → components of the moving cells dilated by region_link cells (8-connected);
// keeps the max_regions largest by mass.
void MotionSaliency::find_components() {
  const int cols = cells_.cols;
  const int rows = cells_.rows;
  const int stride = cells_.stride;
  const int link = params_.region_link;
  for (int r = 0; r < rows; ++r) {
    const int h = std::min(kCell, size_.height - r * kCell);
    for (int c = 0; c < cols; ++c) {
      const int w = std::min(kCell, size_.width - c * kCell);
      const double m = cells_.mass[static_cast<std::size_t>(r) * stride + c];
      moving_[static_cast<std::size_t>(r) * cols + c] = m > 0.0 && m >= params_.region_cell_mean * w * h ? 1 : 0;
    }
  }
  // Separable dilation (a square of side 2 · link + 1) with running counts.
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* in = &moving_[static_cast<std::size_t>(r) * cols];
    std::uint8_t* out = &dilated_[static_cast<std::size_t>(r) * cols];
    int count = 0;
    for (int c = 0; c < std::min(link, cols); ++c) count += in[c];
    for (int c = 0; c < cols; ++c) {
      if (c + link < cols) count += in[c + link];
      if (c - link - 1 >= 0) count -= in[c - link - 1];
      out[c] = count > 0 ? 1 : 0;
    }
  }
  for (int c = 0; c < cols; ++c) {
    int count = 0;
    for (int r = 0; r < std::min(link, rows); ++r) count += dilated_[static_cast<std::size_t>(r) * cols + c];
    for (int r = 0; r < rows; ++r) {
      if (r + link < rows) count += dilated_[static_cast<std::size_t>(r + link) * cols + c];
      if (r - link - 1 >= 0) count -= dilated_[static_cast<std::size_t>(r - link - 1) * cols + c];
      linked_[static_cast<std::size_t>(r) * cols + c] = count > 0 ? 1 : 0;
    }
  }

  components_.clear();
  const auto k = static_cast<std::size_t>(params_.max_regions);
  for (int seed = 0; seed < cols * rows; ++seed) {
    if (moving_[static_cast<std::size_t>(seed)] == 0 || linked_[static_cast<std::size_t>(seed)] == 0) continue;
    Component comp;
    comp.c0 = comp.r0 = std::numeric_limits<int>::max();
    comp.c1 = comp.r1 = -1;
    int top = 0;
    stack_[static_cast<std::size_t>(top++)] = seed;
    linked_[static_cast<std::size_t>(seed)] = 0;
    while (top > 0) {
      const int cell = stack_[static_cast<std::size_t>(--top)];
      const int c = cell % cols;
      const int r = cell / cols;
      // Every cell of the dilated component adds its I_f (edges of the object below the cell
      // threshold included); the moving cells give the count and the box.
      const std::size_t i = static_cast<std::size_t>(r) * stride + c;
      const double m = cells_.mass[i];
      comp.mass += m;
      comp.sx += static_cast<double>(kCell * c) * m + cells_.mx[i];
      comp.sy += static_cast<double>(kCell * r) * m + cells_.my[i];
      if (moving_[static_cast<std::size_t>(cell)] != 0) {
        ++comp.cells;
        comp.c0 = std::min(comp.c0, c);
        comp.c1 = std::max(comp.c1, c);
        comp.r0 = std::min(comp.r0, r);
        comp.r1 = std::max(comp.r1, r);
      }
      for (int dr = -1; dr <= 1; ++dr) {
        const int rr = r + dr;
        if (rr < 0 || rr >= rows) continue;
        for (int dc = -1; dc <= 1; ++dc) {
          const int cc = c + dc;
          if (cc < 0 || cc >= cols) continue;
          const int next = rr * cols + cc;
          if (linked_[static_cast<std::size_t>(next)] != 0) {
            linked_[static_cast<std::size_t>(next)] = 0;
            stack_[static_cast<std::size_t>(top++)] = next;
          }
        }
      }
    }
    if (comp.cells < params_.region_min_cells) continue;
    // Insert by decreasing mass into the k largest.
    if (components_.size() == k && !(comp.mass > components_.back().mass)) continue;
    auto at = std::find_if(components_.begin(), components_.end(),
                           [&comp](const Component& other) { return comp.mass > other.mass; });
    components_.insert(at, comp);
    if (components_.size() > k) components_.pop_back();
  }
}

// Greedy nearest-neighbour association of components with the tracked regions.
void MotionSaliency::track_regions(double dt) {
  std::vector<MotionRegion>& tracks = result_.regions;
  pairs_.clear();
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const cv::Point2d predicted = tracks[t].position + tracks[t].velocity * dt;
    for (std::size_t j = 0; j < components_.size(); ++j) {
      const Component& comp = components_[j];
      const cv::Point2d centre(comp.sx / comp.mass, comp.sy / comp.mass);
      const double d = std::hypot(centre.x - predicted.x, centre.y - predicted.y);
      if (d <= params_.region_gate) pairs_.push_back({d, static_cast<int>(t), static_cast<int>(j)});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    if (a.track != b.track) return a.track < b.track;
    return a.component < b.component;
  });

  auto describe = [this](MotionRegion& region, const Component& comp) {
    region.mass = comp.mass;
    region.cells = comp.cells;
    const int x0 = comp.c0 * kCell;
    const int y0 = comp.r0 * kCell;
    const int x1 = std::min(size_.width, (comp.c1 + 1) * kCell);
    const int y1 = std::min(size_.height, (comp.r1 + 1) * kCell);
    region.bbox = cv::Rect(x0, y0, x1 - x0, y1 - y0);
    region.missed = 0;
    region.fresh = true;
  };

  // matched_[t]: track t matched; component j used: its mass is set negative meanwhile.
  matched_.assign(tracks.size(), 0);
  for (const Pair& p : pairs_) {
    Component& comp = components_[static_cast<std::size_t>(p.component)];
    if (matched_[static_cast<std::size_t>(p.track)] != 0 || comp.cells < 0) continue;
    MotionRegion& region = tracks[static_cast<std::size_t>(p.track)];
    const cv::Point2d centre(comp.sx / comp.mass, comp.sy / comp.mass);
    region.velocity = (centre - region.position) * (1.0 / dt);
    region.speed = std::hypot(region.velocity.x, region.velocity.y);
    region.position = centre;
    ++region.age;
    describe(region, comp);
    matched_[static_cast<std::size_t>(p.track)] = 1;
    comp.cells = -comp.cells;  // used
  }
  // Unmatched tracks are held (position kept, no motion) until they have been missed too long.
  std::size_t kept = 0;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    MotionRegion& region = tracks[t];
    if (matched_[t] == 0) {
      ++region.missed;
      ++region.age;
      region.fresh = false;
      region.mass = 0.0;
      region.velocity = cv::Point2d();
      region.speed = 0.0;
      if (region.missed > params_.region_hold_frames) continue;
    }
    if (kept != t) tracks[kept] = region;
    ++kept;
  }
  tracks.resize(kept);
  // New regions (largest first) take free slots, else replace the longest-missed held one.
  const auto k = static_cast<std::size_t>(params_.max_regions);
  for (Component& comp : components_) {
    if (comp.cells < 0) {
      comp.cells = -comp.cells;
      continue;
    }
    if (tracks.size() == k) {
      auto victim = tracks.end();
      for (auto it = tracks.begin(); it != tracks.end(); ++it) {
        if (it->missed > 0 && (victim == tracks.end() || it->missed > victim->missed)) victim = it;
      }
      if (victim == tracks.end()) break;  // all seen this frame
      tracks.erase(victim);
    }
    MotionRegion region;
    region.id = next_id_++;
    region.position = cv::Point2d(comp.sx / comp.mass, comp.sy / comp.mass);
    describe(region, comp);
    tracks.push_back(region);  // ids increase, so the list stays sorted by id
  }
}

}  // namespace sensorimotor
