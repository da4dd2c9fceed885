#pragma once
/// \file
/// testbed: deterministic implementations of the robot interfaces over synthetic worlds,
/// for tests, examples and benchmarks. Not installed; modules never include it.

#include <sensorimotor/testbed/arm_world.hpp>
#include <sensorimotor/testbed/arm7.hpp>
#include <sensorimotor/testbed/can_table.hpp>
#include <sensorimotor/testbed/clock.hpp>
#include <sensorimotor/testbed/moving_shapes.hpp>
#include <sensorimotor/testbed/object_world.hpp>
#include <sensorimotor/testbed/omni_arena.hpp>
#include <sensorimotor/testbed/plot.hpp>
#include <sensorimotor/testbed/recorded.hpp>
#include <sensorimotor/testbed/seeds.hpp>
#include <sensorimotor/testbed/texture.hpp>
