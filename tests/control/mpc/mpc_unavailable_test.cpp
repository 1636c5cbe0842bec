// SPDX-License-Identifier: MIT
// The build without Ipopt: MpcSolver reports kUnavailable and never touches the plan (compiled from
// mpc_unavailable.cpp here, whatever STRIDER_WITH_IPOPT says).
#include <gtest/gtest.h>

#include "control/mpc/mpc_solver.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

TEST(MpcUnavailableTest, EveryCallReportsUnavailable) {
  MpcSolver solver;
  EXPECT_EQ(solver.Init(test::DeterministicConfig()), core::Status::kUnavailable);
  MpcInput in;
  in.plan = test::MakeWalkPlan(2);
  in.state = test::StandingState(in.plan, test::DeterministicConfig());
  core::MpcPlan out;
  EXPECT_EQ(solver.Solve(in, &out), core::Status::kUnavailable);
  EXPECT_EQ(out.seq, 0u);
  EXPECT_EQ(solver.stats().calls, 1u);
}

}  // namespace
}  // namespace strider::mpc
