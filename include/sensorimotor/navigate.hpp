#pragma once
/// \file
/// navigate: the loop of 003 §3-4 — build a topological map while following a demonstrator
/// (egomotion → motor words → map builder), then navigate it word by word through the robot's
/// camera and base.

#include <sensorimotor/navigate/map_image.hpp>
#include <sensorimotor/navigate/mapper.hpp>
#include <sensorimotor/navigate/navigator.hpp>
