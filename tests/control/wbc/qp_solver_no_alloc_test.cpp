// SPDX-License-Identifier: MIT
// Solve() of the WBC-sized solver (the instantiation in the strider::wbc library) makes no heap allocation after
// construction: counted by the allocation counter over thousands of cold, warm, infeasible and invalid solves.
#include <gtest/gtest.h>

#include "control/wbc/qp_solver_impl.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "tests/control/wbc/qp_no_alloc_common.hpp"

namespace strider::wbc {
namespace {

TEST(QpSolverNoAllocTest, WbcSizeSolvesDoNotAllocate) { test::ExpectNoAllocations<WbcQpSolver>(250); }

TEST(QpSolverNoAllocTest, CounterSeesAnAllocation) {
  // The guard itself must be able to fail: a dynamic Eigen matrix allocates.
  firmware::ScopedAllocCount count;
  Eigen::MatrixXd m(9, 9);
  m.setZero();
  EXPECT_GE(count.Stop(), 1u);
  EXPECT_EQ(m.sum(), 0.0);
}

}  // namespace
}  // namespace strider::wbc
