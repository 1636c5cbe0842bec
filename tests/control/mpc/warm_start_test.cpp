// SPDX-License-Identifier: MIT
// Receding-horizon shift of the primal-dual iterate and its adaptation to the new schedule.
#include "control/mpc/warm_start.hpp"

#include <gtest/gtest.h>

#include <random>

#include "control/mpc/contact_schedule.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using P = SrbdProblem;

Iterate RandomIterate(unsigned seed) {
  Iterate it;
  it.Resize();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& v : it.x) v = u(rng);
  for (auto& v : it.z_l) v = u(rng);
  for (auto& v : it.z_u) v = u(rng);
  for (auto& v : it.lam) v = u(rng);
  for (int k = 0; k <= P::kN; ++k) {  // unit quaternions
    Eigen::Map<Eigen::Vector4d> q(it.x.data() + P::X(k) + P::kQ);
    q = Eigen::Vector4d(0.05 * k, 0.0, 0.1, 1.0).normalized();
  }
  return it;
}

TEST(WarmStartTest, WholeNodeShiftMovesEverythingByThatMany) {
  const Iterate prev = RandomIterate(1);
  Iterate out = RandomIterate(2);
  ShiftIterate(prev, 3.0, 0.075, &out);
  for (int k = 0; k + 3 <= P::kN; ++k) {
    for (int c = 0; c < P::kNx; ++c)
      EXPECT_NEAR(out.x[static_cast<std::size_t>(P::X(k) + c)], prev.x[static_cast<std::size_t>(P::X(k + 3) + c)],
                  1e-12);
    if (k + 3 < P::kN) {
      for (int c = 0; c < P::kNu; ++c) {
        EXPECT_EQ(out.x[static_cast<std::size_t>(P::U(k) + c)], prev.x[static_cast<std::size_t>(P::U(k + 3) + c)]);
        EXPECT_EQ(out.z_l[static_cast<std::size_t>(P::U(k) + c)], prev.z_l[static_cast<std::size_t>(P::U(k + 3) + c)]);
      }
      for (int r = 0; r < P::kNx; ++r)
        EXPECT_EQ(out.lam[static_cast<std::size_t>(P::kNx * k + r)],
                  prev.lam[static_cast<std::size_t>(P::kNx * (k + 3) + r)]);
    }
  }
  // Past the end: the CoM extrapolates with the last velocity, the rest holds; the last inputs repeat.
  const double* last = prev.x.data() + P::X(P::kN);
  const double* ext = out.x.data() + P::X(P::kN);
  EXPECT_NEAR(ext[P::kR], last[P::kR] + 3 * 0.075 * last[P::kV], 1e-12);
  EXPECT_NEAR(ext[P::kW], last[P::kW], 1e-12);
  EXPECT_EQ(out.x[static_cast<std::size_t>(P::U(P::kN - 1))], prev.x[static_cast<std::size_t>(P::U(P::kN - 1))]);
}

TEST(WarmStartTest, ShiftCarriesTheStanceFlagsOfTheIntervalHoldingTheMidTime) {
  Iterate prev = RandomIterate(4);
  for (int k = 0; k < P::kN; ++k) prev.stance[static_cast<std::size_t>(k)] = {k % 3 == 0, k % 2 == 0};
  Iterate out = prev;
  ShiftIterate(prev, 1.6, 0.075, &out);  // new interval k's mid-time lies in old interval k + 2 (k + 1.6 + 0.5)
  for (int k = 0; k + 2 < P::kN; ++k)
    EXPECT_EQ(out.stance[static_cast<std::size_t>(k)], prev.stance[static_cast<std::size_t>(k + 2)]) << k;
  EXPECT_EQ(out.stance[P::kN - 1], prev.stance[P::kN - 1]);  // past the end: the last interval's
}

TEST(WarmStartTest, FractionalShiftInterpolatesNodesAndKeepsQuaternionsUnit) {
  const Iterate prev = RandomIterate(3);
  Iterate out = prev;
  ShiftIterate(prev, 0.4, 0.075, &out);
  for (int k = 0; k < P::kN; ++k) {
    const double a = prev.x[static_cast<std::size_t>(P::X(k) + P::kV)];
    const double b = prev.x[static_cast<std::size_t>(P::X(k + 1) + P::kV)];
    EXPECT_NEAR(out.x[static_cast<std::size_t>(P::X(k) + P::kV)], 0.6 * a + 0.4 * b, 1e-12);
    const Eigen::Map<const Eigen::Vector4d> q(out.x.data() + P::X(k) + P::kQ);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  }
}

TEST(WarmStartTest, AdaptSeedsNewContactsAndFixesNodeZero) {
  const MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  P::Params params;
  SrbdState s = test::StandingState(plan, cfg, 0.3);
  s.quat_WB = -s.quat_WB;  // the same rotation in the other hemisphere
  ASSERT_EQ(BuildSchedule(plan, s, cfg, &params), core::Status::kOk);
  for (int c = 0; c < 4; ++c) params.x0[static_cast<std::size_t>(P::kQ + c)] = s.quat_WB[c];
  for (int a = 0; a < 3; ++a) params.x0[static_cast<std::size_t>(P::kR + a)] = s.r[a];
  Iterate it;
  it.Resize();
  ColdIterate(params, cfg, &it);
  for (int k = 0; k <= P::kN; ++k) it.x[static_cast<std::size_t>(P::X(k) + P::kQ + 3)] = 1.0;  // previous: +w
  for (int l = 0; l < P::kNu; ++l) it.x[static_cast<std::size_t>(P::U(11) + l)] = 0.0;  // L1 lands here: no force yet
  AdaptIterate(cfg, 1e-3, &params, &it);
  EXPECT_DOUBLE_EQ(params.x0[P::kQ + 3], 1.0);  // flipped to the iterate's hemisphere
  EXPECT_DOUBLE_EQ(it.x[P::kQ + 3], 1.0);
  ASSERT_TRUE(params.interval[11].stance[0] && params.interval[11].stance[1]);
  const double share = cfg.mass * cfg.gravity / (2 * P::kLamPerFoot);
  for (int l = 0; l < P::kNu; ++l) {
    EXPECT_DOUBLE_EQ(it.x[static_cast<std::size_t>(P::U(11) + l)], share);
    EXPECT_DOUBLE_EQ(it.z_l[static_cast<std::size_t>(P::U(11) + l)], 1e-3 / share);
  }
  // A swinging foot carries nothing.
  ASSERT_FALSE(params.interval[5].stance[0]);
  for (int l = 0; l < P::kLamPerFoot; ++l) EXPECT_EQ(it.x[static_cast<std::size_t>(P::U(5) + l)], 0.0);
  // Fixed footholds take their measured values.
  EXPECT_EQ(it.x[static_cast<std::size_t>(P::F(0))], params.slot[0].value.x());
  // The iterate now belongs to this schedule.
  for (int k = 0; k < P::kN; ++k) EXPECT_EQ(it.stance[static_cast<std::size_t>(k)], params.interval[static_cast<std::size_t>(k)].stance);
}

TEST(WarmStartTest, AdaptKeepsAFootTheSolutionUnloadedAndSeedsOnlyAFootEnteringStance) {
  const MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  P::Params params;
  const SrbdState s = test::StandingState(plan, cfg, 0.3);
  ASSERT_EQ(BuildSchedule(plan, s, cfg, &params), core::Status::kOk);
  Iterate it;
  it.Resize();
  ColdIterate(params, cfg, &it);
  AdaptIterate(cfg, 1e-3, &params, &it);  // `it` is now a solution-like iterate of this schedule
  ASSERT_TRUE(params.interval[11].stance[0] && params.interval[11].stance[1]);
  const double share = cfg.mass * cfg.gravity / (2 * P::kLamPerFoot);
  // The solution unloaded the left foot at interval 11 (e.g. it just landed) and put its weight on the right one.
  for (int l = 0; l < P::kLamPerFoot; ++l) {
    it.x[static_cast<std::size_t>(P::U(11) + l)] = 1e-3;
    it.x[static_cast<std::size_t>(P::U(11) + P::kLamPerFoot + l)] = 2 * share;
  }
  // The right foot enters stance at interval 5 (it swung in the iterate's schedule).
  ASSERT_TRUE(params.interval[5].stance[1]);
  it.stance[5][1] = false;
  for (int l = 0; l < P::kLamPerFoot; ++l) it.x[static_cast<std::size_t>(P::U(5) + P::kLamPerFoot + l)] = 0.0;
  AdaptIterate(cfg, 1e-3, &params, &it);
  for (int l = 0; l < P::kLamPerFoot; ++l) {
    EXPECT_DOUBLE_EQ(it.x[static_cast<std::size_t>(P::U(11) + l)], 1e-3);  // kept, not re-seeded
    EXPECT_DOUBLE_EQ(it.x[static_cast<std::size_t>(P::U(11) + P::kLamPerFoot + l)], 2 * share);
  }
  // Interval 5 is single stance on the right foot: a full share, then scaled to the interval's normal force.
  double normal = 0.0;
  for (int l = 0; l < P::kNu; ++l) normal += it.x[static_cast<std::size_t>(P::U(5) + l)];
  EXPECT_GT(it.x[static_cast<std::size_t>(P::U(5) + P::kLamPerFoot)], 0.0);
  EXPECT_NEAR(normal, cfg.mass * cfg.gravity, 1e-9 * cfg.mass * cfg.gravity);
  EXPECT_TRUE(it.stance[5][1]);
}

}  // namespace
}  // namespace strider::mpc
