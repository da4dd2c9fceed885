#pragma once
/// \file
/// core: the library's exception type, input validation and small shared kernels.

#include <sensorimotor/core/error.hpp>
#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/core/version.hpp>
