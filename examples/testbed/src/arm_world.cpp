#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/arm_world.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace sensorimotor::testbed {
namespace {

constexpr double kPixelsPerRad = 400.0;
const cv::Point2d kShoulder(450.0, 620.0);
const cv::Point2d kViewCentre(520.0, 360.0);  // wall point at the view centre for pan = tilt = 0
constexpr double kUpperArm = 170.0, kForearm = 140.0, kHandLength = 45.0, kStickLength = 90.0;
constexpr int kUpperArmWidth = 36, kForearmWidth = 32, kHandWidth = 34, kStickWidth = 10;
constexpr double kBallRadius = 16.0;
constexpr double kMirrorLine = 620.0;  // x of the vertical line the mirroring person reflects the hand about

const cv::Scalar kUpperArmColour(205, 205, 200);  // BGR: light grey cover
const cv::Scalar kForearmColour(70, 65, 60);      // dark grey
const cv::Scalar kSkinColour(120, 160, 220);
const cv::Scalar kGloveColour(210, 90, 40);       // blue glove
const cv::Scalar kStickColour(30, 180, 235);      // orange-yellow stick
const cv::Scalar kBallColour(60, 200, 70);        // green ball
const cv::Scalar kPersonColour(100, 140, 200);    // the experimenter's forearm

cv::Point2d along(cv::Point2d from, double angle, double length) {
  return from + length * cv::Point2d(std::sin(angle), -std::cos(angle));
}

// Drawing at 1/8 px (cv::line and cv::circle with shift = 3).
constexpr int kShift = 3;
constexpr double kSubPixel = 1 << kShift;
cv::Point to_px(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * kSubPixel)), static_cast<int>(std::lround(p.y * kSubPixel))};
}

// Φ⁻¹((i + ½) / 2¹²) for i < 2¹², by bisection on Φ (computed once).
constexpr int kNoiseBits = 12;
const std::vector<double>& standard_normal_quantiles() {
  static const std::vector<double> table = [] {
    constexpr std::size_t n = std::size_t{1} << kNoiseBits;
    std::vector<double> z(n);
    for (std::size_t i = 0; i < n / 2; ++i) {
      const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(n);
      double lo = -10.0, hi = 0.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      z[i] = 0.5 * (lo + hi);
      z[n - 1 - i] = -z[i];
    }
    return z;
  }();
  return table;
}

// splitmix64: the per-frame noise generator.
std::uint64_t splitmix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

ArmPoints arm_points(const Eigen::VectorXd& arm_q) {
  check::vector_size(arm_q, ArmWorld::kArmJoints, "arm_points", "arm_q");
  ArmPoints p;
  p.shoulder = kShoulder;
  const double phi1 = arm_q[0], phi2 = phi1 + arm_q[1], phi3 = phi2 + arm_q[2];
  p.elbow = along(p.shoulder, phi1, kUpperArm);
  p.wrist = along(p.elbow, phi2, kForearm);
  p.tip = along(p.wrist, phi3, kHandLength);
  return p;
}

cv::Point2d view_origin(const Eigen::VectorXd& head_q) {
  check::vector_size(head_q, ArmWorld::kHeadJoints, "view_origin", "head_q");
  check::finite(head_q, "view_origin", "head_q");
  const double cx = kViewCentre.x + kPixelsPerRad * head_q[0];
  const double cy = kViewCentre.y - kPixelsPerRad * head_q[1];
  const cv::Size view = ArmWorld::kViewSize, wall = ArmWorld::kWallSize;
  return {std::clamp(cx - view.width / 2.0, 0.0, static_cast<double>(wall.width - view.width)),
          std::clamp(cy - view.height / 2.0, 0.0, static_cast<double>(wall.height - view.height))};
}

void ArmWorld::Params::validate() const {
  check::non_negative(noise_sigma, "ArmWorld::Params", "noise_sigma");
  check::in_range(flicker_sigma, 0.0, 0.2, "ArmWorld::Params", "flicker_sigma");
  check::positive(max_joint_speed, "ArmWorld::Params", "max_joint_speed");
  check::in_range(exposure, 0.0, 0.1, "ArmWorld::Params", "exposure");
}

// Joint state of one group: velocity or position control, limits.
struct ArmWorld::Joints {
  Eigen::VectorXd q, dq, command, lo, hi;
  bool position_mode = false;

  Joints(Eigen::VectorXd lower, Eigen::VectorXd upper)
      : q(0.5 * (lower + upper)), dq(Eigen::VectorXd::Zero(lower.size())), command(Eigen::VectorXd::Zero(lower.size())),
        lo(std::move(lower)), hi(std::move(upper)) {}

  void advance(double dt, double max_speed) {
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      double v = position_mode ? (command[j] - q[j]) / std::max(dt, 1e-9) : command[j];
      v = std::clamp(v, -max_speed, max_speed);
      const double next = std::clamp(q[j] + v * dt, lo[j], hi[j]);
      dq[j] = dt > 0.0 ? (next - q[j]) / dt : 0.0;
      q[j] = next;
    }
  }
};

class ArmWorld::JointGroup final : public robot::JointGroup {
 public:
  JointGroup(ArmWorld& world, Joints& joints, const char* name) : world_(&world), joints_(&joints), name_(name) {}
  [[nodiscard]] Eigen::Index size() const override { return joints_->q.size(); }
  void read_positions(Eigen::VectorXd& q) const override {
    world_->sync();
    q = joints_->q;
  }
  void read_velocities(Eigen::VectorXd& dq) const override {
    world_->sync();
    dq = joints_->dq;
  }
  [[nodiscard]] Eigen::VectorXd lower_limits() const override { return joints_->lo; }
  [[nodiscard]] Eigen::VectorXd upper_limits() const override { return joints_->hi; }
  void command_positions(const Eigen::VectorXd& q) override {
    const std::string fn = name_ + "::command_positions";
    check::vector_size(q, size(), fn, "q");
    check::finite(q, fn, "q");
    world_->sync();
    joints_->position_mode = true;
    joints_->command = q.cwiseMax(joints_->lo).cwiseMin(joints_->hi);
  }
  void command_velocities(const Eigen::VectorXd& dq) override {
    const std::string fn = name_ + "::command_velocities";
    check::vector_size(dq, size(), fn, "dq");
    check::finite(dq, fn, "dq");
    world_->sync();
    joints_->position_mode = false;
    joints_->command = dq;
  }

 private:
  ArmWorld* world_;
  Joints* joints_;
  std::string name_;
};

class ArmWorld::Camera final : public robot::Camera {
 public:
  explicit Camera(ArmWorld& world) : world_(&world) {}
  bool grab_into(robot::Frame& frame) override {
    ArmWorld& w = *world_;
    w.sync();
    const double now = w.clock_->now();
    if (!(now > w.last_stamp_)) {
      check::fail("ArmWorld::camera().grab", "clock.now()", "must be later than the previous frame's stamp " +
                  check::to_text(w.last_stamp_), check::to_text(now));
    }
    w.last_stamp_ = now;
    ++w.frames_;
    w.frame_ = w.render(w.head_joints_->q, w.arm_joints_->q, w.body_mask_, w.distractor_mask_, true);
    w.frame_.copyTo(frame.image);
    frame.stamp = now;
    return true;
  }
  [[nodiscard]] cv::Size size() const override { return kViewSize; }

 private:
  ArmWorld* world_;
};

ArmWorld::ArmWorld(robot::Clock& clock, const Params& params)
    : clock_(&clock), params_(params), synced_(clock.now()), rng_(params.seed),
      hard_rng_(params.seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL),
      crowd_rng_(params.seed * 0xD6E8FEB86659FD93ULL + 0x94D049BB133111EBULL) {
  params_.validate();
  // One replicated column and row beyond the wall, read (with weight 0) by the bilinear view
  // of the bottom-right-most origin.
  cv::copyMakeBorder(textured_background(kWallSize, params_.seed * 7919 + 17), wall_, 0, 1, 0, 1, cv::BORDER_REPLICATE);
  Eigen::VectorXd head_lo(kHeadJoints), head_hi(kHeadJoints), arm_lo(kArmJoints), arm_hi(kArmJoints);
  head_lo << -0.9, -0.6;
  head_hi << 0.9, 0.6;
  arm_lo << -1.0, -0.2, -1.2;
  arm_hi << 1.0, 2.0, 1.2;
  head_joints_ = std::make_unique<Joints>(head_lo, head_hi);
  arm_joints_ = std::make_unique<Joints>(arm_lo, arm_hi);
  camera_ = std::make_unique<Camera>(*this);
  head_group_ = std::make_unique<JointGroup>(*this, *head_joints_, "ArmWorld::head()");
  arm_group_ = std::make_unique<JointGroup>(*this, *arm_joints_, "ArmWorld::arm()");

  // Rounded noise quantiles: σ Φ⁻¹((i + ½) / 2¹²).
  const std::vector<double>& z = standard_normal_quantiles();
  noise_table_.resize(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) {
    noise_table_[i] = static_cast<std::int16_t>(std::lround(std::clamp(params_.noise_sigma * z[i], -255.0, 255.0)));
  }
  ball_ = cv::Point2d(400.0, 400.0);
  ball_target_ = ball_;
  ball_colour_ = kBallColour;
  ball_radius_ = ball_radius_target_ = kBallRadius;
  if (params_.distractor == Distractor::hard) {
    std::uniform_int_distribution<int> channel(20, 235);
    const int b = channel(hard_rng_), g = channel(hard_rng_), r = channel(hard_rng_);
    ball_colour_ = cv::Scalar(b, g, r);
  }
  if (params_.distractor == Distractor::crowd) {
    std::uniform_int_distribution<int> people(6, 10), channel(20, 235);
    std::uniform_real_distribution<double> x(0.0, kWallSize.width), feet(470.0, 600.0), speed(30.0, 120.0),
        scale(0.7, 1.1), u01(0.0, 1.0);
    crowd_.resize(static_cast<std::size_t>(people(crowd_rng_)));
    for (Walker& w : crowd_) {
      w.feet = cv::Point2d(x(crowd_rng_), feet(crowd_rng_));
      w.speed = speed(crowd_rng_);
      w.direction = u01(crowd_rng_) < 0.5 ? -1.0 : 1.0;
      w.scale = scale(crowd_rng_);
      w.phase = 2.0 * M_PI * u01(crowd_rng_);
      w.shirt = cv::Scalar(channel(crowd_rng_), channel(crowd_rng_), channel(crowd_rng_));
      w.trousers = cv::Scalar(channel(crowd_rng_), channel(crowd_rng_), channel(crowd_rng_)) * 0.6;
      w.skin = kSkinColour * (0.6 + 0.5 * u01(crowd_rng_));
    }
  }
}

ArmWorld::~ArmWorld() = default;

robot::Camera& ArmWorld::camera() { return *camera_; }
robot::JointGroup& ArmWorld::head() { return *head_group_; }
robot::JointGroup& ArmWorld::arm() { return *arm_group_; }

void ArmWorld::sync() {
  const double now = clock_->now();
  constexpr double kStep = 0.005;
  while (synced_ < now) {
    const double dt = std::min(kStep, now - synced_);
    head_joints_->advance(dt, params_.max_joint_speed);
    arm_joints_->advance(dt, params_.max_joint_speed);
    step_ball(dt);
    synced_ += dt;
  }
}

void ArmWorld::step_ball(double dt) {
  if (params_.distractor == Distractor::mirroring) {
    const cv::Point2d tip = arm_points(arm_joints_->q).tip;
    ball_ = cv::Point2d(2.0 * kMirrorLine - tip.x, tip.y);
    return;
  }
  if (params_.distractor == Distractor::hard) {
    step_hard_ball(dt);
    return;
  }
  if (params_.distractor == Distractor::crowd) {
    step_crowd(dt);
    return;
  }
  if (params_.distractor != Distractor::random) return;
  if (move_ball(dt)) {
    // The person, standing to the left of the arm, picks a new point on their side of the
    // view, or (one time in four) across the arm's workspace, a speed like the arm's, and
    // sometimes pauses.
    std::uniform_real_distribution<double> own_x(270.0, 460.0), across_x(460.0, 680.0), uy(240.0, 490.0),
        speed(80.0, 220.0), u01(0.0, 1.0);
    const bool across = u01(rng_) < 0.25;
    ball_target_ = cv::Point2d(across ? across_x(rng_) : own_x(rng_), uy(rng_));
    ball_speed_ = speed(rng_);
    ball_pause_ = u01(rng_) < 0.35 ? 0.3 + 1.5 * u01(rng_) : 0.0;
  }
}

bool ArmWorld::move_ball(double dt) {
  if (ball_pause_ > 0.0) {
    ball_pause_ -= dt;
    return false;
  }
  const cv::Point2d d = ball_target_ - ball_;
  const double dist = std::hypot(d.x, d.y);
  const double stepped = ball_speed_ * dt;
  if (dist <= stepped) {
    ball_ = ball_target_;
    ball_radius_ = ball_radius_target_;
    return true;
  }
  // The radius follows the move linearly: it reaches its target with the ball.
  ball_radius_ += (ball_radius_target_ - ball_radius_) * (stepped / dist);
  ball_ += d * (stepped / dist);
  return false;
}

void ArmWorld::pick_hard_move() {
  std::uniform_real_distribution<double> own_x(270.0, 460.0), across_x(460.0, 680.0), uy(240.0, 490.0),
      speed(80.0, 220.0), u01(0.0, 1.0), near_radius(40.0, 64.0);
  const bool across = u01(hard_rng_) < 0.25;
  ball_target_ = cv::Point2d(across ? across_x(hard_rng_) : own_x(hard_rng_), uy(hard_rng_));
  ball_speed_ = speed(hard_rng_);
  ball_radius_target_ = u01(hard_rng_) < 0.2 ? near_radius(hard_rng_) : kBallRadius;
  // The forearm reaches in from the arm's side of the ball (the shoulder's x), across the arm.
  reach_side_ = ball_target_.x < kShoulder.x ? 1.0 : -1.0;
}

void ArmWorld::step_hard_ball(double dt) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const bool arm_moving = arm_joints_->dq.norm() > 0.1;
  if (arm_moving && !arm_was_moving_) {
    // The arm starts: one time in two the person starts with it.
    with_arm_ = u01(hard_rng_) < 0.5;
    if (with_arm_) {
      ball_pause_ = 0.0;
      pick_hard_move();
    } else if (ball_pause_ > 1e8) {
      ball_pause_ = 0.3 + 1.5 * u01(hard_rng_);  // resumes on its own, a moment later
    }
  } else if (!arm_moving && arm_was_moving_ && with_arm_) {
    // ... and stops with it, until a later start.
    with_arm_ = false;
    ball_pause_ = 1e9;
  }
  arm_was_moving_ = arm_moving;
  if (move_ball(dt)) {
    pick_hard_move();
    ball_pause_ = u01(hard_rng_) < 0.35 ? 0.3 + 1.5 * u01(hard_rng_) : 0.0;
  }
}

void ArmWorld::step_crowd(double dt) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  constexpr double kMargin = 80.0;  // beyond the wall's side, where a walker turns into the next
  for (Walker& w : crowd_) {
    if (w.pause > 0.0) {
      w.pause -= dt;
      continue;
    }
    if (u01(crowd_rng_) < dt / 8.0) w.pause = 0.5 + 2.5 * u01(crowd_rng_);
    w.feet.x += w.direction * w.speed * dt;
    w.phase += w.speed * dt / (40.0 * w.scale);  // a stride of 2π · 40 px at scale 1
    if (w.feet.x < -kMargin) w.feet.x += kWallSize.width + 2 * kMargin;
    if (w.feet.x > kWallSize.width + kMargin) w.feet.x -= kWallSize.width + 2 * kMargin;
  }
}

void ArmWorld::draw_crowd(cv::Mat& image, cv::Mat& other, cv::Point2d shift, double gain) const {
  for (const Walker& w : crowd_) {
    const double s = w.scale;
    const cv::Point2d hip = w.feet + cv::Point2d(0.0, -90.0 * s), neck = hip + cv::Point2d(0.0, -100.0 * s);
    const cv::Point2d head = neck + cv::Point2d(0.0, -22.0 * s);
    const double swing = 0.45 * std::sin(w.phase);
    const auto limb = [&](cv::Point2d a, cv::Point2d b, int width, const cv::Scalar& colour) {
      cv::line(image, to_px(a - shift), to_px(b - shift), colour * gain, width, cv::LINE_8, kShift);
      cv::line(other, to_px(a - shift), to_px(b - shift), cv::Scalar(255), width, cv::LINE_8, kShift);
    };
    const int leg = std::max(1, static_cast<int>(std::lround(16 * s)));
    limb(hip, along(hip, M_PI + swing, 92.0 * s), leg, w.trousers);
    limb(hip, along(hip, M_PI - swing, 92.0 * s), leg, w.trousers);
    const cv::Point centre = to_px(0.5 * (hip + neck) - shift);
    const cv::Size axes(static_cast<int>(std::lround(26.0 * s * kSubPixel)), static_cast<int>(std::lround(58.0 * s * kSubPixel)));
    cv::ellipse(image, centre, axes, 0.0, 0.0, 360.0, w.shirt * gain, cv::FILLED, cv::LINE_8, kShift);
    cv::ellipse(other, centre, axes, 0.0, 0.0, 360.0, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    const int r = static_cast<int>(std::lround(16.0 * s * kSubPixel));
    cv::circle(image, to_px(head - shift), r, w.skin * gain, cv::FILLED, cv::LINE_8, kShift);
    cv::circle(other, to_px(head - shift), r, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  }
}

cv::Point2d ArmWorld::hand_in_view() {
  sync();
  const cv::Point2d tip = arm_points(arm_joints_->q).tip;
  return tip - cv::Point2d(view_origin(head_joints_->q));
}

cv::Point2d ArmWorld::ball_in_view() {
  sync();
  return ball_ - cv::Point2d(view_origin(head_joints_->q));
}

cv::Mat ArmWorld::render_at(const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q, cv::Mat* body) {
  check::vector_size(head_q, kHeadJoints, "ArmWorld::render_at", "head_q");
  check::vector_size(arm_q, kArmJoints, "ArmWorld::render_at", "arm_q");
  check::finite(head_q, "ArmWorld::render_at", "head_q");
  check::finite(arm_q, "ArmWorld::render_at", "arm_q");
  const Eigen::VectorXd hq = head_q.cwiseMax(head_joints_->lo).cwiseMin(head_joints_->hi);
  const Eigen::VectorXd aq = arm_q.cwiseMax(arm_joints_->lo).cwiseMin(arm_joints_->hi);
  cv::Mat b, o;
  cv::Mat image = render(hq, aq, b, o, false);
  if (body != nullptr) *body = b;
  return image;
}

cv::Mat ArmWorld::render(const Eigen::VectorXd& head_q, const Eigen::VectorXd& arm_q, cv::Mat& body, cv::Mat& other,
                         bool camera_effects) {
  const cv::Point2d shift = view_origin(head_q);

  cv::Mat image;
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Clamped below 2, where the 16-bit bilinear sums below would overflow (5 σ at flicker_sigma 0.2).
  const double gain = camera_effects ? std::clamp(1.0 + params_.flicker_sigma * gauss(rng_), 0.0, 1.99) : 1.0;
  // Pixel (x, y) of the view is the wall at (x, y) + shift, bilinear (weights of 1/128, the
  // gain folded in; 16-bit sums, which the compiler vectorises).
  {
    const int x0 = static_cast<int>(std::floor(shift.x)), y0 = static_cast<int>(std::floor(shift.y));
    const double fx = shift.x - x0, fy = shift.y - y0, scale = 128.0 * gain;
    const auto weight = [](double w) { return static_cast<std::uint16_t>(std::lround(w)); };
    const std::uint16_t w00 = weight(scale * (1 - fx) * (1 - fy)), w01 = weight(scale * fx * (1 - fy));
    const std::uint16_t w10 = weight(scale * (1 - fx) * fy), w11 = weight(scale * fx * fy);
    image.create(kViewSize, CV_8UC3);
    const int n = kViewSize.width * 3;
    for (int y = 0; y < kViewSize.height; ++y) {
      const std::uint8_t* a = wall_.ptr<std::uint8_t>(y0 + y) + 3 * x0;
      const std::uint8_t* b = wall_.ptr<std::uint8_t>(y0 + y + 1) + 3 * x0;
      std::uint8_t* out = image.ptr<std::uint8_t>(y);
      for (int k = 0; k < n; ++k) {
        // At most 255 · 128 · 1.99 + 64 < 2^16.
        const std::uint16_t sum = static_cast<std::uint16_t>(w00 * a[k] + w01 * a[k + 3] + w10 * b[k] + w11 * b[k + 3] + 64);
        const std::uint16_t v = static_cast<std::uint16_t>(sum >> 7);
        out[k] = static_cast<std::uint8_t>(v > 255 ? 255 : v);
      }
    }
  }
  body.create(kViewSize, CV_8UC1);
  body.setTo(0);
  other.create(kViewSize, CV_8UC1);
  other.setTo(0);

  // The crowd walks behind the arm.
  if (params_.distractor == Distractor::crowd) draw_crowd(image, other, shift, gain);

  // The arm, drawn link by link into the image and the body mask.
  const ArmPoints p = arm_points(arm_q);
  auto link = [&](cv::Point2d a, cv::Point2d b, int width, const cv::Scalar& colour) {
    const cv::Point pa = to_px(a - shift), pb = to_px(b - shift);
    cv::line(image, pa, pb, colour * gain, width, cv::LINE_8, kShift);
    cv::line(body, pa, pb, cv::Scalar(255), width, cv::LINE_8, kShift);
  };
  link(p.shoulder, p.elbow, kUpperArmWidth, kUpperArmColour);
  link(p.elbow, p.wrist, kForearmWidth, kForearmColour);
  const cv::Scalar hand_colour = params_.hand == Hand::glove ? kGloveColour : kSkinColour;
  link(p.wrist, p.tip, kHandWidth, hand_colour);
  if (params_.hand == Hand::stick) {
    const double phi3 = arm_q[0] + arm_q[1] + arm_q[2];
    // Held across the palm, pointing 0.6 rad off the hand's axis.
    link(p.tip - 0.25 * (p.tip - p.wrist), along(p.tip, phi3 + 0.6, kStickLength), kStickWidth, kStickColour);
  }

  // The person's forearm (reaching from the lower right to the ball), then the ball; both in
  // front of the arm.
  if (params_.distractor == Distractor::crowd) other.setTo(0, body);  // what the arm hides
  if (params_.distractor != Distractor::none && params_.distractor != Distractor::crowd) {
    // The person's forearm reaches in from their side: lower left of the ball when it is
    // left of the wall's centre, lower right otherwise.
    const cv::Point2d reach = params_.distractor == Distractor::hard
                                  ? cv::Point2d(170.0 * reach_side_, 120.0)
                                  : cv::Point2d(ball_.x < kViewCentre.x ? -110.0 : 110.0, 90.0);
    const cv::Point2d elbow_of_person = ball_ + reach;
    const cv::Point pa = to_px(elbow_of_person - shift), pb = to_px(ball_ - shift);
    const int radius = static_cast<int>(std::lround(ball_radius_ * kSubPixel));
    cv::line(image, pa, pb, kPersonColour * gain, 22, cv::LINE_8, kShift);
    cv::line(other, pa, pb, cv::Scalar(255), 22, cv::LINE_8, kShift);
    cv::circle(image, pb, radius, ball_colour_ * gain, cv::FILLED, cv::LINE_8, kShift);
    cv::circle(other, pb, radius, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    body.setTo(0, other);
  }
  if (!camera_effects) return image;

  // Motion blur: the mean over the exposure of the scene moving at v = (−400 q̇_pan, 400 q̇_tilt)
  // px/s, a box of length L = |v| T along v, sampled at m >= 2L points splatted bilinearly
  // into the kernel.
  const cv::Point2d v(-kPixelsPerRad * head_joints_->dq[0], kPixelsPerRad * head_joints_->dq[1]);
  const double speed = std::hypot(v.x, v.y), length = speed * params_.exposure;
  if (length >= 0.25) {
    const cv::Point2d dir = v * (1.0 / speed);
    const int half = static_cast<int>(std::ceil(0.5 * length)) + 1;
    blur_kernel_.create(2 * half + 1, 2 * half + 1, CV_32F);
    blur_kernel_.setTo(0);
    const int m = std::max(2, static_cast<int>(std::ceil(2.0 * length)));
    for (int i = 0; i < m; ++i) {
      const double t = (-0.5 + (i + 0.5) / m) * length;
      const double x = half + t * dir.x, y = half + t * dir.y;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const double fx = x - x0, fy = y - y0;
      blur_kernel_.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy) / m);
      blur_kernel_.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy) / m);
      blur_kernel_.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy / m);
      blur_kernel_.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy / m);
    }
    cv::filter2D(image, image, -1, blur_kernel_, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  }

  // Sensor noise of this frame: 12-bit uniforms from splitmix64 seeded by (seed, frame), each
  // mapped to a rounded Gaussian quantile (a table of 8 KB, in L1).
  if (params_.noise_sigma > 0.0) {
    // The two draws of the former noise bank's picks, kept so that the person's moves (drawn
    // from the same generator) stay what they were for each seed.
    std::uniform_int_distribution<int> former_pick(0, 5);
    (void)former_pick(rng_);
    (void)former_pick(rng_);
    // The frame's start state is itself a splitmix64 output of (seed, frame): the frames'
    // streams are unrelated (a start state stepped by the generator's own increment would
    // repeat the last frame's noise one draw, 5 values or 5/3 px, further on).
    std::uint64_t key = params_.seed * 0xD1B54A32D192ED03ULL ^ frames_ * 0xC2B2AE3D27D4EB4FULL;
    std::uint64_t state = splitmix(key);
    const std::int16_t* table = noise_table_.data();
    noise_.create(kViewSize, CV_16SC3);
    const int n = kViewSize.width * 3;  // a multiple of 5: five 12-bit uniforms a draw
    constexpr std::uint64_t mask = (std::uint64_t{1} << kNoiseBits) - 1;
    for (int y = 0; y < kViewSize.height; ++y) {
      std::int16_t* row = noise_.ptr<std::int16_t>(y);
      for (int x = 0; x < n; x += 5) {
        const std::uint64_t r = splitmix(state);
        for (int k = 0; k < 5; ++k) row[x + k] = table[(r >> (kNoiseBits * k)) & mask];
      }
      std::uint8_t* out = image.ptr<std::uint8_t>(y);
      for (int x = 0; x < n; ++x) {  // added with saturation
        const int noisy = out[x] + row[x];
        out[x] = static_cast<std::uint8_t>(noisy < 0 ? 0 : (noisy > 255 ? 255 : noisy));
      }
    }
  }
  return image;
}

}  // namespace sensorimotor::testbed
