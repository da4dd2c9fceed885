#pragma once
/// \file
/// egomotion: unified omnidirectional projection, image → sphere flow, the spherical motion
/// field and Bruss–Horn egomotion (003 §2, eq. 1–5), with Lucas–Kanade flow in the ring.

#include <sensorimotor/egomotion/egomotion_estimator.hpp>
#include <sensorimotor/egomotion/flow_tracker.hpp>
#include <sensorimotor/egomotion/spherical_flow.hpp>
#include <sensorimotor/egomotion/unified_camera.hpp>
