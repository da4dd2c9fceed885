#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/arm_world.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorimotor::testbed {
namespace {

constexpr double kPixelsPerRad = 400.0;
const cv::Point2d kShoulder(450.0, 620.0);
const cv::Point2d kViewCentre(520.0, 360.0);  // wall point at the view centre for pan = tilt = 0
constexpr double kUpperArm = 170.0, kForearm = 140.0, kHandLength = 45.0, kStickLength = 90.0;
constexpr int kUpperArmWidth = 36, kForearmWidth = 32, kHandWidth = 34, kStickWidth = 10;
constexpr double kBallRadius = 16.0;
constexpr double kMirrorLine = 620.0;  // x of the vertical line the mirroring person reflects the hand about
constexpr int kNoiseBank = 6;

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

cv::Point to_px(cv::Point2d p) { return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}; }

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

cv::Point view_origin(const Eigen::VectorXd& head_q) {
  check::vector_size(head_q, ArmWorld::kHeadJoints, "view_origin", "head_q");
  check::finite(head_q, "view_origin", "head_q");
  const double cx = kViewCentre.x + kPixelsPerRad * head_q[0];
  const double cy = kViewCentre.y - kPixelsPerRad * head_q[1];
  const cv::Size view = ArmWorld::kViewSize, wall = ArmWorld::kWallSize;
  return {std::clamp(static_cast<int>(std::lround(cx - view.width / 2.0)), 0, wall.width - view.width),
          std::clamp(static_cast<int>(std::lround(cy - view.height / 2.0)), 0, wall.height - view.height)};
}

void ArmWorld::Params::validate() const {
  check::non_negative(noise_sigma, "ArmWorld::Params", "noise_sigma");
  check::in_range(flicker_sigma, 0.0, 0.2, "ArmWorld::Params", "flicker_sigma");
  check::positive(max_joint_speed, "ArmWorld::Params", "max_joint_speed");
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
    : clock_(&clock), params_(params), synced_(clock.now()), rng_(params.seed) {
  params_.validate();
  wall_ = textured_background(kWallSize, params_.seed * 7919 + 17);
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

  // Camera noise as banks of non-negative parts, added and subtracted (saturating).
  cv::RNG noise_rng(params_.seed * 104729 + 3);
  for (int k = 0; k < kNoiseBank; ++k) {
    cv::Mat n(kViewSize, CV_16SC3);
    noise_rng.fill(n, cv::RNG::NORMAL, 0.0, std::max(params_.noise_sigma, 1e-9));
    cv::Mat up, down;
    cv::max(n, 0, up);
    cv::max(-n, 0, down);
    up.convertTo(up, CV_8UC3);
    down.convertTo(down, CV_8UC3);
    noise_up_.push_back(up);
    noise_down_.push_back(down);
  }
  ball_ = cv::Point2d(400.0, 400.0);
  ball_target_ = ball_;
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
  if (params_.distractor != Distractor::random) return;
  if (ball_pause_ > 0.0) {
    ball_pause_ -= dt;
    return;
  }
  const cv::Point2d d = ball_target_ - ball_;
  const double dist = std::hypot(d.x, d.y);
  const double stepped = ball_speed_ * dt;
  if (dist <= stepped) {
    ball_ = ball_target_;
    // The person, standing to the left of the arm, picks a new point on their side of the
    // view, or (one time in four) across the arm's workspace, a speed like the arm's, and
    // sometimes pauses.
    std::uniform_real_distribution<double> own_x(270.0, 460.0), across_x(460.0, 680.0), uy(240.0, 490.0),
        speed(80.0, 220.0), u01(0.0, 1.0);
    const bool across = u01(rng_) < 0.25;
    ball_target_ = cv::Point2d(across ? across_x(rng_) : own_x(rng_), uy(rng_));
    ball_speed_ = speed(rng_);
    ball_pause_ = u01(rng_) < 0.35 ? 0.3 + 1.5 * u01(rng_) : 0.0;
  } else {
    ball_ += d * (stepped / dist);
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
                         bool add_noise) {
  const cv::Point origin = view_origin(head_q);
  const int x0 = origin.x, y0 = origin.y;
  const cv::Point2d shift(x0, y0);

  cv::Mat image;
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double gain = add_noise ? 1.0 + params_.flicker_sigma * gauss(rng_) : 1.0;
  wall_(cv::Rect(x0, y0, kViewSize.width, kViewSize.height)).convertTo(image, CV_8UC3, gain);
  body.create(kViewSize, CV_8UC1);
  body.setTo(0);
  other.create(kViewSize, CV_8UC1);
  other.setTo(0);

  // The arm, drawn link by link into the image and the body mask.
  const ArmPoints p = arm_points(arm_q);
  auto link = [&](cv::Point2d a, cv::Point2d b, int width, const cv::Scalar& colour) {
    const cv::Point pa = to_px(a - shift), pb = to_px(b - shift);
    cv::line(image, pa, pb, colour * gain, width, cv::LINE_8);
    cv::line(body, pa, pb, cv::Scalar(255), width, cv::LINE_8);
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
  if (params_.distractor != Distractor::none) {
    // The person's forearm reaches in from their side: lower left of the ball when it is
    // left of the wall's centre, lower right otherwise.
    const cv::Point2d elbow_of_person = ball_ + cv::Point2d(ball_.x < kViewCentre.x ? -110.0 : 110.0, 90.0);
    const cv::Point pa = to_px(elbow_of_person - shift), pb = to_px(ball_ - shift);
    cv::line(image, pa, pb, kPersonColour * gain, 22, cv::LINE_8);
    cv::line(other, pa, pb, cv::Scalar(255), 22, cv::LINE_8);
    cv::circle(image, pb, static_cast<int>(kBallRadius), kBallColour * gain, cv::FILLED, cv::LINE_8);
    cv::circle(other, pb, static_cast<int>(kBallRadius), cv::Scalar(255), cv::FILLED, cv::LINE_8);
    body.setTo(0, other);
  }

  if (add_noise && params_.noise_sigma > 0.0) {
    std::uniform_int_distribution<int> pick(0, kNoiseBank - 1);
    cv::add(image, noise_up_[static_cast<std::size_t>(pick(rng_))], image);
    cv::subtract(image, noise_down_[static_cast<std::size_t>(pick(rng_))], image);
  }
  return image;
}

}  // namespace sensorimotor::testbed
