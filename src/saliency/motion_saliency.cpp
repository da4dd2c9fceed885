#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/saliency/motion_saliency.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace sensorimotor {
namespace {

constexpr int kCell = detail::MotionCells::kSize;
constexpr int kMaxRegions = 256;     // Params::max_regions
constexpr int kMaxRegionLink = 100;  // Params::region_link, cells (800 px)
constexpr double kMinFrameInterval = 1e-9;  // s between two stamps

}  // namespace

void MotionSaliency::Params::validate() const {
  constexpr const char* fn = "MotionSaliency::Params";
  check::non_negative(min_mean_difference, fn, "min_mean_difference");
  if (noise_floor < 0 || noise_floor > 254) check::fail(fn, "noise_floor", "must be in [0, 254]", std::to_string(noise_floor));
  if (max_regions < 0 || max_regions > kMaxRegions) {  // the tracker holds max_regions² pairs
    check::fail(fn, "max_regions", "must be in [0, " + std::to_string(kMaxRegions) + "]", std::to_string(max_regions));
  }
  check::positive(region_cell_mean, fn, "region_cell_mean");
  if (region_link < 0 || region_link > kMaxRegionLink) {  // the cell grid is padded by 2 · region_link + 1
    check::fail(fn, "region_link", "must be in [0, " + std::to_string(kMaxRegionLink) + "]", std::to_string(region_link));
  }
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
    // At least 1 ns later: V_s = |ΔX_s| / Δt overflows for Δt near 1e-300.
    if (!(stamp - result_.stamp >= kMinFrameInterval)) {
      check::fail(fn, "stamp", "must be greater than the previous stamp " + check::to_text(result_.stamp) + " by at least 1e-9 s",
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
    const int pad = 2 * params_.region_link + 1;
    const std::size_t padded = static_cast<std::size_t>(cols + 2 * pad) * static_cast<std::size_t>(rows + 2 * pad);
    moving_.assign(padded, 0);
    dilated_.assign(padded, 0);
    linked_.assign(padded, 0);
    stack_.assign(padded, 0);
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
// keeps the max_regions largest by mass. The grid is padded by 2 · link + 1 empty cells on
// every side, so the dilation windows and the search never leave it.
void MotionSaliency::find_components() {
  const int cols = cells_.cols;
  const int rows = cells_.rows;
  const int stride = cells_.stride;
  const int link = params_.region_link;
  const int pad = 2 * link + 1;
  const int pcols = cols + 2 * pad;
  const int prows = rows + 2 * pad;
  auto at = [pcols](std::vector<std::uint8_t>& grid, int r, int c) { return &grid[static_cast<std::size_t>(r) * pcols + c]; };

  // A cell moves when Σ I_f ≥ region_cell_mean · (its pixel count). No cell moves above a
  // mean of 255, so the threshold is capped there (it must fit the uint32 cell sums).
  const double cell_mean = std::min(params_.region_cell_mean, 256.0);
  const int last_w = size_.width - (cols - 1) * kCell;
  for (int r = 0; r < rows; ++r) {
    const int h = std::min(kCell, size_.height - r * kCell);
    const auto full = static_cast<std::uint32_t>(std::ceil(cell_mean * kCell * h));
    const auto last = static_cast<std::uint32_t>(std::ceil(cell_mean * last_w * h));
    const std::uint32_t* mass = &cells_.mass[static_cast<std::size_t>(r) * stride];
    std::uint8_t* out = at(moving_, r + pad, pad);
    // 2: moving; 1: some I_f below the threshold; 0: none.
    for (int c = 0; c < cols - 1; ++c) out[c] = mass[c] >= full ? 2 : (mass[c] > 0 ? 1 : 0);
    out[cols - 1] = mass[cols - 1] >= last ? 2 : (mass[cols - 1] > 0 ? 1 : 0);
  }
  // Dilation by a square of side 2 · link + 1: rows, then columns.
  const int c_lo = link + 1, c_hi = pcols - link - 1;
  for (int r = pad; r < pad + rows; ++r) {
    std::uint8_t* out = at(dilated_, r, 0);
    std::fill(out + c_lo, out + c_hi, std::uint8_t{0});
    for (int j = -link; j <= link; ++j) {
      const std::uint8_t* in = at(moving_, r, j);
      for (int c = c_lo; c < c_hi; ++c) out[c] |= static_cast<std::uint8_t>(in[c] >> 1);
    }
  }
  for (int r = link + 1; r < prows - link - 1; ++r) {
    std::uint8_t* out = at(linked_, r, 0);
    std::fill(out + c_lo, out + c_hi, std::uint8_t{0});
    for (int j = -link; j <= link; ++j) {
      const std::uint8_t* in = at(dilated_, r + j, 0);
      for (int c = c_lo; c < c_hi; ++c) out[c] |= in[c];
    }
  }

  components_.clear();
  const auto k = static_cast<std::size_t>(params_.max_regions);
  for (int sr = pad; sr < pad + rows; ++sr) {
    const std::uint8_t* row = at(moving_, sr, 0);
    for (int sc = pad; sc < pad + cols; ++sc) {
      // Skip 8 still cells at a time.
      if (sc + 8 <= pad + cols) {
        std::uint64_t word;
        std::memcpy(&word, row + sc, sizeof word);
        if (word == 0) {
          sc += 7;
          continue;
        }
      }
      const int seed = sr * pcols + sc;
      if (row[sc] != 2 || linked_[static_cast<std::size_t>(seed)] == 0) continue;
      std::int64_t mass = 0, sx = 0, sy = 0;
      int count = 0, c0 = cols, r0 = rows, c1 = -1, r1 = -1;
      int top = 0;
      stack_[static_cast<std::size_t>(top++)] = seed;
      linked_[static_cast<std::size_t>(seed)] = 0;
      while (top > 0) {
        const int cell = stack_[static_cast<std::size_t>(--top)];
        // Every cell of the dilated component adds its I_f (faint edges of the object below
        // the cell threshold included); the moving cells give the count and the box. Cells
        // of the padding have flag 0.
        if (const std::uint8_t flag = moving_[static_cast<std::size_t>(cell)]; flag != 0) {
          const int r = cell / pcols - pad;
          const int c = cell % pcols - pad;
          const std::size_t i = static_cast<std::size_t>(r) * stride + c;
          const std::uint32_t m = cells_.mass[i];
          mass += m;
          sx += static_cast<std::int64_t>(kCell * c) * m + cells_.mx[i];
          sy += static_cast<std::int64_t>(kCell * r) * m + cells_.my[i];
          if (flag == 2) {
            ++count;
            c0 = std::min(c0, c);
            c1 = std::max(c1, c);
            r0 = std::min(r0, r);
            r1 = std::max(r1, r);
          }
        }
        for (const int next : {cell - pcols - 1, cell - pcols, cell - pcols + 1, cell - 1, cell + 1, cell + pcols - 1,
                               cell + pcols, cell + pcols + 1}) {
          if (linked_[static_cast<std::size_t>(next)] != 0) {
            linked_[static_cast<std::size_t>(next)] = 0;
            stack_[static_cast<std::size_t>(top++)] = next;
          }
        }
      }
      if (count < params_.region_min_cells) continue;
      Component comp;
      comp.mass = static_cast<double>(mass);
      comp.sx = static_cast<double>(sx);
      comp.sy = static_cast<double>(sy);
      comp.cells = count;
      comp.c0 = c0;
      comp.r0 = r0;
      comp.c1 = c1;
      comp.r1 = r1;
      // Insert by decreasing mass into the k largest.
      if (components_.size() == k && !(comp.mass > components_.back().mass)) continue;
      auto pos = std::find_if(components_.begin(), components_.end(),
                              [&comp](const Component& other) { return comp.mass > other.mass; });
      components_.insert(pos, comp);
      if (components_.size() > k) components_.pop_back();
    }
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
