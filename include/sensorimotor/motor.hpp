#pragma once
/// \file
/// motor: motor generation of 000 §III-C — the PID velocity command of eq. (9)-(10), biased
/// motor babbling of eq. (11) with the global/local modes of §IV-C, and the normalised joint
/// range of §IV-A.

#include <sensorimotor/motor/biased_babbling.hpp>
#include <sensorimotor/motor/joint_range.hpp>
#include <sensorimotor/motor/pid_controller.hpp>
