// Counts every heap allocation of the test binary it is linked into (tests/CMakeLists.txt
// lists them), so that a test can prove a hot path allocates nothing.
//
// Under AddressSanitizer through its malloc hook; otherwise by replacing malloc, calloc,
// realloc, posix_memalign, aligned_alloc and memalign (glibc supports replacing them; ours
// forward to __libc_*). operator new, Eigen's storage and OpenCV's cv::fastMalloc (which
// uses posix_memalign) all end in one of these, so a cv::Mat or VectorXd made in a hot path
// is seen.
#include "allocation_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <memory>
#include <vector>

namespace {
std::atomic<std::size_t> g_allocations{0};  // test instrumentation only; the library holds no globals
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define SM_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SM_TEST_ASAN 1
#endif
#endif

#if defined(SM_TEST_ASAN)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_malloc(const volatile void*, std::size_t) { ++g_allocations; }
void ignore_free(const volatile void*) {}
bool install() {
  static const bool installed = __sanitizer_install_malloc_and_free_hooks(count_malloc, ignore_free) != 0;
  return installed;
}
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++g_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++g_allocations;
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  ++g_allocations;
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  ++g_allocations;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
namespace {
bool install() { return true; }
}  // namespace
#endif

namespace sensorimotor::test {
std::size_t allocation_count() {
  if (!install()) ADD_FAILURE() << "the allocation counter could not be installed";
  return g_allocations.load();
}
}  // namespace sensorimotor::test

// The counter must see each way a hot path could allocate, or a zero proves nothing.
TEST(AllocationCounter, SeesOperatorNewEigenAndOpenCv) {
  using sensorimotor::test::allocation_count;
  std::size_t before = allocation_count();
  auto p = std::make_unique<int>(3);
  EXPECT_GE(allocation_count(), before + 1) << "operator new";
  before = allocation_count();
  Eigen::VectorXd v = Eigen::VectorXd::Ones(64);
  EXPECT_GE(allocation_count(), before + 1) << "Eigen dynamic storage";
  before = allocation_count();
  cv::Mat m(32, 32, CV_8UC3, cv::Scalar::all(1));
  EXPECT_GE(allocation_count(), before + 1) << "cv::Mat (cv::fastMalloc)";
  before = allocation_count();
  std::vector<double> w(8, 1.0);
  EXPECT_GE(allocation_count(), before + 1) << "std::vector";
  EXPECT_EQ(*p + v.sum() + m.at<cv::Vec3b>(3, 3)[0] + w[7], 69.0);
}
