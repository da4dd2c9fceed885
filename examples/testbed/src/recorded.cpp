#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/recorded.hpp>

#include <algorithm>
#include <string>
#include <utility>

namespace sensorimotor::testbed {

RecordedCamera::RecordedCamera(std::vector<robot::Frame> frames) : frames_(std::move(frames)) {
  constexpr const char* fn = "RecordedCamera";
  if (frames_.empty()) check::fail(fn, "frames", "must hold at least one frame", "none");
  size_ = frames_.front().image.size();
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const std::string name = "frames[" + std::to_string(i) + "]";
    check::image_type_size(frames_[i].image, CV_8UC3, size_, fn, name + ".image");
    check::finite(frames_[i].stamp, fn, name + ".stamp");
    if (i > 0 && !(frames_[i].stamp > frames_[i - 1].stamp)) {
      check::fail(fn, name + ".stamp", "must be > the previous stamp " + check::to_text(frames_[i - 1].stamp),
                  check::to_text(frames_[i].stamp));
    }
  }
}

bool RecordedCamera::grab_into(robot::Frame& frame) {
  if (next_ == frames_.size()) return false;
  const robot::Frame& next = frames_[next_++];
  next.image.copyTo(frame.image);
  frame.stamp = next.stamp;
  return true;
}

RecordedJointGroup::RecordedJointGroup(const robot::Clock& clock, std::vector<JointSample> samples,
                                       Eigen::VectorXd lower, Eigen::VectorXd upper)
    : clock_(&clock), samples_(std::move(samples)), lower_(std::move(lower)), upper_(std::move(upper)) {
  constexpr const char* fn = "RecordedJointGroup";
  check::at_least(lower_.size(), 1, fn, "lower.size()");
  check::vector_size(upper_, lower_.size(), fn, "upper");
  check::finite(lower_, fn, "lower");
  check::finite(upper_, fn, "upper");
  for (Eigen::Index j = 0; j < lower_.size(); ++j) {
    if (!(lower_[j] < upper_[j])) {
      check::fail(fn, "lower[" + std::to_string(j) + "]", "must be < upper = " + check::to_text(upper_[j]),
                  check::to_text(lower_[j]));
    }
  }
  if (samples_.empty()) check::fail(fn, "samples", "must hold at least one sample", "none");
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const std::string name = "samples[" + std::to_string(i) + "]";
    check::vector_size(samples_[i].q, lower_.size(), fn, name + ".q");
    check::finite(samples_[i].q, fn, name + ".q");
    check::finite(samples_[i].t, fn, name + ".t");
    if (i > 0 && !(samples_[i].t > samples_[i - 1].t)) {
      check::fail(fn, name + ".t", "must be > the previous time " + check::to_text(samples_[i - 1].t),
                  check::to_text(samples_[i].t));
    }
  }
}

std::size_t RecordedJointGroup::segment() const {
  const double now = clock_->now();
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), now,
                                      [](double t, const JointSample& s) { return t < s.t; });
  return static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (after - samples_.begin()) - 1));
}

void RecordedJointGroup::read_positions(Eigen::VectorXd& q) const {
  const double now = clock_->now();
  if (now <= samples_.front().t) {
    q = samples_.front().q;
  } else if (now >= samples_.back().t) {
    q = samples_.back().q;
  } else {
    const std::size_t i = segment();
    const JointSample& a = samples_[i];
    const JointSample& b = samples_[i + 1];
    const double w = (now - a.t) / (b.t - a.t);
    q = (1.0 - w) * a.q + w * b.q;
  }
}

void RecordedJointGroup::read_velocities(Eigen::VectorXd& dq) const {
  const double now = clock_->now();
  if (now < samples_.front().t || now >= samples_.back().t) {
    dq.setZero(size());
    return;
  }
  const std::size_t i = segment();
  const JointSample& a = samples_[i];
  const JointSample& b = samples_[i + 1];
  dq = (b.q - a.q) / (b.t - a.t);
}

void RecordedJointGroup::command_positions(const Eigen::VectorXd& q) {
  check::vector_size(q, size(), "RecordedJointGroup::command_positions", "q");
  check::finite(q, "RecordedJointGroup::command_positions", "q");
  commands_.push_back({clock_->now(), JointCommand::Kind::position, q});
}

void RecordedJointGroup::command_velocities(const Eigen::VectorXd& dq) {
  check::vector_size(dq, size(), "RecordedJointGroup::command_velocities", "dq");
  check::finite(dq, "RecordedJointGroup::command_velocities", "dq");
  commands_.push_back({clock_->now(), JointCommand::Kind::velocity, dq});
}

}  // namespace sensorimotor::testbed
