#pragma once
/// \file
/// approach: the walking approach of 002 §3–5 — ego-cylinder localisation ζ from a face's
/// trapezoid, the approach error (eq. 2), constant-velocity anticipation, the walk law with its
/// holonomic blend (eq. 3), the look-at law (eq. 4), a colour-blob detector, the deliberation
/// rule with a help callback, and ApproachLoop through the robot interfaces.

#include <sensorimotor/approach/approach_loop.hpp>
#include <sensorimotor/approach/colour_blobs.hpp>
#include <sensorimotor/approach/control.hpp>
#include <sensorimotor/approach/deliberation.hpp>
#include <sensorimotor/approach/ego.hpp>
#include <sensorimotor/approach/face_localiser.hpp>
