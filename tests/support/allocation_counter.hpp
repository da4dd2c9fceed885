#pragma once
// Counts calls of the global operator new in this test binary (the replacement lives in
// allocation_counter.cpp, compiled into the binaries that tests/CMakeLists.txt lists), so a
// test can prove that a hot path allocates nothing.

#include <cstddef>

namespace sensorimotor::test {

// Number of operator new calls since the program started.
std::size_t allocation_count();

}  // namespace sensorimotor::test
