// SPDX-License-Identifier: MIT
// MpcWorker: the worker thread consumes the newest snapshot and publishes plans through the triple buffer; the
// synchronous mode gives the same plan as the solver itself.
#include "control/mpc/mpc_worker.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using core::Status;

MpcInput StandInput(double t) {
  const MpcConfig cfg = test::DeterministicConfig();
  MpcInput in;
  in.plan = test::MakeWalkPlan(4);
  in.state = test::StandingState(in.plan, cfg, t);
  return in;
}

TEST(MpcWorkerTest, ThreadPublishesPlansForSubmittedSnapshots) {
  MpcWorker worker;
  ASSERT_EQ(worker.Init(test::DeterministicConfig(), MpcWorkerOptions{}), Status::kOk);
  ASSERT_EQ(worker.Start(), Status::kOk);
  EXPECT_EQ(worker.plan().seq, 0u);
  std::uint64_t last_seq = 0;
  int fresh = 0;
  for (int n = 0; n < 6; ++n) {
    worker.Submit(StandInput(0.02 * n));
    // Wait (bounded) for a new plan: the RT side only ever polls.
    for (int w = 0; w < 2000 && !worker.UpdatePlan(); ++w) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const core::MpcPlan& p = worker.plan();
    EXPECT_GT(p.seq, last_seq);
    EXPECT_EQ(p.status, Status::kOk);
    if (p.seq > last_seq) ++fresh;
    last_seq = p.seq;
  }
  worker.Stop();
  EXPECT_EQ(fresh, 6);
  const MpcWorkerStats st = worker.stats();
  EXPECT_GE(st.solves, 6u);
  EXPECT_EQ(st.failures, 0u);
  EXPECT_EQ(st.exceptions, 0u);
  EXPECT_EQ(st.optimal + st.acceptable + st.capped + st.failures, st.published);  // every plan has one outcome
  EXPECT_EQ(st.capped, 0u);
  // Bad input: counted, nothing published.
  ASSERT_EQ(worker.Start(), Status::kOk);
  MpcInput bad = StandInput(0.2);
  bad.state.quat_WB.setZero();
  worker.Submit(bad);
  for (int w = 0; w < 2000 && worker.stats().invalid_inputs == 0; ++w)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  worker.Stop();
  EXPECT_EQ(worker.stats().invalid_inputs, 1u);
  EXPECT_FALSE(worker.UpdatePlan());
}

TEST(MpcWorkerTest, SynchronousModeMatchesTheSolver) {
  MpcWorkerOptions opt;
  opt.mode = MpcWorkerOptions::Mode::kSynchronous;
  MpcWorker worker;
  ASSERT_EQ(worker.Init(test::DeterministicConfig(), opt), Status::kOk);
  EXPECT_EQ(worker.Start(), Status::kInvalidInput);  // no thread in synchronous mode
  MpcSolver solver;
  ASSERT_EQ(solver.Init(test::DeterministicConfig()), Status::kOk);
  for (int n = 0; n < 3; ++n) {
    core::MpcPlan a, b;
    ASSERT_EQ(worker.SolveSync(StandInput(0.05 * n), &a), Status::kOk);
    ASSERT_EQ(solver.Solve(StandInput(0.05 * n), &b), Status::kOk);
    EXPECT_EQ(a.seq, b.seq);
    for (int k = 0; k < core::kMpcNodes; ++k) {  // deterministic: bit-identical
      EXPECT_EQ(a.node[static_cast<std::size_t>(k)].r, b.node[static_cast<std::size_t>(k)].r);
      EXPECT_EQ(a.node[static_cast<std::size_t>(k)].force[1][0], b.node[static_cast<std::size_t>(k)].force[1][0]);
    }
    EXPECT_TRUE(worker.UpdatePlan());
    EXPECT_EQ(worker.plan().seq, a.seq);
    EXPECT_EQ(worker.plan().outcome, b.outcome);
  }
  // A forced timeout: the fallback plan is published and counted as a failure, not as an outcome of a fresh plan.
  worker.solver().ForceTimeouts(1);
  core::MpcPlan fallback;
  EXPECT_EQ(worker.SolveSync(StandInput(0.15), &fallback), Status::kTimeout);
  EXPECT_EQ(fallback.outcome, core::MpcOutcome::kFailed);
  const MpcWorkerStats st = worker.stats();
  EXPECT_EQ(st.failures, 1u);
  EXPECT_EQ(st.optimal + st.acceptable + st.capped + st.failures, st.published);
}

}  // namespace
}  // namespace strider::mpc
