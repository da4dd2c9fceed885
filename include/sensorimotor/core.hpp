#pragma once
/// \file
/// core: the library's exception type, input validation, DeepMat and small shared kernels.

#include <sensorimotor/core/deep_mat.hpp>
#include <sensorimotor/core/error.hpp>
#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/core/version.hpp>
