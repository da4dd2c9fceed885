#include <sensorimotor/testbed/omni_arena.hpp>

#include <sensorimotor/core/validate.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace sensorimotor::testbed {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Grey texture of `size` texels: unit-variance Gaussian-filtered noise at σ = 2, 6, 20 texels,
// summed, mapped to mean 128 and deviation 45 grey levels.
cv::Mat texture(cv::Size size, std::uint64_t seed) {
  cv::Mat sum(size, CV_32F, cv::Scalar(0));
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ULL + 1);
  for (double sigma : {2.0, 6.0, 20.0}) {
    cv::Mat noise(size, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
    cv::Scalar mean, dev;
    cv::meanStdDev(noise, mean, dev);
    sum += (noise - mean[0]) / std::max(dev[0], 1e-12);
  }
  cv::Scalar mean, dev;
  cv::meanStdDev(sum, mean, dev);
  cv::Mat out;
  sum.convertTo(out, CV_32F, 45.0 / std::max(dev[0], 1e-12), 128.0 - 45.0 * mean[0] / std::max(dev[0], 1e-12));
  cv::min(cv::max(out, 8.0), 247.0, out);
  return out;
}

// Bilinear lookup of a CV_32F texture at texel coordinates (a, b), clamped to its border.
float bilinear(const cv::Mat& t, double a, double b) {
  a = std::clamp(a, 0.0, static_cast<double>(t.cols - 1) - 1e-9);
  b = std::clamp(b, 0.0, static_cast<double>(t.rows - 1) - 1e-9);
  const int i = static_cast<int>(a), j = static_cast<int>(b);
  const float fa = static_cast<float>(a - i), fb = static_cast<float>(b - j);
  const float* r0 = t.ptr<float>(j);
  const float* r1 = t.ptr<float>(j + 1);
  const float top = r0[i] + fa * (r0[i + 1] - r0[i]);
  const float bottom = r1[i] + fa * (r1[i + 1] - r1[i]);
  return top + fb * (bottom - top);
}

constexpr float kRim = 0.0f;   // outside the ring: the mirror's rim
constexpr float kSelf = 40.0f;  // inside it: the camera's own reflection

}  // namespace

GroundPose advance(const GroundPose& pose, const GroundVelocity& velocity, double t) {
  GroundPose out = pose;
  out.theta = pose.theta + velocity.omega * t;
  if (std::abs(velocity.omega * t) < 1e-9) {
    const double theta = pose.theta + 0.5 * velocity.omega * t;
    out.x -= velocity.v * t * std::sin(theta);
    out.y += velocity.v * t * std::cos(theta);
  } else {
    const double r = velocity.v / velocity.omega;
    out.x += r * (std::cos(out.theta) - std::cos(pose.theta));
    out.y += r * (std::sin(out.theta) - std::sin(pose.theta));
  }
  return out;
}

void OmniArena::Params::validate() const {
  constexpr const char* fn = "OmniArena::Params::validate";
  camera.validate();
  if (image_size.width < 16 || image_size.height < 16 || image_size.width > 4096 || image_size.height > 4096) {
    check::fail(fn, "image_size", "must be between 16x16 and 4096x4096", check::to_text(image_size));
  }
  check::in_range(width, 1.0, 100.0, fn, "width");
  check::in_range(depth, 1.0, 100.0, fn, "depth");
  check::in_range(height, 0.5, 20.0, fn, "height");
  check::positive(camera_height, fn, "camera_height");
  if (!(camera_height < height)) check::fail(fn, "camera_height", "must be below the ceiling", check::to_text(camera_height));
  check::in_range(texel, 0.001, 0.1, fn, "texel");
  if (width / texel > 8192 || depth / texel > 8192 || height / texel > 8192) {
    check::fail(fn, "texel", "must give textures of at most 8192 texels a side", check::to_text(texel));
  }
  check::in_range(supersample, 1, 8, fn, "supersample");
  check::in_range(blur_samples, 1, 16, fn, "blur_samples");
  if (blur_samples > supersample * supersample) {
    check::fail(fn, "blur_samples", "must be <= supersample^2 (" + std::to_string(supersample * supersample) + ")",
                std::to_string(blur_samples));
  }
  check::non_negative(exposure, fn, "exposure");
  check::non_negative(noise_sigma, fn, "noise_sigma");
  check::in_range(error_l, -0.1, 0.1, fn, "error_l");
  check::in_range(error_focal, -0.1, 0.1, fn, "error_focal");
  check::in_range(error_centre_px, -10.0, 10.0, fn, "error_centre_px");
}

namespace {

egomotion::UnifiedCamera::Params rendering_camera(const OmniArena::Params& p) {
  egomotion::UnifiedCamera::Params c = p.camera;
  c.l = std::clamp(c.l + p.error_l, 0.0, 1.0);
  c.fx *= 1.0 + p.error_focal;
  c.fy *= 1.0 + p.error_focal;
  c.cx += p.error_centre_px;
  c.cy -= p.error_centre_px;
  return c;
}

}  // namespace

OmniArena::Params OmniArena::small() {
  Params p;
  p.image_size = {166, 166};
  const double k = 166.0 / 320.0;
  p.camera.fx *= k;
  p.camera.fy *= k;
  p.camera.cx = 82.5;
  p.camera.cy = 82.5;
  p.camera.ring_inner *= k;
  p.camera.ring_outer *= k;
  return p;
}

OmniArena::OmniArena(const Params& params)
    : p_(params), camera_((params.validate(), params.camera)), true_camera_(rendering_camera(params)) {
  const auto texels = [&](double metres) { return static_cast<int>(std::ceil(metres / p_.texel)) + 1; };
  floor_ = texture({texels(p_.width), texels(p_.depth)}, p_.seed * 8 + 0);
  ceiling_ = texture({texels(p_.width), texels(p_.depth)}, p_.seed * 8 + 1);
  walls_[0] = texture({texels(p_.depth), texels(p_.height)}, p_.seed * 8 + 2);
  walls_[1] = texture({texels(p_.depth), texels(p_.height)}, p_.seed * 8 + 3);
  walls_[2] = texture({texels(p_.width), texels(p_.height)}, p_.seed * 8 + 4);
  walls_[3] = texture({texels(p_.width), texels(p_.height)}, p_.seed * 8 + 5);

  const int S = p_.supersample;
  for (int v = 0; v < p_.image_size.height; ++v) {
    for (int u = 0; u < p_.image_size.width; ++u) {
      unsigned char covered = 0;
      std::size_t first = rays_.size();
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const double su = u + (i + 0.5) / S - 0.5, sv = v + (j + 0.5) / S - 0.5;
          if (!camera_.in_ring(su, sv)) continue;
          const Eigen::Vector3d d = true_camera_.back_project({su, sv});
          rays_.push_back(static_cast<float>(d.x()));
          rays_.push_back(static_cast<float>(d.y()));
          rays_.push_back(static_cast<float>(d.z()));
          ++covered;
        }
      }
      if (covered > 0) {
        pixels_.push_back(v * p_.image_size.width + u);
        covered_.push_back(covered);
      }
      (void)first;
    }
  }
  background_.create(p_.image_size, CV_32F);
  for (int v = 0; v < background_.rows; ++v) {
    float* row = background_.ptr<float>(v);
    for (int u = 0; u < background_.cols; ++u) {
      row[u] = std::hypot(u - p_.camera.cx, v - p_.camera.cy) > p_.camera.ring_outer ? kRim : kSelf;
    }
  }
}

namespace {

// The nearest surface along a world ray from o: distance t, texture index and coordinates (m).
struct Hit {
  double t;
  int surface;  // 0 floor, 1 ceiling, 2..5 walls x = 0, x = W, y = 0, y = D
  double a, b;
};

Hit cast(double ox, double oy, double oz, double dx, double dy, double dz, double W, double D, double H) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  double t = inf;
  int surface = -1;
  if (dz < 0.0) {
    t = -oz / dz;
    surface = 0;
  } else if (dz > 0.0) {
    t = (H - oz) / dz;
    surface = 1;
  }
  if (dx > 0.0 && (W - ox) / dx < t) {
    t = (W - ox) / dx;
    surface = 3;
  } else if (dx < 0.0 && -ox / dx < t) {
    t = -ox / dx;
    surface = 2;
  }
  if (dy > 0.0 && (D - oy) / dy < t) {
    t = (D - oy) / dy;
    surface = 5;
  } else if (dy < 0.0 && -oy / dy < t) {
    t = -oy / dy;
    surface = 4;
  }
  const double x = ox + t * dx, y = oy + t * dy, z = oz + t * dz;
  switch (surface) {
    case 0:
    case 1: return {t, surface, x, y};
    case 2:
    case 3: return {t, surface, y, z};
    default: return {t, surface, x, z};
  }
}

}  // namespace

double OmniArena::depth_along(const GroundPose& pose, const Eigen::Vector3d& ray) const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Eigen::Vector3d d = ray.normalized();
  return cast(pose.x, pose.y, p_.camera_height, c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z(), p_.width, p_.depth,
              p_.height)
      .t;
}

bool OmniArena::inside(const GroundPose& pose, double margin) const {
  return pose.x >= margin && pose.x <= p_.width - margin && pose.y >= margin && pose.y <= p_.depth - margin;
}

void OmniArena::render(const GroundPose& pose, const GroundVelocity& velocity, std::uint64_t frame_seed,
                       cv::Mat& out) const {
  cv::Mat sum = background_.clone();
  const int S2 = p_.supersample * p_.supersample;
  const int B = p_.blur_samples;
  // The exposure's instants; the rays of a pixel take them in turn (stratified in time).
  double c[16], s[16], x[16], y[16];
  for (int k = 0; k < B; ++k) {
    const GroundPose at = advance(pose, velocity, p_.exposure * (k + 0.5) / B);
    c[k] = std::cos(at.theta);
    s[k] = std::sin(at.theta);
    x[k] = at.x;
    y[k] = at.y;
  }
  const double W = p_.width, D = p_.depth, H = p_.height, h = p_.camera_height, inv_texel = 1.0 / p_.texel;
  float* data = sum.ptr<float>(0);
  const float* ray = rays_.data();
  for (std::size_t g = 0; g < pixels_.size(); ++g) {
    float total = 0.0f;
    for (int r = 0; r < covered_[g]; ++r, ray += 3) {
      const int k = r % B;
      const double dx = c[k] * ray[0] - s[k] * ray[1], dy = s[k] * ray[0] + c[k] * ray[1], dz = ray[2];
      const Hit hit = cast(x[k], y[k], h, dx, dy, dz, W, D, H);
      const cv::Mat& t = hit.surface == 0 ? floor_ : hit.surface == 1 ? ceiling_ : walls_[hit.surface - 2];
      total += bilinear(t, hit.a * inv_texel, hit.b * inv_texel);
    }
    const int index = pixels_[g];
    data[index] = (total + data[index] * static_cast<float>(S2 - covered_[g])) / static_cast<float>(S2);
  }
  if (p_.noise_sigma > 0.0) {
    cv::Mat noise(p_.image_size, CV_32F);
    cv::RNG rng(frame_seed * 0xD1B54A32D192ED03ULL + 7);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, p_.noise_sigma);
    sum += noise;
  }
  sum.convertTo(out, CV_8U);
}

std::vector<OmniMovement> omni_movements(const OmniArena& arena, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 engine(seed * 0x2545F4914F6CDD1DULL + 3);
  const auto uniform = [&engine](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine() >> 11) * 0x1.0p-53);
  };
  const double margin = 1.2;
  const auto& p = arena.params();
  std::vector<OmniMovement> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    OmniMovement m;
    m.kind = static_cast<OmniMovement::Kind>(i % 3);
    m.start.x = uniform(margin, p.width - margin);
    m.start.y = uniform(margin, p.depth - margin);
    m.start.theta = uniform(-kPi, kPi);
    const double v = uniform(0.05, 0.15) * (engine() & 1 ? 1.0 : -1.0);
    const double w = uniform(2.0, 6.0) * kPi / 180.0 * (engine() & 1 ? 1.0 : -1.0);
    m.velocity.v = m.kind == OmniMovement::Kind::rotation ? 0.0 : v;
    m.velocity.omega = m.kind == OmniMovement::Kind::translation ? 0.0 : w;
    m.dt = 1.0;
    out.push_back(m);
  }
  return out;
}

}  // namespace sensorimotor::testbed
