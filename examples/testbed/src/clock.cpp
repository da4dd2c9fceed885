#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/clock.hpp>

namespace sensorimotor::testbed {

DeterministicClock::DeterministicClock(double start) : now_(start) {
  check::finite(start, "DeterministicClock", "start");
}

void DeterministicClock::sleep_until(double t) {
  check::finite(t, "DeterministicClock::sleep_until", "t");
  if (t > now_) now_ = t;
}

void DeterministicClock::advance(double dt) {
  check::non_negative(dt, "DeterministicClock::advance", "dt");
  now_ += dt;
}

}  // namespace sensorimotor::testbed
