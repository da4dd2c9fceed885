#include <sensorimotor/testbed/can_table.hpp>

#include <sensorimotor/core/validate.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace sensorimotor::testbed {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNear = 0.02;  // m: the near plane polygons are clipped to

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// Smooth value noise in [−1, 1] of a 2-D coordinate (cells of size 1), from a seed.
double value_noise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto hash = [seed](long long i, long long j) {
    std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL ^ seed;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 29;
    return static_cast<double>(h >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  const long long i = static_cast<long long>(fx), j = static_cast<long long>(fy);
  const double u = x - fx, v = y - fy;
  const double su = u * u * (3 - 2 * u), sv = v * v * (3 - 2 * v);
  const double a = hash(i, j), b = hash(i + 1, j), c = hash(i, j + 1), d = hash(i + 1, j + 1);
  return (a + (b - a) * su) + ((c + (d - c) * su) - (a + (b - a) * su)) * sv;
}

cv::Vec3b shade(const cv::Vec3b& base, double f) {
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) out[c] = cv::saturate_cast<std::uint8_t>(base[c] * f);
  return out;
}

}  // namespace

void CanTable::Params::validate() const {
  constexpr const char* fn = "CanTable::Params::validate";
  if (cans < 1 || cans > max_cans) check::fail(fn, "cans", "must be in [1, " + std::to_string(max_cans) + "]", std::to_string(cans));
  if (target < 0 || target >= cans) check::fail(fn, "target", "must be in [0, cans)", std::to_string(target));
  for (const double v : {can_width, can_depth, can_height, table_height, fx, fy, neck_speed, walk_vx, walk_vy, walk_omega, delay_mean}) {
    check::positive(v, fn, "a size, focal length or speed");
  }
  for (const double v : {spacing, table_overhang, walk_noise, pace_noise, slip_rate, slip_xy, slip_yaw, delay_jitter, peak_probability,
                         peak_min, miss_probability, false_blob_probability, pixel_noise}) {
    check::non_negative(v, fn, "a spacing, noise or probability");
  }
  if (peak_max < peak_min) check::fail(fn, "peak_max", "must be >= peak_min", check::to_text(peak_max));
  if (size.width < 16 || size.height < 16 || size.width > 4096 || size.height > 4096) {
    check::fail(fn, "size", "must be in [16, 4096] a side", check::to_text(size));
  }
  if (!(neck_lower[0] < neck_upper[0] && neck_lower[1] < neck_upper[1])) check::fail(fn, "neck_lower", "must be < neck_upper", "not");
}

CanTable::CanTable(DeterministicClock& clock, const Params& params)
    : clock_(&clock), params_((params.validate(), params)), base_(*this), neck_(*this), camera_(*this), rng_(params.seed) {
  pose_ = params.start;
  synced_ = clock.now();
  neck_q_ = params.neck_start.cwiseMax(params.neck_lower).cwiseMin(params.neck_upper);
  neck_target_ = neck_q_;
  twist_end_ = synced_;
  // A noise tile 512 rows × 3·512 bytes; each frame adds it from a random offset.
  noise_.create(512, 3 * 512 + 3 * params.size.width, CV_8SC1);
  for (int y = 0; y < noise_.rows; ++y) {
    auto* row = noise_.ptr<std::int8_t>(y);
    for (int x = 0; x < noise_.cols; ++x) {
      row[x] = static_cast<std::int8_t>(std::clamp(std::lround(normal() * params.pixel_noise), -127L, 127L));
    }
  }
}

double CanTable::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double CanTable::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53, u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

// Integrates the walk (a constant body-frame twist until twist_end_) and the neck to now.
void CanTable::sync() const {
  const double now = clock_->now();
  if (!(now > synced_)) return;
  const double walk = std::max(0.0, std::min(now, twist_end_) - synced_);
  if (walk > 0.0) {
    const double th = twist_[2] * walk;
    double a, b;
    if (std::abs(th) < 1e-9) {
      a = 1.0;
      b = th / 2.0;
    } else {
      a = std::sin(th) / th;
      b = (1.0 - std::cos(th)) / th;
    }
    const double dx = (a * twist_[0] - b * twist_[1]) * walk, dy = (b * twist_[0] + a * twist_[1]) * walk;
    const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
    pose_.x += c * dx - s * dy;
    pose_.y += s * dx + c * dy;
    pose_.yaw = wrap(pose_.yaw + th);
  }
  const double dt = now - synced_;
  const Eigen::Vector2d before = neck_q_;
  for (int j = 0; j < 2; ++j) {
    double q = neck_q_[j];
    if (neck_velocity_mode_) {
      q += neck_velocity_[j] * dt;
    } else {
      const double step = params_.neck_speed * dt;
      q += std::clamp(neck_target_[j] - q, -step, step);
    }
    neck_q_[j] = std::clamp(q, params_.neck_lower[j], params_.neck_upper[j]);
  }
  neck_achieved_ = (neck_q_ - before) / dt;
  synced_ = now;
}

Pose2 CanTable::pose() const {
  sync();
  return pose_;
}

Eigen::Vector3d CanTable::face_centre(int i) const {
  const double pitch = params_.can_width + params_.spacing;
  return {0.0, ((params_.cans - 1) / 2.0 - i) * pitch, params_.table_height + params_.can_height / 2.0};
}

std::array<double, 4> CanTable::can_location(int i) const {
  sync();
  const Eigen::Vector3d f = face_centre(i);
  const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
  const double px = f.x() - pose_.x, py = f.y() - pose_.y;
  const double x = c * px + s * py, y = -s * px + c * py;
  return {std::hypot(x, y), std::atan2(y, x), f.z(), wrap(-pose_.yaw)};
}

Pose2 CanTable::goal(int i, double rho) const {
  const Eigen::Vector3d f = face_centre(i);
  return {f.x() - rho, f.y(), 0.0};
}

std::pair<double, double> CanTable::goal_error(int i, double rho) const {
  sync();
  const Pose2 g = goal(i, rho);
  return {std::hypot(pose_.x - g.x, pose_.y - g.y), std::abs(wrap(pose_.yaw - g.yaw))};
}

Eigen::Matrix3d CanTable::world_R_head() const {
  return (Eigen::AngleAxisd(pose_.yaw + neck_q_[1], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(neck_q_[0], Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

Eigen::Vector3d CanTable::camera_centre() const {
  const Eigen::Matrix3d world_R_G = Eigen::AngleAxisd(pose_.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Eigen::Vector3d(pose_.x, pose_.y, 0.0) + world_R_G * params_.neck_pivot + world_R_head() * params_.camera_in_head;
}

// --- the robot interfaces ---

void CanTable::Base::command_velocity(const robot::PlanarVelocity& v) {
  CanTable& w = *world_;
  w.sync();
  const bool zero = v.vx == 0.0 && v.vy == 0.0 && v.omega == 0.0;
  const double f = zero ? 1.0 : 1.0 + w.params_.walk_noise * w.normal();
  w.twist_[0] = v.vx * f;
  w.twist_[1] = v.vy * f;
  w.twist_[2] = v.omega * f;
  w.twist_end_ = zero ? w.clock_->now() : std::numeric_limits<double>::infinity();
}

void CanTable::Base::command_displacement(const robot::PlanarDisplacement& d) {
  CanTable& w = *world_;
  w.sync();
  const Params& p = w.params_;
  const double now = w.clock_->now();
  double T = std::max({std::abs(d.dx) / p.walk_vx, std::abs(d.dy) / p.walk_vy, std::abs(d.dyaw) / p.walk_omega});
  if (!(T > 0.0) || !std::isfinite(T)) {
    w.twist_end_ = now;
    return;
  }
  // What is actually walked: noise on each component, slips at slip_rate per second, a pace of its own.
  const double root_T = std::sqrt(T);
  double dx = d.dx * (1.0 + p.walk_noise * w.normal()) + p.walk_noise_abs[0] * root_T * w.normal();
  double dy = d.dy * (1.0 + p.walk_noise * w.normal()) + p.walk_noise_abs[1] * root_T * w.normal();
  double th = d.dyaw * (1.0 + p.walk_noise * w.normal()) + p.walk_noise_abs[2] * root_T * w.normal();
  for (double t = -std::log(1.0 - w.uniform()) / std::max(p.slip_rate, 1e-300); t < T; t -= std::log(1.0 - w.uniform()) / p.slip_rate) {
    dx += p.slip_xy * w.normal();
    dy += p.slip_xy * w.normal();
    th += p.slip_yaw * w.normal();
  }
  T /= std::max(0.2, 1.0 + p.pace_noise * w.normal());
  // The constant twist reaching (dx, dy, th) in T.
  double a, b;
  if (std::abs(th) < 1e-9) {
    a = 1.0;
    b = th / 2.0;
  } else {
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th;
  }
  const double det = a * a + b * b;
  w.twist_[0] = (a * dx + b * dy) / det / T;
  w.twist_[1] = (-b * dx + a * dy) / det / T;
  w.twist_[2] = th / T;
  w.twist_end_ = now + T;
}

bool CanTable::Base::moving() const {
  const CanTable& w = *world_;
  w.sync();
  return w.clock_->now() < w.twist_end_ && (w.twist_[0] != 0.0 || w.twist_[1] != 0.0 || w.twist_[2] != 0.0);
}

void CanTable::Neck::read_positions(Eigen::VectorXd& q) const {
  world_->sync();
  q.resize(2);
  q[0] = world_->neck_q_[0];
  q[1] = world_->neck_q_[1];
}

void CanTable::Neck::read_velocities(Eigen::VectorXd& dq) const {
  world_->sync();
  dq.resize(2);
  dq[0] = world_->neck_achieved_[0];
  dq[1] = world_->neck_achieved_[1];
}

Eigen::VectorXd CanTable::Neck::lower_limits() const { return world_->params_.neck_lower; }
Eigen::VectorXd CanTable::Neck::upper_limits() const { return world_->params_.neck_upper; }

void CanTable::Neck::command_positions(const Eigen::VectorXd& q) {
  check::vector_size(q, 2, "CanTable::Neck::command_positions", "q");
  check::finite(q, "CanTable::Neck::command_positions", "q");
  world_->sync();
  world_->neck_velocity_mode_ = false;
  world_->neck_target_ = Eigen::Vector2d(q[0], q[1]).cwiseMax(world_->params_.neck_lower).cwiseMin(world_->params_.neck_upper);
}

void CanTable::Neck::command_velocities(const Eigen::VectorXd& dq) {
  check::vector_size(dq, 2, "CanTable::Neck::command_velocities", "dq");
  check::finite(dq, "CanTable::Neck::command_velocities", "dq");
  world_->sync();
  world_->neck_velocity_mode_ = true;
  world_->neck_velocity_ = Eigen::Vector2d(dq[0], dq[1]);
}

bool CanTable::Camera::grab_into(robot::Frame& frame) {
  CanTable& w = *world_;
  w.sync();
  frame.stamp = w.clock_->now();
  w.render(frame.image);
  const Params& p = w.params_;
  double delay = std::max(0.1 * p.delay_mean, p.delay_mean * (1.0 + p.delay_jitter * w.normal()));
  if (w.uniform() < p.peak_probability) delay += p.peak_min + (p.peak_max - p.peak_min) * w.uniform();
  w.last_delay_ = delay;
  w.clock_->advance(delay);  // the robot keeps walking while the frame is processed
  ++w.frames_;
  return true;
}

// --- rendering ---

void CanTable::draw_background(cv::Mat& image) const {
  const Params& p = params_;
  const Eigen::Matrix3d R = world_R_head();
  const Eigen::Vector3d c = camera_centre();
  const double table_far = 0.6, table_half = 0.75;
  const std::uint64_t seed = p.seed * 0x2545F4914F6CDD1DULL;
  for (int v = 0; v < p.size.height; ++v) {
    const Eigen::Vector3d row_dir = R.col(0) - ((v - p.cy) / p.fy) * R.col(2);
    auto* out = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < p.size.width; ++u) {
      const Eigen::Vector3d d = row_dir - ((u - p.cx) / p.fx) * R.col(1);
      double best = std::numeric_limits<double>::infinity();
      int surface = 0;  // 0 wall/sky, 1 table top, 2 table front, 3 floor
      if (d.z() < -1e-9) {
        const double t = (p.table_height - c.z()) / d.z();
        const double x = c.x() + t * d.x(), y = c.y() + t * d.y();
        if (t > 0 && x >= -p.table_overhang && x <= table_far && std::abs(y) <= table_half) best = t, surface = 1;
        const double tf = -c.z() / d.z();
        if (tf > 0 && tf < best) best = tf, surface = 3;
      }
      if (std::abs(d.x()) > 1e-9) {
        const double t = (-p.table_overhang - c.x()) / d.x();
        const double y = c.y() + t * d.y(), z = c.z() + t * d.z();
        if (t > 0 && t < best && z >= 0 && z <= p.table_height && std::abs(y) <= table_half) best = t, surface = 2;
        const double tw = (p.wall_distance - c.x()) / d.x();
        if (tw > 0 && tw < best) best = tw, surface = 0;
      }
      if (!std::isfinite(best)) {  // looking away from every surface
        out[u] = cv::Vec3b(175, 180, 185);
        continue;
      }
      const Eigen::Vector3d hit = c + best * d;
      switch (surface) {
        case 1:
          out[u] = shade(cv::Vec3b(85, 112, 130), 1.0 + 0.07 * value_noise(hit.x() * 25.0, hit.y() * 4.0, seed));
          break;
        case 2:
          out[u] = shade(cv::Vec3b(55, 72, 95), 1.0 + 0.05 * value_noise(hit.y() * 20.0, hit.z() * 20.0, seed + 1));
          break;
        case 3:
          out[u] = shade(cv::Vec3b(112, 108, 104), 1.0 + 0.10 * value_noise(hit.x() * 8.0, hit.y() * 8.0, seed + 2));
          break;
        default:
          out[u] = shade(cv::Vec3b(168, 178, 184), 1.0 + 0.08 * value_noise(hit.y() * 6.0, hit.z() * 6.0, seed + 3));
          break;
      }
    }
  }
}

// Projects a planar quad (world) into pixels, clipped to the near plane; false when nothing is left.
bool CanTable::project_face(const std::array<Eigen::Vector3d, 4>& corners, Polygon& out) const {
  const Params& p = params_;
  const Eigen::Matrix3d Rt = world_R_head().transpose();
  const Eigen::Vector3d c = camera_centre();
  std::array<Eigen::Vector3d, 8> in{}, clipped{};
  for (int k = 0; k < 4; ++k) in[static_cast<std::size_t>(k)] = Rt * (corners[static_cast<std::size_t>(k)] - c);
  int n = 0;
  for (int k = 0; k < 4; ++k) {  // Sutherland–Hodgman against h_x >= kNear
    const Eigen::Vector3d& a = in[static_cast<std::size_t>(k)];
    const Eigen::Vector3d& b = in[static_cast<std::size_t>((k + 1) % 4)];
    const bool ia = a.x() >= kNear, ib = b.x() >= kNear;
    if (ia) clipped[static_cast<std::size_t>(n++)] = a;
    if (ia != ib) clipped[static_cast<std::size_t>(n++)] = a + (b - a) * ((kNear - a.x()) / (b.x() - a.x()));
  }
  if (n < 3) return false;
  out.n = n;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& h = clipped[static_cast<std::size_t>(k)];
    out.p[static_cast<std::size_t>(k)] = cv::Point2d(p.cx - p.fx * h.y() / h.x(), p.cy - p.fy * h.z() / h.x());
  }
  return true;
}

// Fills the pixels whose centres lie inside the convex polygon.
void CanTable::fill(cv::Mat& image, const Polygon& poly, const cv::Vec3b& colour) {
  double y_lo = HUGE_VAL, y_hi = -HUGE_VAL;
  for (int k = 0; k < poly.n; ++k) {
    y_lo = std::min(y_lo, poly.p[static_cast<std::size_t>(k)].y);
    y_hi = std::max(y_hi, poly.p[static_cast<std::size_t>(k)].y);
  }
  const int v0 = std::max(0, static_cast<int>(std::ceil(y_lo))), v1 = std::min(image.rows - 1, static_cast<int>(std::floor(y_hi)));
  for (int v = v0; v <= v1; ++v) {
    double x_lo = HUGE_VAL, x_hi = -HUGE_VAL;
    for (int k = 0; k < poly.n; ++k) {
      const cv::Point2d& a = poly.p[static_cast<std::size_t>(k)];
      const cv::Point2d& b = poly.p[static_cast<std::size_t>((k + 1) % poly.n)];
      if ((a.y <= v && b.y >= v) || (b.y <= v && a.y >= v)) {
        if (a.y == b.y) {
          x_lo = std::min({x_lo, a.x, b.x});
          x_hi = std::max({x_hi, a.x, b.x});
        } else {
          const double x = a.x + (v - a.y) * (b.x - a.x) / (b.y - a.y);
          x_lo = std::min(x_lo, x);
          x_hi = std::max(x_hi, x);
        }
      }
    }
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::max(x_lo, -1e6)))), u1 = std::min(image.cols - 1, static_cast<int>(std::floor(std::min(x_hi, 1e6))));
    auto* row = image.ptr<cv::Vec3b>(v);
    for (int u = u0; u <= u1; ++u) row[u] = colour;
  }
}

std::optional<int> CanTable::can_at(const cv::Point2d& px) const {
  for (int i = 0; i < params_.cans; ++i) {
    if (!visible_[static_cast<std::size_t>(i)]) continue;
    const Polygon& poly = faces_[static_cast<std::size_t>(i)];
    bool pos = false, neg = false;
    for (int k = 0; k < poly.n; ++k) {
      const cv::Point2d& a = poly.p[static_cast<std::size_t>(k)];
      const cv::Point2d& b = poly.p[static_cast<std::size_t>((k + 1) % poly.n)];
      const double cross = (b.x - a.x) * (px.y - a.y) - (b.y - a.y) * (px.x - a.x);
      pos = pos || cross > 0;
      neg = neg || cross < 0;
    }
    if (!(pos && neg)) return i;
  }
  return std::nullopt;
}

void CanTable::render(cv::Mat& image) {
  const Params& p = params_;
  image.create(p.size, CV_8UC3);
  draw_background(image);

  // The faces of every can: front (salient), left, right, top; back faces culled; far first.
  struct Face {
    std::array<Eigen::Vector3d, 4> corners;
    int can = 0, kind = 0;  // kind 0 front, 1 side, 2 top
    double distance = 0.0;
  };
  std::array<Face, 4 * max_cans> faces{};
  int count = 0;
  const Eigen::Vector3d cam = camera_centre();
  const double W = p.can_width, D = p.can_depth, z0 = p.table_height, z1 = p.table_height + p.can_height;
  for (int i = 0; i < p.cans; ++i) {
    const double y = face_centre(i).y(), yl = y + W / 2, yr = y - W / 2;
    const std::array<std::array<Eigen::Vector3d, 4>, 4> quads{{
        {{{0, yl, z1}, {0, yr, z1}, {0, yr, z0}, {0, yl, z0}}},   // front, normal −x
        {{{D, yl, z1}, {0, yl, z1}, {0, yl, z0}, {D, yl, z0}}},   // left side, normal +y
        {{{0, yr, z1}, {D, yr, z1}, {D, yr, z0}, {0, yr, z0}}},   // right side, normal −y
        {{{D, yl, z1}, {D, yr, z1}, {0, yr, z1}, {0, yl, z1}}},   // top, normal +z
    }};
    const std::array<Eigen::Vector3d, 4> normals{{{-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}};
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d centre = (quads[static_cast<std::size_t>(k)][0] + quads[static_cast<std::size_t>(k)][2]) / 2.0;
      if (normals[static_cast<std::size_t>(k)].dot(cam - centre) <= 0.0) continue;
      Face& f = faces[static_cast<std::size_t>(count++)];
      f.corners = quads[static_cast<std::size_t>(k)];
      f.can = i;
      f.kind = k == 0 ? 0 : (k == 3 ? 2 : 1);
      f.distance = (centre - cam).norm();
    }
  }
  std::sort(faces.begin(), faces.begin() + count, [](const Face& a, const Face& b) { return a.distance > b.distance; });
  for (int i = 0; i < p.cans; ++i) {
    visible_[static_cast<std::size_t>(i)] = false;
    degraded_[static_cast<std::size_t>(i)] = uniform() < p.miss_probability;
  }
  const double band_draw = uniform();
  for (int k = 0; k < count; ++k) {
    const Face& f = faces[static_cast<std::size_t>(k)];
    Polygon poly;
    if (!project_face(f.corners, poly)) continue;
    if (f.kind != 0) {
      fill(image, poly, f.kind == 2 ? shade(p.side_colour, 1.25) : p.side_colour);
      continue;
    }
    const std::size_t i = static_cast<std::size_t>(f.can);
    faces_[i] = poly;
    visible_[i] = true;
    const double brightness = 0.93 + 0.03 * static_cast<double>(f.can % 3);  // similar, not identical cans
    fill(image, poly, degraded_[i] && band_draw >= 0.3 ? cv::Vec3b(30, 32, 118) : shade(p.face_colour, brightness));
    if (degraded_[i] && band_draw < 0.3) {  // a shadow band across the face: the blob splits in two
      const double t0 = 0.4, t1 = 0.62;
      const auto& q = f.corners;
      std::array<Eigen::Vector3d, 4> band{{q[0] + (q[3] - q[0]) * t0, q[1] + (q[2] - q[1]) * t0, q[1] + (q[2] - q[1]) * t1,
                                           q[0] + (q[3] - q[0]) * t1}};
      Polygon b;
      if (project_face(band, b)) fill(image, b, cv::Vec3b(30, 32, 118));
    }
  }

  // A small salient reflection, usually near the cans.
  if (uniform() < p.false_blob_probability) {
    Polygon near_cans;
    const bool near = uniform() < 0.7 && project_face({{face_centre(0), face_centre(0), face_centre(p.cans - 1), face_centre(p.cans - 1)}}, near_cans);
    const double cxp = near ? (near_cans.p[0].x + near_cans.p[2].x) / 2 + (uniform() - 0.5) * 160 : uniform() * p.size.width;
    const double cyp = near ? near_cans.p[0].y + (uniform() - 0.5) * 80 : uniform() * p.size.height;
    const double rx = 2.5 + 7.0 * uniform(), ry = 2.5 + 7.0 * uniform();
    const int v0 = std::max(0, static_cast<int>(cyp - ry - 1)), v1 = std::min(p.size.height - 1, static_cast<int>(cyp + ry + 1));
    const int u0 = std::max(0, static_cast<int>(cxp - rx - 1)), u1 = std::min(p.size.width - 1, static_cast<int>(cxp + rx + 1));
    for (int v = v0; v <= v1; ++v) {
      auto* row = image.ptr<cv::Vec3b>(v);
      for (int u = u0; u <= u1; ++u) {
        const double a = (u - cxp) / rx, b = (v - cyp) / ry;
        if (a * a + b * b <= 1.0) row[u] = p.face_colour;
      }
    }
  }

  // Sensor noise: the tile from a random offset, added with saturation.
  const int ox = static_cast<int>(uniform() * 3 * 512), oy = static_cast<int>(uniform() * 512);
  const int bytes = 3 * p.size.width;
  for (int v = 0; v < p.size.height; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    const std::int8_t* n = noise_.ptr<std::int8_t>((v + oy) & 511) + ox;
    for (int x = 0; x < bytes; ++x) row[x] = static_cast<std::uint8_t>(std::clamp(row[x] + n[x], 0, 255));
  }
}

}  // namespace sensorimotor::testbed
