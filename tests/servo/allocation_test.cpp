// A 7-DOF step of ViewController (and a TaskSolver solve) allocates nothing after the first.
//
// Every heap allocation of the process is counted: under AddressSanitizer through its
// malloc hook, otherwise by replacing malloc/calloc/realloc (glibc supports replacing them;
// ours forward to __libc_*). Eigen's dynamic storage and operator new both end in malloc, so
// a VectorXd temporary in the hot path would be seen. The replacement lives in this test
// binary only.
#include <sensorimotor/servo/view_controller.hpp>
#include <sensorimotor/testbed/arm7.hpp>

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define SM_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SM_TEST_ASAN 1
#endif
#endif

namespace {
std::size_t g_allocations = 0;  // test instrumentation, not library state
}  // namespace

#if defined(SM_TEST_ASAN)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_malloc(const volatile void*, std::size_t) { ++g_allocations; }
void ignore_free(const volatile void*) {}
bool install_counter() {
  static const bool installed = __sanitizer_install_malloc_and_free_hooks(count_malloc, ignore_free) != 0;
  return installed;
}
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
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
void free(void* p) { __libc_free(p); }
}
namespace {
bool install_counter() { return true; }
}  // namespace
#endif

namespace servo = sensorimotor::servo;
namespace tb = sensorimotor::testbed;

TEST(Allocation, CounterSeesEigenAndOperatorNew) {
  ASSERT_TRUE(install_counter());
  const std::size_t before = g_allocations;
  Eigen::VectorXd v(64);
  v.setOnes();
  auto* boxed = new std::vector<double>(8, 1.0);
  const double sum = v.sum() + (*boxed)[3];
  delete boxed;
  EXPECT_EQ(sum, 65.0);
  EXPECT_GE(g_allocations - before, 3U);
}

TEST(Allocation, SevenDofStepAllocatesNothing) {
  ASSERT_TRUE(install_counter());
  const tb::Arm7 arm;
  Eigen::VectorXd q = arm.home();
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  // Inputs prepared outside the counted region, as a robot's drivers would hand them over.
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = arm.jacobian(q);
  servo::ViewObservation o;
  o.A = arm.camera().calibration();
  o.p = arm.position(q);
  o.uv = *arm.camera().project(o.p);
  o.size = *arm.ball_image_size(q);
  servo::ViewGoal goal;
  goal.uv = arm.camera().principal_point();
  goal.depth = 100.0;
  goal.s_u = 0.2;
  goal.s_v = 0.02;

  for (servo::ViewTask task :
       {servo::ViewTask::centre, servo::ViewTask::depth_rotation, servo::ViewTask::depth_rotation_ray_fixed}) {
    for (servo::DepthLaw law : {servo::DepthLaw::size, servo::DepthLaw::distance}) {
      servo::ViewController::Params p;
      p.task = task;
      p.depth_law = law;
      p.solver.damping_band = 0.05;
      p.solver.max_damping = 0.05;
      servo::ViewController controller(p, lo, hi);
      (void)controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q);  // first step
      const std::size_t before = g_allocations;
      double checksum = 0.0;
      for (int k = 0; k < 100; ++k) {
        o.uv.x() += 0.01;
        const servo::ViewCommand& cmd = controller.step(o, goal, J.topRows<3>(), J.bottomRows<3>(), q);
        checksum += cmd.dq[0];
      }
      EXPECT_EQ(g_allocations - before, 0U) << "task " << static_cast<int>(task) << " law " << static_cast<int>(law);
      EXPECT_TRUE(std::isfinite(checksum));
    }
  }

  servo::TaskSolver solver;
  const Eigen::MatrixXd Jt = J.topRows<5>();
  const Eigen::VectorXd e = Eigen::VectorXd::Ones(5), z = Eigen::VectorXd::Ones(7);
  (void)solver.solve(Jt, e, z);
  const std::size_t before = g_allocations;
  for (int k = 0; k < 100; ++k) (void)solver.solve(Jt, e, z);
  EXPECT_EQ(g_allocations - before, 0U);
}
