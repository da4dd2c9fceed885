// Replacement of the global operator new/delete that counts allocations (test binary only).
#include "allocation_counter.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <new>

namespace {

std::size_t g_allocations = 0;  // test instrumentation only; the library holds no globals

void* counted_allocate(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return counted_allocate(size); }
void* operator new[](std::size_t size) { return counted_allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace sensorimotor::test {
std::size_t allocation_count() { return g_allocations; }
}  // namespace sensorimotor::test

TEST(AllocationCounter, CountsOperatorNew) {
  const std::size_t before = sensorimotor::test::allocation_count();
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(sensorimotor::test::allocation_count(), before + 1);
  EXPECT_EQ(*p, 3);
}
