// SPDX-License-Identifier: MIT
// Lockstep's stand-in for the MPC thread (firmware/runtime/mpc_runtime.hpp): a plan is visible only L(work) after
// its solve started, L from the solve's deterministic work (MpcLatencyModel); a snapshot submitted while the
// modelled thread is busy waits, a newer one replaces it, and the outcome classes and misses are counted.
#include <gtest/gtest.h>

#include "firmware/runtime/mpc_runtime.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::firmware {
namespace {

mpc::MpcInput Standing(const core::ContactPlan& plan, const mpc::MpcConfig& cfg, double t) {
  mpc::MpcInput in;
  in.plan = plan;
  in.state = mpc::test::StandingState(plan, cfg, t);
  return in;
}

TEST(MpcRuntimeTest, LockstepPlanIsVisibleOnlyAfterTheModelledLatencyOfItsWork) {
  const mpc::MpcConfig cfg = mpc::test::DeterministicConfig();
  mpc::MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), core::Status::kOk);
  locomotion::MpcLatencyModel model;  // the defaults the programs use
  LockstepMpcClient client(solver, model, cfg.dt);
  EXPECT_TRUE(client.solves_inline());
  const core::ContactPlan plan = mpc::test::MakeWalkPlan(4);
  client.Submit(Standing(plan, cfg, 1.0));
  ASSERT_EQ(client.solves(), 1u);
  ASSERT_EQ(client.records().size(), 1u);
  const LockstepSolveRecord rec = client.records()[0];
  EXPECT_DOUBLE_EQ(rec.modelled_ms, model.Ms(rec.work));
  EXPECT_GE(rec.modelled_ms, model.fixed_ms + model.per_iteration_ms * rec.work.iterations);
  EXPECT_GT(rec.work.iterations, 0);
  EXPECT_GT(client.TakeInlineUs(), 0.0);
  EXPECT_GT(client.TakeInlineCpuUs(), 0.0);
  const double l = rec.modelled_ms * 1e-3;
  EXPECT_EQ(client.Latest(1.0).seq, 0u);
  EXPECT_EQ(client.Latest(1.0 + 0.999 * l).seq, 0u);
  const core::MpcPlan& p = client.Latest(1.0 + l);
  EXPECT_GT(p.seq, 0u);
  EXPECT_DOUBLE_EQ(p.t0, 1.0);
  const locomotion::MpcOutcomeCounts c = client.outcomes();
  EXPECT_EQ(c.optimal + c.acceptable + c.capped + c.failed, 1u);
}

TEST(MpcRuntimeTest, LockstepSnapshotsWaitForTheModelledThreadAndTheNewestWins) {
  const mpc::MpcConfig cfg = mpc::test::DeterministicConfig();
  mpc::MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), core::Status::kOk);
  locomotion::MpcLatencyModel slow;
  slow.fixed_ms = 60.0;  // longer than the snapshots' spacing below
  LockstepMpcClient client(solver, slow, cfg.dt);
  const core::ContactPlan plan = mpc::test::MakeWalkPlan(4);
  client.Submit(Standing(plan, cfg, 0.0));
  const double l1 = client.records()[0].modelled_ms * 1e-3;
  client.Submit(Standing(plan, cfg, 0.020));  // busy: waits
  client.Submit(Standing(plan, cfg, 0.040));  // busy: replaces it
  EXPECT_EQ(client.solves(), 1u);
  EXPECT_EQ(client.outcomes().deferred, 2u);
  EXPECT_EQ(client.outcomes().superseded, 1u);
  const std::uint64_t first = client.Latest(l1).seq;  // the first plan, and the waiting snapshot starts
  EXPECT_GT(first, 0u);
  ASSERT_EQ(client.solves(), 2u);
  EXPECT_DOUBLE_EQ(client.records()[1].t_snapshot, 0.040);
  EXPECT_DOUBLE_EQ(client.records()[1].t_start, l1);
  const double l2 = client.records()[1].modelled_ms * 1e-3;
  EXPECT_EQ(client.Latest(l1 + 0.5 * l2).seq, first);
  const core::MpcPlan& second = client.Latest(l1 + l2);
  EXPECT_GT(second.seq, first);
  EXPECT_DOUBLE_EQ(second.t0, 0.040);
}

}  // namespace
}  // namespace strider::firmware
