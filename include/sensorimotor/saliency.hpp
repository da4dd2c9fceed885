#pragma once
/// \file
/// saliency: frame-difference motion saliency of 000 §III-A (eq. 1–3) — unweighted grey,
/// absolute difference, optical mass, centre of mass, hold-previous, velocity — plus tracked
/// moving regions.

#include <sensorimotor/saliency/motion_kernel.hpp>
#include <sensorimotor/saliency/motion_saliency.hpp>
