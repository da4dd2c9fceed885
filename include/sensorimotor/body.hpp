#pragma once
/// \file
/// body (a loop): body definition by visuomotor correlation (000 §III–IV): saliency →
/// correlation → log-polar blob → visuomotor memory, driven by babbling → PID → robot.

#include <sensorimotor/body/body_definition.hpp>
#include <sensorimotor/body/body_explorer.hpp>
#include <sensorimotor/body/fast_motion.hpp>
#include <sensorimotor/body/motor_pattern.hpp>
#include <sensorimotor/body/view_shift_estimator.hpp>
