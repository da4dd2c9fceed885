#pragma once
/// \file
/// Library version (kept equal to project(VERSION) in CMakeLists.txt; a test checks it).

#define SENSORIMOTOR_VERSION_MAJOR 0
#define SENSORIMOTOR_VERSION_MINOR 1
#define SENSORIMOTOR_VERSION_PATCH 0

namespace sensorimotor {

/// "major.minor.patch"
inline constexpr const char* version_string = "0.1.0";

}  // namespace sensorimotor
