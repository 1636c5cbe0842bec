// SPDX-License-Identifier: MIT
// The QP solver instantiated in this file (not linked against strider::wbc, so nothing else compiles Eigen
// differently) with Eigen's runtime malloc guard and every eigen_assert (index and size checks) live in a release
// build: a violation aborts with a message (the test process dies, so the test fails).
#include <cstdio>
#include <cstdlib>

#define eigen_assert(x)                                      \
  do {                                                       \
    if (!(x)) {                                              \
      std::fprintf(stderr, "eigen_assert failed: %s\n", #x); \
      std::abort();                                          \
    }                                                        \
  } while (false)
#define EIGEN_RUNTIME_NO_MALLOC

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "tests/control/wbc/qp_no_alloc_common.hpp"

namespace strider::wbc {
namespace {

TEST(QpSolverEigenGuardTest, SolvesPassEigensMallocGuardAndAsserts) {
  test::ExpectNoAllocations<QpSolver<56, 20, 104>>(40);
}

TEST(QpSolverEigenGuardTest, GuardCatchesAForbiddenAllocation) {
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(3, 3);  // a heap allocation while forbidden
        m.setZero();
      },
      "eigen_assert failed");
}

}  // namespace
}  // namespace strider::wbc
