// SPDX-License-Identifier: MIT
// The footstep planner as the programs run it (firmware/runtime/planner_runtime.hpp): lockstep's modelled thread
// (a reply is visible only L(work) after its solve started; a request waits while the modelled thread is busy, and
// a newer one replaces it) and the real-time planner thread (requests in, replies out through triple buffers).
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "firmware/runtime/planner_runtime.hpp"
#include "tests/control/footstep/footstep_test_scenes.hpp"

namespace strider::firmware {
namespace {

using locomotion::PlannerReply;
using locomotion::PlannerRequest;

PlannerRequest Request(std::uint64_t id, double t) {
  PlannerRequest r;
  r.id = id;
  r.walk_seq = 1;
  r.t = t;
  r.nominal = footstep::testing::PaperWalk(8);
  r.obstacles = footstep::testing::Obstacles({footstep::testing::Sphere(0, 0.8, 0.0, 0.3)});
  return r;
}

std::unique_ptr<PlannerSolver> Solver() {
  auto s = std::make_unique<PlannerSolver>();
  EXPECT_EQ(s->Init(footstep::FootstepConfig{}), core::Status::kOk);
  return s;
}

TEST(PlannerRuntimeTest, LockstepReplyIsVisibleOnlyAfterItsModelledLatency) {
  const auto solver = Solver();
  locomotion::PlannerLatencyModel model;  // the defaults the programs use
  LockstepPlannerClient client(*solver, model);
  client.Submit(Request(1, 1.0));
  ASSERT_EQ(client.counts().solves, 1u);  // the modelled thread was free: solved at once
  ASSERT_EQ(client.records().size(), 1u);
  const LockstepPlanRecord rec = client.records()[0];
  const double latency_s = model.fixed_us * 1e-6 + model.per_iteration_us * 1e-6 * rec.iterations +
                           model.per_inner_us * 1e-6 * rec.inner_iterations;
  EXPECT_DOUBLE_EQ(rec.modelled_us, latency_s * 1e6);
  EXPECT_GT(rec.iterations, 0);
  EXPECT_GT(client.TakeInlineUs(), 0.0);  // the solve ran in this thread
  EXPECT_EQ(client.TakeInlineUs(), 0.0);  // and was taken once
  // Not before t + L, at t + L exactly the reply of request 1.
  EXPECT_EQ(client.Latest(1.0).id, 0u);
  EXPECT_EQ(client.Latest(1.0 + 0.999 * latency_s).id, 0u);
  const PlannerReply& r = client.Latest(1.0 + latency_s);
  EXPECT_EQ(r.id, 1u);
  EXPECT_EQ(r.walk_seq, 1u);
  EXPECT_DOUBLE_EQ(r.t, 1.0);
  EXPECT_EQ(r.result.iterations, rec.iterations);
}

TEST(PlannerRuntimeTest, LockstepRequestsWaitWhileBusyAndTheNewestWins) {
  const auto solver = Solver();
  locomotion::PlannerLatencyModel slow;
  slow.fixed_us = 20000.0;  // 20 ms: later requests arrive while the first is "being solved"
  LockstepPlannerClient client(*solver, slow);
  client.Submit(Request(1, 0.0));
  const double l1 = client.records()[0].modelled_us * 1e-6;
  ASSERT_GT(l1, 0.02);
  client.Submit(Request(2, 0.005));  // busy: waits
  client.Submit(Request(3, 0.010));  // busy: replaces request 2
  EXPECT_EQ(client.counts().solves, 1u);
  EXPECT_EQ(client.counts().superseded, 1u);
  EXPECT_EQ(client.Latest(0.015).id, 0u);
  // At the first solve's end: its reply becomes visible, and the waiting request (3, never 2) starts.
  EXPECT_EQ(client.Latest(l1).id, 1u);
  ASSERT_EQ(client.counts().solves, 2u);
  EXPECT_DOUBLE_EQ(client.records()[1].t_request, 0.010);
  EXPECT_DOUBLE_EQ(client.records()[1].t_start, l1);
  const double l3 = client.records()[1].modelled_us * 1e-6;
  EXPECT_EQ(client.Latest(l1 + 0.5 * l3).id, 1u);
  EXPECT_EQ(client.Latest(l1 + l3).id, 3u);
  EXPECT_EQ(client.counts().solves, 2u);
}

TEST(PlannerRuntimeTest, LockstepReplyThatEndsInTheTickOfTheNextRequestIsNotLost) {
  // The next request arrives in the very tick the previous solve ends (Submit before Latest in that tick): the
  // finished reply is published, as the real thread published it before taking the new request.
  const auto solver = Solver();
  LockstepPlannerClient client(*solver, locomotion::PlannerLatencyModel{});
  client.Submit(Request(1, 0.0));
  const double l1 = client.records()[0].modelled_us * 1e-6;
  client.Submit(Request(2, l1));
  ASSERT_EQ(client.counts().solves, 2u);
  EXPECT_EQ(client.Latest(l1).id, 1u);
  const double l2 = client.records()[1].modelled_us * 1e-6;
  EXPECT_EQ(client.Latest(l1 + l2).id, 2u);
}

TEST(PlannerRuntimeTest, ThreadedClientSolvesInItsOwnThreadAndPublishesTheNewest) {
  const auto solver = Solver();
  ThreadedPlannerClient client(*solver);
  EXPECT_FALSE(client.solves_inline());
  EXPECT_EQ(client.Latest(0.0).id, 0u);
  client.Submit(Request(7, 0.5));
  // The planner thread answers within a bound far above a solve (tens of microseconds); polled, not slept on.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::uint64_t got = 0;
  while (got != 7 && std::chrono::steady_clock::now() < deadline) {
    got = client.Latest(0.5).id;
    std::this_thread::yield();
  }
  ASSERT_EQ(got, 7u);
  const PlannerReply& r = client.Latest(0.5);
  EXPECT_DOUBLE_EQ(r.t, 0.5);
  EXPECT_GT(r.result.iterations, 0);
  EXPECT_EQ(client.counts().solves, 1u);
  EXPECT_EQ(client.TakeInlineUs(), 0.0);  // nothing ran in the caller's thread
  client.Stop();
  client.Stop();  // idempotent
}

}  // namespace
}  // namespace strider::firmware
