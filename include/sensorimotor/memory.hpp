#pragma once
/// \file
/// memory: the visuomotor memory of 000 §III-D–E — a ring of records with body attraction
/// (recall an arm posture from a head command, eq. 15-17), body anticipation (predict where
/// and how the body appears for a command, eq. 18-20), and save/load.

#include <sensorimotor/memory/visuomotor_memory.hpp>
