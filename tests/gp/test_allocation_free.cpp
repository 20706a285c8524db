// Checks the "allocation-free queries" promise of PosePrior by interposing malloc in this
// test executable (glibc's __libc_malloc does the real work) and counting calls while a flag
// is set. Eigen allocates through malloc, so every heap allocation is seen. Not built in a
// sanitizer build (tests/CMakeLists.txt): AddressSanitizer replaces malloc itself.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "gp/gp_test_data.h"
#include "priortrack/gp/dynamics_prior.h"
#include "priortrack/gp/pose_prior.h"

extern "C" void* __libc_malloc(std::size_t size);
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

namespace priortrack::gp {
namespace {

TEST(AllocationFree, PosePriorQueriesWithWorkspaceDoNotAllocate) {
  const Eigen::MatrixXd X = testdata::uniform(40, 3, 3, -1, 1);
  const Eigen::MatrixXd Y = testdata::uniform(40, 20, 4, -1, 1);
  const PosePrior prior(X, Y, Eigen::VectorXd::Zero(20), Eigen::VectorXd::Ones(20), RbfKernel{1, 1, 100});
  PosePrior::Workspace ws(prior);
  Eigen::VectorXd y(20), J_var(3), J_L_x(3), J_L_y(20), r(20), J_r_y(20), J_V(3);
  Eigen::MatrixXd J_mean(20, 3), J_r_x(20, 3);
  const Eigen::Vector3d x(0.1, -0.2, 0.3);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(20, 0.1);
  double sink = 0;
  // Sanity check that the counter works at all.
  g_allocations = 0;
  g_counting = true;
  void* p = std::malloc(64);
  g_counting = false;
  std::free(p);
  ASSERT_EQ(g_allocations.load(), 1) << "malloc interposition is not active";

  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i) {
    sink += prior.predict(x, ws, y, &J_mean, &J_var);
    prior.mean(x, ws, y, &J_mean);
    sink += prior.variance(x, ws, &J_var);
    sink += prior.neg_log_likelihood(x, target, ws, &J_L_x, &J_L_y);
    prior.whitened_residual(x, target, ws, r, &J_r_x, &J_r_y);
    sink += prior.latent_term(x, ws, &J_V);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "heap allocations during 600 pose-prior queries";
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(AllocationFree, DynamicsQueriesWithWorkspaceDoNotAllocate) {
  const Eigen::MatrixXd X = testdata::uniform(30, 3, 5, -1, 1);
  const DynamicsPrior dyn(X.topRows(29), X.bottomRows(29), LinearRbfKernel{1, 1, 0.5, 100});
  DynamicsPrior::Workspace ws(dyn);
  Eigen::VectorXd next(3), J_var(3);
  Eigen::MatrixXd J_mean(3, 3);
  const Eigen::Vector3d x(0.2, 0.1, -0.3);
  double sink = 0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i) {
    sink += dyn.predict(x, ws, next, &J_mean, &J_var);
    dyn.mean(x, ws, next, &J_mean);
    sink += dyn.variance(x, ws, &J_var);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "heap allocations during 300 dynamics queries";
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace priortrack::gp
