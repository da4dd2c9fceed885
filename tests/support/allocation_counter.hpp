#pragma once
// Counts every heap allocation (malloc and its relatives, which operator new, Eigen and
// OpenCV all use) in the test binaries that tests/CMakeLists.txt lists, so a test can prove
// that a hot path allocates nothing. The replacement lives in allocation_counter.cpp.

#include <cstddef>

namespace sensorimotor::test {

// Number of heap allocations since the program started.
std::size_t allocation_count();

}  // namespace sensorimotor::test
