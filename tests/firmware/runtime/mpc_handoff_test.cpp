// SPDX-License-Identifier: MIT
// The MPC -> RT hand-off with both threads live: the RT side submits a new snapshot on every poll (so unread
// snapshots are replaced while the worker solves) and takes plans as they come; every plan it sees must be a
// complete, newer plan solved from one of its snapshots. Run under ThreadSanitizer in build-tsan (label `threads`).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "control/mpc/mpc_worker.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using core::Status;

constexpr double kTickS = 1e-3;  // one RT tick per poll

MpcInput Snapshot(std::uint64_t tick) {
  const MpcConfig cfg = test::DeterministicConfig();
  MpcInput in;
  in.plan = test::MakeWalkPlan(4);
  in.state = test::StandingState(in.plan, cfg, static_cast<double>(tick) * kTickS);
  return in;
}

bool AllFinite(const core::MpcPlan& p) {
  for (const core::MpcNode& n : p.node) {
    if (!n.r.allFinite() || !n.rd.allFinite() || !n.quat.allFinite() || !n.w.allFinite()) return false;
    for (const auto& foot : n.force)
      for (const core::Vec3& f : foot)
        if (!f.allFinite()) return false;
  }
  return true;
}

TEST(MpcHandoffTest, RtSideSeesOnlyCompleteNewerPlansFromItsOwnSnapshots) {
  constexpr int kPlans = 6;
  MpcWorker worker;
  ASSERT_EQ(worker.Init(test::DeterministicConfig(), MpcWorkerOptions{}), Status::kOk);
  ASSERT_EQ(worker.Start(), Status::kOk);

  // Snapshots are prepared before the loop (the RT side does not build plans).
  const MpcInput base = Snapshot(0);
  std::uint64_t tick = 0, last_seq = 0;
  double last_t0 = -1.0;
  int plans = 0, not_newer = 0, not_ours = 0, t0_backwards = 0, non_finite = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(600);  // a hang, not a timing bound
  while (plans < kPlans && std::chrono::steady_clock::now() < give_up) {
    ++tick;
    MpcInput in = base;
    in.state.t = static_cast<double>(tick) * kTickS;
    worker.Submit(in);
    if (!worker.UpdatePlan()) {
      std::this_thread::yield();
      continue;
    }
    const core::MpcPlan& p = worker.plan();
    ++plans;
    if (p.seq <= last_seq) ++not_newer;
    // t0 is the time of the snapshot the solve started from: a tick we submitted, at or before now.
    const double k = p.t0 / kTickS;
    if (std::abs(k - std::round(k)) > 1e-6 || p.t0 > in.state.t || p.t0 <= 0.0) ++not_ours;
    if (p.t0 < last_t0) ++t0_backwards;
    if (!AllFinite(p)) ++non_finite;
    last_seq = p.seq;
    last_t0 = p.t0;
  }
  worker.Stop();
  const MpcWorkerStats st = worker.stats();
  std::printf("mpc hand-off: %d plans over %llu RT polls; worker solves %llu, failures %llu\n", plans,
              static_cast<unsigned long long>(tick), static_cast<unsigned long long>(st.solves),
              static_cast<unsigned long long>(st.failures));
  ASSERT_EQ(plans, kPlans) << "the worker stopped publishing";
  EXPECT_EQ(not_newer, 0);
  EXPECT_EQ(not_ours, 0);
  EXPECT_EQ(t0_backwards, 0);
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(st.exceptions, 0U);
  // Many snapshots per solve: the worker consumed far fewer than were submitted (unread ones were replaced).
  EXPECT_LT(st.solves, tick);
}

}  // namespace
}  // namespace strider::mpc
