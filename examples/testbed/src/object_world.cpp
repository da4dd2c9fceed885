#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/segmentation/smoothing.hpp>
#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/object_world.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace sensorimotor::testbed {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBaseline = 0.09;  // stereo baseline, m (ARMAR-III's eyes)
// The sleeved arm's capsules (rendered, and drawn by arm_exclusion), m.
constexpr double kForearmRadius = 0.04;   // elbow–wrist
constexpr double kUpperArmRadius = 0.045;  // shoulder–elbow

enum Owner : std::uint8_t { kNone = 0, kObject = 1, kHand = 2, kArm = 3 };

enum Material {
  kSkin,
  kSleeve,
  kCupBody,
  kCupHandle,
  kBoxBody,
  kBallBody,
  kBottleBody,
  kBottleCap,
  kCanBody,
  kToyBody,
};

// A primitive in the camera frame; `local` maps camera coordinates to the frame its texture
// is painted in (the object's, the hand's or the base frame).
struct Primitive {
  enum Kind { sphere, capsule, cylinder, box } kind = sphere;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();  // centre / segment ends
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // box axes (columns)
  Eigen::Vector3d half = Eigen::Vector3d::Zero();   // box half extents
  double r = 0.0;
  Owner owner = kNone;
  Material material = kSkin;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  cv::Rect bbox;
};

// Nearest intersection t > 0 of the unit ray t·d (origin at the camera) and its outward unit normal.
bool hit_sphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& d, double& t, Eigen::Vector3d& n) {
  const double b = d.dot(c);
  const double disc = b * b - (c.squaredNorm() - r * r);
  if (disc < 0.0) return false;
  t = b - std::sqrt(disc);
  if (t <= 0.0) return false;
  n = (t * d - c) / r;
  return true;
}

bool hit_capsule(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, double r, const Eigen::Vector3d& d, double& t,
                 Eigen::Vector3d& n) {
  const Eigen::Vector3d ba = pb - pa, oa = -pa;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double a = baba - bard * bard;
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - r * r * baba;
  double h = b * b - a * c;
  if (h >= 0.0 && a > 1e-12) {
    t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0.0 && y < baba && t > 0.0) {
      n = (t * d - pa - ba * (y / baba)) / r;
      return true;
    }
    // The end caps: spheres at pa or pb.
    return hit_sphere(y <= 0.0 ? pa : pb, r, d, t, n);
  }
  double t1 = 0, t2 = 0;
  Eigen::Vector3d n1 = Eigen::Vector3d::UnitZ(), n2 = Eigen::Vector3d::UnitZ();
  const bool h1 = hit_sphere(pa, r, d, t1, n1), h2 = hit_sphere(pb, r, d, t2, n2);
  if (!h1 && !h2) return false;
  if (h1 && (!h2 || t1 < t2)) {
    t = t1, n = n1;
  } else {
    t = t2, n = n2;
  }
  return true;
}

bool hit_cylinder(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, double r, const Eigen::Vector3d& d, double& t,
                  Eigen::Vector3d& n) {
  const Eigen::Vector3d ca = pb - pa, oc = -pa;
  const double caca = ca.dot(ca), card = ca.dot(d), caoc = ca.dot(oc);
  const double a = caca - card * card;
  const double b = caca * oc.dot(d) - caoc * card;
  const double c = caca * oc.dot(oc) - caoc * caoc - r * r * caca;
  double h = b * b - a * c;
  if (h < 0.0) return false;
  h = std::sqrt(h);
  if (a > 1e-12) {
    t = (-b - h) / a;
    const double y = caoc + t * card;
    if (y > 0.0 && y < caca && t > 0.0) {
      n = (t * d - pa - ca * (y / caca)) / r;
      return true;
    }
    if (std::abs(card) < 1e-12) return false;
    t = ((y < 0.0 ? 0.0 : caca) - caoc) / card;
    if (std::abs(b + a * t) < h && t > 0.0) {
      n = ca * ((y < 0.0 ? -1.0 : 1.0) / std::sqrt(caca));
      return true;
    }
    return false;
  }
  return false;
}

bool hit_box(const Primitive& p, const Eigen::Vector3d& d, double& t, Eigen::Vector3d& n) {
  const Eigen::Vector3d o = p.R.transpose() * (-p.p0);
  const Eigen::Vector3d dl = p.R.transpose() * d;
  double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
  int axis = 0;
  double sign = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dl[i]) < 1e-12) {
      if (std::abs(o[i]) > p.half[i]) return false;
      continue;
    }
    double t1 = (-p.half[i] - o[i]) / dl[i], t2 = (p.half[i] - o[i]) / dl[i];
    double s = -1.0;
    if (t1 > t2) {
      std::swap(t1, t2);
      s = 1.0;
    }
    if (t1 > t_near) {
      t_near = t1;
      axis = i;
      sign = s;
    }
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near <= 0.0) return false;
  t = t_near;
  n = p.R.col(axis) * sign;
  return true;
}

bool intersect(const Primitive& p, const Eigen::Vector3d& d, double& t, Eigen::Vector3d& n) {
  switch (p.kind) {
    case Primitive::sphere:
      return hit_sphere(p.p0, p.r, d, t, n);
    case Primitive::capsule:
      return hit_capsule(p.p0, p.p1, p.r, d, t, n);
    case Primitive::cylinder:
      return hit_cylinder(p.p0, p.p1, p.r, d, t, n);
    case Primitive::box:
      return hit_box(p, d, t, n);
  }
  return false;
}

double frac(double v) { return v - std::floor(v); }

// A deterministic value in [0, 1) for an integer lattice cell.
double cell_noise(int x, int y, int z, std::uint32_t seed) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093U ^ static_cast<std::uint32_t>(y) * 19349663U ^
                    static_cast<std::uint32_t>(z) * 83492791U ^ seed;
  h ^= h >> 13;
  h *= 0x5bd1e995U;
  h ^= h >> 15;
  return (h & 0xFFFFFF) / 16777216.0;
}

// Albedo (BGR, grey levels) of a material at point q of its texture frame (m).
Eigen::Vector3d albedo(Material m, const Eigen::Vector3d& q) {
  switch (m) {
    case kSkin: {
      const double v = 6.0 * std::sin(q.x() * 180.0) * std::sin(q.y() * 150.0);
      return {120.0 + v, 152.0 + v, 212.0 + v};
    }
    case kSleeve: {
      const double v = 40.0 * cell_noise(static_cast<int>(std::floor(q.x() / 0.012)), static_cast<int>(std::floor(q.y() / 0.012)),
                                         static_cast<int>(std::floor(q.z() / 0.012)), 7U);
      const bool stripe = frac((q.x() + q.y() + q.z()) / 0.03) < 0.3;
      return stripe ? Eigen::Vector3d(140.0 + v, 110.0 + v, 70.0 + v) : Eigen::Vector3d(95.0 + v, 70.0 + v, 55.0 + v);
    }
    case kCupBody: {
      const double theta = std::atan2(q.y(), q.x());
      const double step = kPi / 6.0;
      const double du = 0.033 * (theta - step * std::round(theta / step));
      const double dv = q.z() - 0.016 * std::round(q.z() / 0.016);
      if (du * du + dv * dv < 0.0055 * 0.0055) return {230.0, 232.0, 235.0};
      return {45.0, 45.0, 195.0};
    }
    case kCupHandle:
      return {205.0, 95.0, 40.0};
    case kBoxBody: {
      const Eigen::Vector3d half(0.045, 0.033, 0.03);
      const Eigen::Vector3d s = q.cwiseQuotient(half);
      int axis = 0;
      s.cwiseAbs().maxCoeff(&axis);
      static const double colours[6][3] = {{40, 205, 230}, {210, 195, 40}, {30, 130, 240}, {60, 175, 60}, {180, 60, 185}, {150, 180, 200}};
      const double* c = colours[2 * axis + (s[axis] < 0.0 ? 1 : 0)];
      const double along = q[(axis + 1) % 3] + 0.5 * q[(axis + 2) % 3];
      const double k = frac(along / 0.014) < 0.28 ? 0.55 : 1.0;
      return {k * c[0], k * c[1], k * c[2]};
    }
    case kBallBody: {
      if (std::abs(q.z()) > 0.034) return {40.0, 210.0, 235.0};
      const int segment = static_cast<int>(std::floor((std::atan2(q.y(), q.x()) + kPi) / (kPi / 3.0))) % 6;
      static const double colours[3][3] = {{200, 85, 30}, {235, 235, 235}, {40, 40, 205}};
      const double* c = colours[segment % 3];
      return {c[0], c[1], c[2]};
    }
    case kBottleBody: {
      if (std::abs(q.y()) < 0.022 && q.y() < 0.05) {
        const bool text = std::abs(q.y()) < 0.014 && frac(q.y() / 0.007) < 0.35 && frac(std::atan2(q.z(), q.x()) * 3.0) < 0.7;
        return text ? Eigen::Vector3d(150.0, 60.0, 30.0) : Eigen::Vector3d(228.0, 230.0, 232.0);
      }
      return {70.0, 150.0, 40.0};
    }
    case kBottleCap:
      return {35.0, 35.0, 190.0};
    case kCanBody: {
      if (std::abs(q.y()) < 0.013) return {40.0, 40.0, 200.0};
      if (q.y() > 0.022 && q.y() < 0.04 && frac(q.y() / 0.006) < 0.4 && frac(std::atan2(q.z(), q.x()) * 2.5) < 0.75) {
        return {45.0, 45.0, 50.0};
      }
      const double v = 18.0 * std::sin(std::atan2(q.z(), q.x()) * 40.0);
      return {150.0 + v, 152.0 + v, 150.0 + v};
    }
    case kToyBody: {
      const double s = 0.018;
      const Eigen::Vector3d g = q / s;
      const Eigen::Vector3d nearest(std::round(g.x()), std::round(g.y()), std::round(g.z()));
      if ((g - nearest).norm() * s < 0.0065) return {30.0, 140.0, 240.0};
      return {150.0, 50.0, 125.0};
    }
  }
  return {128.0, 128.0, 128.0};
}

}  // namespace

const char* object_name(HeldObject object) {
  switch (object) {
    case HeldObject::cup:
      return "cup";
    case HeldObject::box:
      return "box";
    case HeldObject::ball:
      return "ball";
    case HeldObject::bottle:
      return "bottle";
    case HeldObject::can:
      return "can";
    case HeldObject::toy:
      return "toy";
  }
  return "?";
}

void ObjectWorld::Params::validate() const {
  constexpr const char* fn = "ObjectWorld::Params::validate";
  const int o = static_cast<int>(object);
  if (o < 0 || o >= kHeldObjectCount) check::fail(fn, "object", "must be a HeldObject", std::to_string(o));
  if (size.width < 32 || size.height < 32 || size.width > 4096 || size.height > 4096) {
    check::fail(fn, "size", "must have sides in [32, 4096]", check::to_text(size));
  }
  check::in_range(noise_sigma, 0.0, 100.0, fn, "noise_sigma");
  check::in_range(drift_amplitude, 0.0, 0.49, fn, "drift_amplitude");
  check::positive(drift_period, fn, "drift_period");
  check::in_range(disparity_noise, 0.0, 100.0, fn, "disparity_noise");
  check::positive(max_joint_speed, fn, "max_joint_speed");
}

class ObjectWorld::Camera final : public robot::Camera {
 public:
  explicit Camera(ObjectWorld& world) : world_(&world) {}
  bool grab_into(robot::Frame& frame) override {
    world_->sync();
    const double t = world_->clock_->now();
    world_->render(world_->joints_->positions(), t, world_->frames_++, world_->robot_visible_, world_->view_);
    world_->view_.image.copyTo(frame.image);
    frame.stamp = t;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return world_->params_.size; }

 private:
  ObjectWorld* world_;
};

class ObjectWorld::Joints final : public robot::JointGroup {
 public:
  explicit Joints(ObjectWorld& world) : world_(&world) {}
  [[nodiscard]] Eigen::Index size() const override { return 7; }
  void read_positions(Eigen::VectorXd& q) const override {
    world_->sync();
    world_->joints_->read_positions(q);
  }
  void read_velocities(Eigen::VectorXd& dq) const override {
    world_->sync();
    world_->joints_->read_velocities(dq);
  }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return world_->arm7_.lower_limits(); }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return world_->arm7_.upper_limits(); }
  void command_positions(const Eigen::VectorXd& q) override {
    world_->sync();
    world_->joints_->command_positions(q);
  }
  void command_velocities(const Eigen::VectorXd& dq) override {
    world_->sync();
    check::vector_size(dq, 7, "ObjectWorld::arm().command_velocities", "dq");
    check::finite(dq, "ObjectWorld::arm().command_velocities", "dq");
    const double v = world_->params_.max_joint_speed;
    world_->joints_->command_velocities(dq.cwiseMax(-v).cwiseMin(v));
  }

 private:
  ObjectWorld* world_;
};

ObjectWorld::ObjectWorld(robot::Clock& clock, const Params& params)
    : clock_(&clock), params_((params.validate(), params)) {
  camera_model_ = arm7_.camera();
  const double f = 500.0 * params_.size.width / 640.0;
  camera_model_.K << f, 0.0, 0.5 * (params_.size.width - 1), 0.0, f, 0.5 * (params_.size.height - 1), 0.0, 0.0, 1.0;
  camera_model_.size = params_.size;
  joints_ = std::make_unique<SimulatedJoints>(arm7_.home(), arm7_.lower_limits(), arm7_.upper_limits());
  camera_ = std::make_unique<Camera>(*this);
  arm_group_ = std::make_unique<Joints>(*this);
  synced_ = clock.now();

  // The static background: a lab wall with coloured patches, on a slanted plane.
  const cv::Size size = params_.size;
  const double s = size.width / 320.0;
  cv::Mat wall = textured_background(size, params_.seed * 7919 + 3, 6.0);
  cv::Mat patches(size, CV_8UC3, cv::Scalar::all(0)), patch_mask(size, CV_8UC1, cv::Scalar(0));
  cv::RNG rng(params_.seed * 104729 + 11);
  const cv::Scalar colours[] = {{70, 70, 150}, {80, 140, 80}, {150, 150, 150}, {150, 180, 200}, {140, 100, 60}, {60, 120, 170}};
  for (int k = 0; k < 9; ++k) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Size axes(static_cast<int>(rng.uniform(12.0, 40.0) * s), static_cast<int>(rng.uniform(8.0, 28.0) * s));
    const cv::Scalar colour = colours[k % 6];
    if (k % 2 == 0) {
      cv::ellipse(patches, c, axes, rng.uniform(0.0, 180.0), 0, 360, colour, cv::FILLED);
      cv::ellipse(patch_mask, c, axes, 0, 0, 360, cv::Scalar(255), cv::FILLED);
    } else {
      const cv::Rect box(c.x - axes.width, c.y - axes.height, 2 * axes.width, 2 * axes.height);
      cv::rectangle(patches, box, colour, cv::FILLED);
      cv::rectangle(patch_mask, box, cv::Scalar(255), cv::FILLED);
    }
  }
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 24);
  patches += noise;
  cv::GaussianBlur(patches, patches, cv::Size(0, 0), 1.0 * s);
  cv::GaussianBlur(patch_mask, patch_mask, cv::Size(0, 0), 1.0 * s);
  wall.convertTo(background_, CV_32FC3);
  for (int y = 0; y < size.height; ++y) {
    cv::Vec3f* b = background_.ptr<cv::Vec3f>(y);
    const cv::Vec3b* p = patches.ptr<cv::Vec3b>(y);
    const std::uint8_t* m = patch_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const float a = m[x] / 255.0f;
      for (int c = 0; c < 3; ++c) b[x][c] = (1.0f - a) * b[x][c] + a * p[x][c];
    }
  }
  background_depth_.create(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y) {
    float* d = background_depth_.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      d[x] = static_cast<float>(0.9 + 0.5 * y / size.height + 0.15 * x / size.width);
    }
  }
  // Textureless patches where stereo matching finds nothing.
  static_holes_ = cv::Mat::zeros(size, CV_8UC1);
  for (int k = 0; k < 5; ++k) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    cv::circle(static_holes_, c, static_cast<int>(rng.uniform(4.0, 14.0) * s), cv::Scalar(255), cv::FILLED);
  }
}

ObjectWorld::~ObjectWorld() = default;

robot::Camera& ObjectWorld::camera() { return *camera_; }
robot::JointGroup& ObjectWorld::arm() { return *arm_group_; }

void ObjectWorld::sync() {
  const double now = clock_->now();
  if (now > synced_) {
    joints_->advance(now - synced_);
    synced_ = now;
  }
}

void ObjectWorld::render(const Eigen::VectorXd& q, double t, std::uint64_t frame_key, bool robot_visible, ObjectView& out) const {
  constexpr const char* fn = "ObjectWorld::render";
  check::vector_size(q, 7, fn, "q");
  check::finite(q, fn, "q");
  check::finite(t, fn, "t");
  const cv::Size size = params_.size;
  const double f = camera_model_.K(0, 0), cx = camera_model_.K(0, 2), cy = camera_model_.K(1, 2);
  const double gain = 1.0 + params_.drift_amplitude * std::sin(2.0 * kPi * t / params_.drift_period + 0.7 * static_cast<double>(params_.seed));

  cv::Mat image = background_ * gain;
  cv::Mat depth = background_depth_.clone();
  cv::Mat labels = cv::Mat::zeros(size, CV_8UC1);

  if (robot_visible) {
    const Eigen::Isometry3d& cam_T_base = camera_model_.cam_T_base;
    const Eigen::Isometry3d cam_T_hand = cam_T_base * arm7_.hand_pose(q);
    const Eigen::Isometry3d cam_T_obj = cam_T_hand * arm7_.hand_T_ball();
    const std::array<Eigen::Vector3d, 4> skeleton = arm7_.skeleton(q);
    std::vector<Primitive> prims;
    const auto add = [&](Primitive p, const Eigen::Isometry3d& cam_T_frame) {
      p.local = cam_T_frame.inverse();
      prims.push_back(p);
    };
    const auto capsule = [&](const Eigen::Isometry3d& T, Eigen::Vector3d a, Eigen::Vector3d b, double r, Owner o, Material m) {
      Primitive p;
      p.kind = Primitive::capsule;
      p.p0 = T * a;
      p.p1 = T * b;
      p.r = r;
      p.owner = o;
      p.material = m;
      add(p, T);
    };
    const auto cylinder = [&](const Eigen::Isometry3d& T, Eigen::Vector3d a, Eigen::Vector3d b, double r, Material m) {
      Primitive p;
      p.kind = Primitive::cylinder;
      p.p0 = T * a;
      p.p1 = T * b;
      p.r = r;
      p.owner = kObject;
      p.material = m;
      add(p, T);
    };
    const auto sphere = [&](const Eigen::Isometry3d& T, Eigen::Vector3d c, double r, Material m) {
      Primitive p;
      p.kind = Primitive::sphere;
      p.p0 = T * c;
      p.r = r;
      p.owner = kObject;
      p.material = m;
      add(p, T);
    };
    // The object, in its own frame (centre at the tool point, the hand's axes).
    const Eigen::Isometry3d& O = cam_T_obj;
    switch (params_.object) {
      case HeldObject::cup:
        cylinder(O, {0, 0, -0.04}, {0, 0, 0.04}, 0.033, kCupBody);
        capsule(O, {0, -0.030, 0.026}, {0, -0.056, 0.020}, 0.006, kObject, kCupHandle);
        capsule(O, {0, -0.056, 0.020}, {0, -0.056, -0.020}, 0.006, kObject, kCupHandle);
        capsule(O, {0, -0.056, -0.020}, {0, -0.030, -0.026}, 0.006, kObject, kCupHandle);
        break;
      case HeldObject::box: {
        Primitive p;
        p.kind = Primitive::box;
        p.p0 = O.translation();
        p.R = O.linear();
        p.half = Eigen::Vector3d(0.045, 0.033, 0.03);
        p.owner = kObject;
        p.material = kBoxBody;
        add(p, O);
        break;
      }
      case HeldObject::ball:
        sphere(O, {0, 0, 0}, 0.04, kBallBody);
        break;
      case HeldObject::bottle:
        cylinder(O, {0, -0.048, 0}, {0, 0.048, 0}, 0.024, kBottleBody);
        cylinder(O, {0, 0.046, 0}, {0, 0.074, 0}, 0.011, kBottleBody);
        cylinder(O, {0, 0.073, 0}, {0, 0.084, 0}, 0.0125, kBottleCap);
        break;
      case HeldObject::can:
        cylinder(O, {0, -0.05, 0}, {0, 0.05, 0}, 0.031, kCanBody);
        break;
      case HeldObject::toy:
        sphere(O, {0, -0.008, 0}, 0.034, kToyBody);
        sphere(O, {0, 0.042, 0.004}, 0.022, kToyBody);
        break;
    }
    // The hand, in the object's frame: palm behind the object (toward the wrist), four
    // fingers over its +x side, a thumb on its −x side.
    for (const double y : {-0.018, 0.018}) capsule(O, {-0.115, y, 0.058}, {-0.03, y, 0.058}, 0.02, kHand, kSkin);
    for (const double y : {-0.027, -0.009, 0.009, 0.027}) {
      capsule(O, {-0.02, y, 0.062}, {0.045, y, 0.036}, 0.0085, kHand, kSkin);
      capsule(O, {0.045, y, 0.036}, {0.056, y, -0.012}, 0.008, kHand, kSkin);
    }
    capsule(O, {-0.07, 0.036, 0.05}, {-0.048, 0.05, 0.012}, 0.011, kHand, kSkin);
    // The sleeved arm, in the base frame (texture fixed to the base: an unmodelled outlier).
    const Eigen::Isometry3d B = cam_T_base;
    capsule(B, skeleton[1], skeleton[2], kForearmRadius, kArm, kSleeve);
    capsule(B, skeleton[0], skeleton[1], kUpperArmRadius, kArm, kSleeve);

    // Screen bounding boxes from bounding spheres.
    cv::Rect roi;
    for (Primitive& p : prims) {
      Eigen::Vector3d c = p.p0;
      double radius = p.r;
      if (p.kind == Primitive::capsule || p.kind == Primitive::cylinder) {
        c = 0.5 * (p.p0 + p.p1);
        radius = 0.5 * (p.p1 - p.p0).norm() + p.r;
      } else if (p.kind == Primitive::box) {
        radius = p.half.norm();
      }
      if (c.z() - radius < 0.02) {  // reaches the camera plane: the whole image
        p.bbox = cv::Rect(0, 0, size.width, size.height);
      } else {
        const double rp = f * radius / (c.z() - radius) + 2.0;
        const double u = f * c.x() / c.z() + cx, v = f * c.y() / c.z() + cy;
        p.bbox = cv::Rect(cv::Point(static_cast<int>(std::floor(u - rp)), static_cast<int>(std::floor(v - rp))),
                          cv::Point(static_cast<int>(std::ceil(u + rp)) + 1, static_cast<int>(std::ceil(v + rp)) + 1)) &
                 cv::Rect(0, 0, size.width, size.height);
      }
      roi |= p.bbox;
    }
    const Eigen::Vector3d light = (cam_T_base.linear() * Eigen::Vector3d(-0.3, 0.4, 0.85)).normalized();
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      cv::Vec3f* img = image.ptr<cv::Vec3f>(y);
      float* dep = depth.ptr<float>(y);
      std::uint8_t* lab = labels.ptr<std::uint8_t>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        const Eigen::Vector3d d = Eigen::Vector3d((x - cx) / f, (y - cy) / f, 1.0).normalized();
        double best = std::numeric_limits<double>::infinity();
        const Primitive* hit = nullptr;
        Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
        for (const Primitive& p : prims) {
          if (!p.bbox.contains(cv::Point(x, y))) continue;
          double t_hit;
          Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
          if (intersect(p, d, t_hit, n) && t_hit < best) {
            best = t_hit;
            hit = &p;
            normal = n;
          }
        }
        if (hit == nullptr) continue;
        const double z = best * d.z();
        if (z >= dep[x]) continue;
        if (normal.dot(d) > 0.0) normal = -normal;
        const Eigen::Vector3d point = best * d;
        const Eigen::Vector3d a = albedo(hit->material, hit->local * point);
        const double shade = gain * (0.45 + 0.6 * std::max(0.0, normal.dot(light)));
        img[x] = cv::Vec3f(static_cast<float>(a[0] * shade), static_cast<float>(a[1] * shade), static_cast<float>(a[2] * shade));
        dep[x] = static_cast<float>(z);
        lab[x] = hit->owner;
      }
    }
  }

  // Optics blur, then the frame's own noise.
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.6);
  cv::RNG noise_rng(params_.seed * 0x9E3779B97F4A7C15ULL + frame_key * 0xBF58476D1CE4E5B9ULL + 1);
  cv::Mat noise(size, CV_32FC3);
  noise_rng.fill(noise, cv::RNG::NORMAL, 0.0, params_.noise_sigma);
  image += noise;
  image.convertTo(out.image, CV_8UC3);

  // Disparity with holes: textureless background patches, occlusion bands at depth edges,
  // random blobs.
  out.disparity.create(size, CV_32FC1);
  cv::Mat dnoise(size, CV_32FC1);
  noise_rng.fill(dnoise, cv::RNG::NORMAL, 0.0, params_.disparity_noise);
  cv::Mat foreground = labels > 0;
  cv::Mat grown;
  cv::dilate(foreground, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::Mat band = grown & ~foreground;
  cv::Mat blobs = cv::Mat::zeros(size, CV_8UC1);
  for (int k = 0; k < 4; ++k) {
    cv::circle(blobs, cv::Point(noise_rng.uniform(0, size.width), noise_rng.uniform(0, size.height)),
               noise_rng.uniform(2, 2 + size.width / 64), cv::Scalar(255), cv::FILLED);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < size.height; ++y) {
    const float* dep = depth.ptr<float>(y);
    const float* dn = dnoise.ptr<float>(y);
    const std::uint8_t* lab = labels.ptr<std::uint8_t>(y);
    const std::uint8_t* st = static_holes_.ptr<std::uint8_t>(y);
    const std::uint8_t* bd = band.ptr<std::uint8_t>(y);
    const std::uint8_t* bl = blobs.ptr<std::uint8_t>(y);
    float* disp = out.disparity.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const bool hole = (lab[x] == 0 && st[x] != 0) || bd[x] != 0 || bl[x] != 0;
      disp[x] = hole ? nan : static_cast<float>(f * kBaseline / dep[x] + dn[x]);
    }
  }
  out.object_mask = labels == kObject;
  out.hand_mask = labels == kHand;
  out.arm_mask = labels == kArm;
}

void ObjectWorld::arm_exclusion(const Eigen::VectorXd& q, double margin_px, cv::Mat& mask) const {
  constexpr const char* fn = "ObjectWorld::arm_exclusion";
  check::non_negative(margin_px, fn, "margin_px");
  mask.create(params_.size, CV_8UC1);
  mask.setTo(cv::Scalar(0));
  const std::array<Eigen::Vector3d, 4> s = arm7_.skeleton(q);
  const double f = camera_model_.K(0, 0);
  const auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    const Eigen::Vector3d ca = camera_model_.cam_T_base * a, cb = camera_model_.cam_T_base * b;
    if (ca.z() <= 0.05 || cb.z() <= 0.05) return;
    const std::optional<Eigen::Vector2d> ua = camera_model_.project(a), ub = camera_model_.project(b);
    const double r = f * radius / std::min(ca.z(), cb.z()) + margin_px;
    const int thickness = std::max(1, static_cast<int>(std::lround(2.0 * r)));
    const cv::Point pa(static_cast<int>(std::lround(std::clamp((*ua).x(), -1e5, 1e5))), static_cast<int>(std::lround(std::clamp((*ua).y(), -1e5, 1e5))));
    const cv::Point pb(static_cast<int>(std::lround(std::clamp((*ub).x(), -1e5, 1e5))), static_cast<int>(std::lround(std::clamp((*ub).y(), -1e5, 1e5))));
    cv::line(mask, pa, pb, cv::Scalar(255), thickness, cv::LINE_8);
  };
  segment(s[1], s[2], kForearmRadius);
  segment(s[0], s[1], kUpperArmRadius);
}

void ObjectWorld::arm_exclusion(const Eigen::VectorXd& q, double margin_px, const cv::Mat& disparity, double in_front_m,
                                cv::Mat& mask) const {
  constexpr const char* fn = "ObjectWorld::arm_exclusion";
  check::image_type_size(disparity, CV_32FC1, params_.size, fn, "disparity");
  check::non_negative(in_front_m, fn, "in_front_m");
  arm_exclusion(q, margin_px, mask);
  const std::array<Eigen::Vector3d, 4> s = arm7_.skeleton(q);
  struct Capsule {
    Eigen::Vector3d a, u;
    double r;
  };
  const Eigen::Isometry3d& T = camera_model_.cam_T_base;
  const std::array<Capsule, 2> capsules{Capsule{T * s[1], T * s[2] - T * s[1], kForearmRadius},
                                        Capsule{T * s[0], T * s[1] - T * s[0], kUpperArmRadius}};
  const double f = camera_model_.K(0, 0), cx = camera_model_.K(0, 2), cy = camera_model_.K(1, 2);
  for (int y = 0; y < mask.rows; ++y) {
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const float* disp = disparity.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0 || !(disp[x] > 0.0f) || !std::isfinite(disp[x])) continue;
      const Eigen::Vector3d d = Eigen::Vector3d((x - cx) / f, (y - cy) / f, 1.0).normalized();
      // The arm's nearest depth along the ray t d: where the ray passes within a capsule's
      // radius of its axis a + s u (s in [0, 1]), the capsule's front surface (hit_capsule,
      // as rendered); in the margin, the ray's point closest to the axis.
      double arm_z = std::numeric_limits<double>::infinity();
      for (const Capsule& c : capsules) {
        const double du = d.dot(c.u), uu = c.u.squaredNorm(), da = d.dot(c.a), ua = c.u.dot(c.a);
        const double den = uu - du * du;
        const double sc = std::clamp(den > 1e-12 ? (da * du - ua) / den : 0.0, 0.0, 1.0);
        const double t = da + sc * du;
        const double dist = (c.a + sc * c.u - t * d).norm();
        double front = t, t_hit = 0.0;
        Eigen::Vector3d n;
        if (dist < c.r && hit_capsule(c.a, c.a + c.u, c.r, d, t_hit, n)) front = t_hit;
        if (front > 0.0) arm_z = std::min(arm_z, front * d.z());
      }
      const double measured_z = f * kBaseline / static_cast<double>(disp[x]);
      if (measured_z < arm_z - in_front_m) m[x] = 0;
    }
  }
}

Eigen::VectorXd placed_posture(const ObjectWorld& world, double distance, double s_u, double s_v, double rotate_s) {
  const Arm7& arm = world.kinematics();
  Eigen::VectorXd q = arm.home();
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  servo::ViewController::Params p;
  p.depth_law = servo::DepthLaw::distance;
  p.joint_limit_gain = 0.3;
  p.solver.damping_band = 0.05;
  p.solver.max_damping = 0.05;
  servo::ViewController controller(p, lo, hi);
  servo::ViewGoal goal;
  goal.uv = world.pinhole().principal_point();
  goal.depth = distance;
  const double dt = 0.01;
  for (double t = 0.0; t < 6.0 + rotate_s; t += dt) {
    if (t >= 6.0) {
      goal.s_u = s_u;
      goal.s_v = s_v;
    }
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
    servo::ViewObservation o;
    o.A = world.pinhole().calibration();
    o.p = arm.position(q);
    o.uv = *world.pinhole().project(o.p);
    const servo::ViewCommand& c = controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q);
    q = (q + dt * Eigen::VectorXd(c.dq)).cwiseMax(lo).cwiseMin(hi);
  }
  return q;
}

ColorGmm fit_hand_model(const ObjectWorld& world, double smoothing_sigma, int object_margin_px) {
  check::in_range(object_margin_px, 0, 64, "fit_hand_model", "object_margin_px");
  std::vector<cv::Mat> images, masks;
  const double rates[3][3] = {{0.3, 0.1, 2.0}, {-0.3, 0.2, 3.0}, {0.1, -0.3, 4.0}};
  for (int k = 0; k < 3; ++k) {
    ObjectView v;
    world.render(placed_posture(world, 0.24, rates[k][0], rates[k][1], rates[k][2]), 1.0 + k, (std::uint64_t{1} << 40) + static_cast<std::uint64_t>(k),
                 true, v);
    cv::Mat smooth;
    smooth_bgr(v.image, smoothing_sigma, smooth);
    images.push_back(smooth);
    cv::Mat hand = v.hand_mask.clone();
    if (object_margin_px > 0) {
      cv::Mat near_object;
      const int side = 2 * object_margin_px + 1;
      cv::dilate(v.object_mask, near_object, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
      hand.setTo(0, near_object);
    }
    masks.push_back(hand);
  }
  cv::Mat all, all_masks;
  cv::vconcat(images, all);
  cv::vconcat(masks, all_masks);
  ColorGmm::Params gp;
  gp.components = 5;
  gp.variance_floor = 9.0;
  return ColorGmm::fit(all, all_masks, gp);
}

}  // namespace sensorimotor::testbed
