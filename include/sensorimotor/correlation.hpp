#pragma once
/// \file
/// correlation: the visuomotor correlation C(t) of 000 eq. (12)-(14), a sliding Pearson
/// correlation of two scalar signals, O(1) per sample and free of drift.

#include <sensorimotor/correlation/sliding_pearson.hpp>
