#include <sensorimotor/approach/colour_blobs.hpp>

#include <sensorimotor/core/validate.hpp>

#include <algorithm>
#include <array>
#include <climits>
#include <cstdint>
#include <string>

namespace sensorimotor {

void ColourBlobDetector::Params::validate() const {
  constexpr const char* fn = "ColourBlobDetector::Params::validate";
  if (tolerance < 0 || tolerance > 255) check::fail(fn, "tolerance", "must be in [0, 255]", std::to_string(tolerance));
  if (min_area < 1 || min_area > 100000000) check::fail(fn, "min_area", "must be in [1, 100000000]", std::to_string(min_area));
  if (max_blobs < 1 || max_blobs > max_blobs_limit) {
    check::fail(fn, "max_blobs", "must be in [1, " + std::to_string(max_blobs_limit) + "]", std::to_string(max_blobs));
  }
  topology.validate();
}

ColourBlobDetector::ColourBlobDetector(const Params& params)
    : params_((params.validate(), params)), blobs_(params.max_blobs), kept_component_(params.max_blobs) {}

ColourBlobDetector::ColourBlobDetector(const ColourBlobDetector& other)
    : params_(other.params_),
      size_(other.size_),
      mask_(other.mask_.clone()),
      runs_(other.runs_),
      row_start_(other.row_start_),
      parent_(other.parent_),
      component_(other.component_),
      moments_(other.moments_),
      boxes_(other.boxes_),
      order_(other.order_),
      slot_(other.slot_),
      blobs_(other.blobs_),
      kept_component_(other.kept_component_),
      top_(other.top_),
      bottom_(other.bottom_),
      left_(other.left_),
      right_(other.right_),
      count_(other.count_) {
  // Copies keep the reserved capacities, so a copy is as allocation-free as the original.
  runs_.reserve(other.runs_.capacity());
  parent_.reserve(other.parent_.capacity());
  component_.reserve(other.component_.capacity());
  moments_.reserve(other.moments_.capacity());
  boxes_.reserve(other.boxes_.capacity());
  order_.reserve(other.order_.capacity());
}

ColourBlobDetector& ColourBlobDetector::operator=(const ColourBlobDetector& other) {
  if (this != &other) {
    ColourBlobDetector copy(other);
    *this = std::move(copy);
  }
  return *this;
}

void ColourBlobDetector::check_index(std::size_t i, const char* function) const {
  if (i >= count_) check::fail(function, "i", "must be < count() = " + std::to_string(count_), std::to_string(i));
}

const BlobFeatures& ColourBlobDetector::blob(std::size_t i) const {
  check_index(i, "ColourBlobDetector::blob");
  return blobs_[i];
}

cv::Rect ColourBlobDetector::bounding_box(std::size_t i) const {
  check_index(i, "ColourBlobDetector::bounding_box");
  return boxes_[static_cast<std::size_t>(kept_component_[i])];
}

bool ColourBlobDetector::touches_border(std::size_t i) const {
  check_index(i, "ColourBlobDetector::touches_border");
  const cv::Rect& b = boxes_[static_cast<std::size_t>(kept_component_[i])];
  return b.x == 0 || b.y == 0 || b.x + b.width == size_.width || b.y + b.height == size_.height;
}

// Storage for frames of `size`: at most ⌈w/2⌉ runs per row (runs are separated by a pixel).
void ColourBlobDetector::reserve(cv::Size size) {
  if (size == size_) return;
  size_ = size;
  mask_.create(size, CV_8UC1);
  const std::size_t max_runs = static_cast<std::size_t>(size.height) * static_cast<std::size_t>((size.width + 1) / 2);
  runs_.clear();
  runs_.reserve(max_runs);
  parent_.resize(max_runs);
  component_.resize(max_runs);
  moments_.clear();
  moments_.reserve(max_runs);
  boxes_.clear();
  boxes_.reserve(max_runs);
  order_.clear();
  order_.reserve(max_runs);
  slot_.resize(max_runs);
  row_start_.resize(static_cast<std::size_t>(size.height) + 1);
  top_.resize(static_cast<std::size_t>(size.width));
  bottom_.resize(static_cast<std::size_t>(size.width));
  left_.resize(static_cast<std::size_t>(size.height));
  right_.resize(static_cast<std::size_t>(size.height));
}

int ColourBlobDetector::find(int r) {
  while (parent_[static_cast<std::size_t>(r)] != r) {
    parent_[static_cast<std::size_t>(r)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(r)])];  // path halving
    r = parent_[static_cast<std::size_t>(r)];
  }
  return r;
}

std::size_t ColourBlobDetector::detect(const cv::Mat& bgr, const Eigen::Vector2d& neck) {
  constexpr const char* fn = "ColourBlobDetector::detect";
  check::image_type(bgr, CV_8UC3, fn, "bgr");
  if (bgr.cols > max_side || bgr.rows > max_side) {
    check::fail(fn, "bgr", "must be at most " + std::to_string(max_side) + " px a side", check::to_text(bgr.size()));
  }
  check::finite(neck, fn, "neck");
  reserve(bgr.size());
  const int w = bgr.cols, h = bgr.rows;

  // Salient pixels: every channel within the tolerance (branch-free per pixel).
  int lo[3], hi[3];
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::max(0, params_.colour[c] - params_.tolerance);
    hi[c] = std::min(255, params_.colour[c] + params_.tolerance);
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int b = p[3 * x], g = p[3 * x + 1], r = p[3 * x + 2];
      const bool in = (b >= lo[0]) & (b <= hi[0]) & (g >= lo[1]) & (g <= hi[1]) & (r >= lo[2]) & (r <= hi[2]);
      m[x] = static_cast<std::uint8_t>(-static_cast<int>(in));
    }
  }

  // Runs, row by row, each joined with the runs of the row above that it touches (8-connected).
  runs_.clear();
  for (int y = 0; y < h; ++y) {
    row_start_[static_cast<std::size_t>(y)] = static_cast<int>(runs_.size());
    const std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
    int x = 0;
    while (x < w) {
      while (x < w && m[x] == 0) ++x;
      if (x == w) break;
      const int x0 = x;
      while (x < w && m[x] != 0) ++x;
      const int r = static_cast<int>(runs_.size());
      runs_.push_back({y, x0, x - 1});
      parent_[static_cast<std::size_t>(r)] = r;
    }
  }
  row_start_[static_cast<std::size_t>(h)] = static_cast<int>(runs_.size());
  for (int y = 1; y < h; ++y) {
    int q = row_start_[static_cast<std::size_t>(y - 1)];
    const int q_end = row_start_[static_cast<std::size_t>(y)], r_end = row_start_[static_cast<std::size_t>(y) + 1];
    for (int r = q_end; r < r_end; ++r) {
      const Run& run = runs_[static_cast<std::size_t>(r)];
      while (q < q_end && runs_[static_cast<std::size_t>(q)].x1 < run.x0 - 1) ++q;  // ends before run's reach
      for (int k = q; k < q_end && runs_[static_cast<std::size_t>(k)].x0 <= run.x1 + 1; ++k) {
        const int a = find(r), b = find(k);
        if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);  // root = earliest run
      }
    }
  }

  // Components in raster order of their first run, with moments and pixel boxes.
  moments_.clear();
  boxes_.clear();
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const int root = find(static_cast<int>(r));
    int c;
    if (root == static_cast<int>(r)) {
      c = static_cast<int>(moments_.size());
      moments_.emplace_back();
      boxes_.emplace_back(runs_[r].x0, runs_[r].y, 0, 0);
    } else {
      c = component_[static_cast<std::size_t>(root)];
    }
    component_[r] = c;
    const Run& run = runs_[r];
    moments_[static_cast<std::size_t>(c)].add_run(run.y, run.x0, run.x1);
    cv::Rect& b = boxes_[static_cast<std::size_t>(c)];
    const int bx1 = std::max(b.x + b.width, run.x1 + 1), by1 = std::max(b.y + b.height, run.y + 1);
    b.x = std::min(b.x, run.x0);
    b.y = std::min(b.y, run.y);
    b.width = bx1 - b.x;
    b.height = by1 - b.y;
  }

  // The largest components of at least min_area pixels.
  order_.clear();
  for (std::size_t c = 0; c < moments_.size(); ++c) {
    if (moments_[c].m00 >= params_.min_area) order_.push_back(static_cast<int>(c));
  }
  count_ = std::min(order_.size(), params_.max_blobs);
  std::partial_sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(count_), order_.end(), [this](int a, int b) {
    const double aa = moments_[static_cast<std::size_t>(a)].m00, ab = moments_[static_cast<std::size_t>(b)].m00;
    return aa > ab || (aa == ab && a < b);
  });
  std::fill(slot_.begin(), slot_.begin() + static_cast<std::ptrdiff_t>(moments_.size()), -1);
  for (std::size_t s = 0; s < count_; ++s) {
    kept_component_[s] = order_[s];
    slot_[static_cast<std::size_t>(order_[s])] = static_cast<int>(s);
  }

  // Boxes along each kept blob's γ, then the features and the topology of the kept set.
  std::array<BoxExtents, max_blobs_limit> extents;
  for (std::size_t s = 0; s < count_; ++s) extents[s] = BoxExtents(moments_[static_cast<std::size_t>(kept_component_[s])].orientation());
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const int s = slot_[static_cast<std::size_t>(component_[r])];
    if (s >= 0) extents[static_cast<std::size_t>(s)].add_run(runs_[r].y, runs_[r].x0, runs_[r].x1);
  }
  for (std::size_t s = 0; s < count_; ++s) {
    blobs_[s] = blob_features(moments_[static_cast<std::size_t>(kept_component_[s])], extents[s].box(), neck);
  }
  assign_topology(blobs_.data(), count_, params_.topology);
  return count_;
}

std::optional<FaceTrapezoid> ColourBlobDetector::face(std::size_t i) {
  check_index(i, "ColourBlobDetector::face");
  const int c = kept_component_[i];
  const cv::Rect& b = boxes_[static_cast<std::size_t>(c)];
  std::fill(top_.begin() + b.x, top_.begin() + b.x + b.width, INT_MAX);
  std::fill(bottom_.begin() + b.x, bottom_.begin() + b.x + b.width, INT_MIN);
  // Only the component's own runs, within its rows.
  for (int y = b.y; y < b.y + b.height; ++y) {
    int first = INT_MAX, last = INT_MIN;
    for (int r = row_start_[static_cast<std::size_t>(y)]; r < row_start_[static_cast<std::size_t>(y) + 1]; ++r) {
      if (component_[static_cast<std::size_t>(r)] != c) continue;
      const Run& run = runs_[static_cast<std::size_t>(r)];
      first = std::min(first, run.x0);
      last = std::max(last, run.x1);
      for (int x = run.x0; x <= run.x1; ++x) {
        top_[static_cast<std::size_t>(x)] = std::min(top_[static_cast<std::size_t>(x)], y);
        bottom_[static_cast<std::size_t>(x)] = std::max(bottom_[static_cast<std::size_t>(x)], y);
      }
    }
    left_[static_cast<std::size_t>(y)] = first;
    right_[static_cast<std::size_t>(y)] = last;
  }
  return FaceLocaliser::fit_extents(top_.data() + b.x, bottom_.data() + b.x, b.x, b.width, left_.data() + b.y,
                                    right_.data() + b.y, b.y, b.height);
}

}  // namespace sensorimotor
