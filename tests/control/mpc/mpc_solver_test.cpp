// SPDX-License-Identifier: MIT
// MpcSolver on Ipopt: Ipopt's own derivative checker, the standing and walking solutions, warm starts, bad input that
// never reaches Ipopt, the work counters, the outcome classes, the budgets and the failure policy (previous plan kept
// shifted, cold start after K failures).
#include "control/mpc/mpc_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "control/mpc/plan_interpolation.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using core::Status;

core::ContactPlan StandPlan() {
  core::ContactPlan plan = test::MakeWalkPlan(0);
  plan.count = 2;  // the initial stance only, forever
  plan.contact[0].t_liftoff = plan.contact[1].t_liftoff = std::numeric_limits<double>::infinity();
  return plan;
}

MpcInput Input(const core::ContactPlan& plan, const SrbdState& s) {
  MpcInput in;
  in.plan = plan;
  in.state = s;
  return in;
}

// The state the plan predicts at time t (a perfect plant).
SrbdState Predicted(const core::MpcPlan& plan, double t) {
  PlanSample at;
  EXPECT_EQ(InterpolatePlan(plan, t, ForceInterpolation::kZeroOrderHold, &at), Status::kOk);
  SrbdState s;
  s.t = t;
  s.r = at.r;
  s.rd = at.rd;
  s.quat_WB = at.quat_WB;
  s.w_W = at.w_W;
  s.p_foot = at.p_foot;
  s.pd_foot = at.pd_foot;
  return s;
}

// A cold solve, then `n` receding-horizon solves every 75 ms on the plan's prediction, pushed (+0.3 m/s forward) at
// the fourth. The solver's work of every solve, in order.
std::vector<core::MpcSolveWork> PushedSequence(MpcSolver* solver, int n) {
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  SrbdState s = test::StandingState(plan, solver->config());
  core::MpcPlan out;
  std::vector<core::MpcSolveWork> work;
  for (int i = 0; i <= n; ++i) {
    if (i > 0) s = Predicted(out, 0.075 * i);
    if (i == 4) s.rd.x() += 0.3;
    EXPECT_EQ(solver->Solve(Input(plan, s), &out), Status::kOk) << "solve " << i;
    EXPECT_EQ(out.iterations, out.work.iterations);
    EXPECT_EQ(out.work.factorizations, solver->stats().last_work.factorizations);
    work.push_back(out.work);
  }
  return work;
}

TEST(MpcSolverTest, StandingSolutionCarriesTheWeightAndHoldsTheHeight) {
  const MpcConfig cfg = test::DeterministicConfig();
  MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), Status::kOk);
  const core::ContactPlan plan = StandPlan();
  core::MpcPlan out;
  ASSERT_EQ(solver.Solve(Input(plan, test::StandingState(plan, cfg)), &out), Status::kOk);
  EXPECT_EQ(out.seq, 1u);
  EXPECT_DOUBLE_EQ(out.t0, 0.0);
  EXPECT_EQ(out.consecutive_failures, 0u);
  for (int k = 0; k < core::kMpcNodes; ++k) {
    const core::MpcNode& n = out.node[static_cast<std::size_t>(k)];
    core::Vec3 f = core::Vec3::Zero();
    for (const auto& foot : n.force)
      for (const auto& p : foot) {
        f += p;
        EXPECT_GE(p.z(), -1e-6);                                                      // unilateral
        EXPECT_LE(std::hypot(p.x(), p.y()), std::sqrt(2.0) * cfg.mu * p.z() + 1e-6);  // inside the pyramid
      }
    // The last interval's force hardly moves any node cost (terminal effect): looser there.
    const double tol = k < core::kMpcIntervals - 1 ? 0.01 : 0.04;
    EXPECT_NEAR(f.z(), cfg.mass * cfg.gravity, tol * cfg.mass * cfg.gravity) << "node " << k;
    EXPECT_NEAR(n.r.z(), cfg.com_height, 0.01);
    EXPECT_LT(n.rdd.norm(), 0.3);
    EXPECT_TRUE(n.stance[0] && n.stance[1]);
  }
  EXPECT_EQ(solver.stats().last_kkt_dimension, solver.stats().last_free_variables + 13 * 20);
}

// Ipopt 3.11's checker runs on the full TNLP at the (randomly perturbed) starting point with one-sided differences.
// Its second-order pass costs O(m n^2 nnz(H)) (~5e11 steps for the whole problem here), so it checks the rows from
// derivative_test_first_index on: the last interval's angular rows (the per-interval code is the same for every
// interval; srbd_problem_test checks every entry of the Hessian, objective included, by central differences).
std::string RunIpoptChecker(const std::string& test, int first_index, double tol, const std::string& tag) {
  MpcConfig cfg = test::DeterministicConfig();
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  // A generic point mid-walk: both feet used, a swing under way, a tilted, rotating, moving body.
  MpcSolver warmup;
  EXPECT_EQ(warmup.Init(cfg), Status::kOk);
  SrbdState s = test::StandingState(plan, cfg);
  core::MpcPlan out;
  EXPECT_EQ(warmup.Solve(Input(plan, s), &out), Status::kOk);
  PlanSample at;
  EXPECT_EQ(InterpolatePlan(out, 0.9, ForceInterpolation::kZeroOrderHold, &at), Status::kOk);
  s.t = 0.9;
  s.r = at.r + core::Vec3(0.01, -0.02, 0.0);
  s.rd = at.rd + core::Vec3(0.1, 0.05, 0.0);
  s.quat_WB = Eigen::Vector4d(0.02, -0.03, 0.05, 1.0).normalized();
  s.w_W = core::Vec3(0.2, -0.1, 0.3);
  s.p_foot = at.p_foot;
  s.pd_foot = at.pd_foot;
  const std::string log = ::testing::TempDir() + "mpc_derivative_check_" + tag + ".txt";
  cfg.solver.string_options = {{"derivative_test", test}, {"output_file", log}};
  cfg.solver.integer_options = {{"file_print_level", 5}, {"derivative_test_first_index", first_index}};
  // One-sided differences: step h gives an error h f'' / 2 (f'' up to ~3e4 for the foot_z term), roundoff ~1e-16 f / h.
  cfg.solver.numeric_options = {
      {"derivative_test_tol", tol}, {"derivative_test_perturbation", 1e-8}, {"point_perturbation_radius", 0.05}};
  cfg.solver.max_iter_cold = 0;
  MpcSolver checker;
  EXPECT_EQ(checker.Init(cfg), Status::kOk);
  (void)checker.Solve(Input(plan, s), &out);
  std::ifstream f(log);
  EXPECT_TRUE(f.good()) << log;
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

TEST(MpcSolverTest, IpoptDerivativeCheckerFindsNoErrorsInTheFirstDerivatives) {
  const std::string t = RunIpoptChecker("first-order", -2, 1e-3, "first");
  EXPECT_NE(t.find("Starting derivative checker for first derivatives"), std::string::npos);
  EXPECT_NE(t.find("No errors detected by derivative checker."), std::string::npos) << t.substr(0, 4000);
}

TEST(MpcSolverTest, IpoptDerivativeCheckerFindsNoErrorsInTheSecondDerivatives) {
  constexpr int kLastAngularRows = 13 * 19 + 10;  // interval 19, rows w (the most nonlinear ones)
  const std::string t = RunIpoptChecker("only-second-order", kLastAngularRows, 1e-4, "second");
  EXPECT_NE(t.find("Starting derivative checker for second derivatives"), std::string::npos);
  EXPECT_NE(t.find("No errors detected by derivative checker."), std::string::npos) << t.substr(0, 4000);
}

TEST(MpcSolverTest, BadInputNeverReachesIpoptAndLeavesThePlanUntouched) {
  const MpcConfig cfg = test::DeterministicConfig();
  MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), Status::kOk);
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  const SrbdState good = test::StandingState(plan, cfg);
  core::MpcPlan out;
  ASSERT_EQ(solver.Solve(Input(plan, good), &out), Status::kOk);
  const std::uint64_t calls = solver.stats().solver_calls;
  const core::MpcPlan before = out;

  SrbdState nan_state = good;
  nan_state.rd.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(Input(plan, nan_state), &out), Status::kInvalidInput);
  SrbdState inf_foot = good;
  inf_foot.p_foot[1].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver.Solve(Input(plan, inf_foot), &out), Status::kInvalidInput);
  SrbdState zero_quat = good;
  zero_quat.quat_WB.setZero();
  EXPECT_EQ(solver.Solve(Input(plan, zero_quat), &out), Status::kInvalidInput);

  core::ContactPlan unsorted = plan;
  std::swap(unsorted.contact[2], unsorted.contact[3]);
  EXPECT_EQ(solver.Solve(Input(unsorted, good), &out), Status::kInvalidInput);
  core::ContactPlan overlapping = plan;
  overlapping.contact[2].t_touchdown = plan.contact[0].t_liftoff - 0.1;  // left foot lands before it lifts off
  EXPECT_EQ(solver.Solve(Input(overlapping, good), &out), Status::kInvalidInput);
  core::ContactPlan nan_plan = plan;
  nan_plan.contact[3].p_WS.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(Input(nan_plan, good), &out), Status::kInvalidInput);
  core::ContactPlan empty = plan;
  empty.count = 1;
  EXPECT_EQ(solver.Solve(Input(empty, good), &out), Status::kInvalidInput);
  // Both feet in the air for the whole horizon while the robot stands on the ground.
  core::ContactPlan flight = plan;
  flight.count = 4;
  flight.contact[0].t_liftoff = flight.contact[1].t_liftoff = -1.0;
  flight.contact[0].t_touchdown = flight.contact[1].t_touchdown = -2.0;
  flight.contact[2].t_touchdown = flight.contact[3].t_touchdown = 5.0;
  flight.contact[2].t_liftoff = flight.contact[3].t_liftoff = 6.0;
  EXPECT_EQ(solver.Solve(Input(flight, good), &out), Status::kInfeasible);

  EXPECT_EQ(solver.stats().solver_calls, calls);
  EXPECT_EQ(solver.stats().invalid_inputs, 8u);
  EXPECT_EQ(out.seq, before.seq);
  EXPECT_EQ(out.node[5].r, before.node[5].r);
}

TEST(MpcSolverTest, WarmStartShiftsThePreviousSolutionAndNeedsFewIterations) {
  const MpcConfig cfg = test::DeterministicConfig();
  MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), Status::kOk);
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  SrbdState s = test::StandingState(plan, cfg);
  core::MpcPlan out;
  ASSERT_EQ(solver.Solve(Input(plan, s), &out), Status::kOk);
  EXPECT_FALSE(solver.stats().last_warm);
  const int cold_iterations = solver.stats().last_iterations;
  // Follow the plan for a few receding-horizon steps (state = the plan's prediction).
  int max_warm = 0;
  for (int n = 1; n <= 12; ++n) {
    s = Predicted(out, n * 0.05);
    ASSERT_EQ(solver.Solve(Input(plan, s), &out), Status::kOk) << "solve " << n;
    EXPECT_TRUE(solver.stats().last_warm);
    max_warm = std::max(max_warm, solver.stats().last_iterations);
  }
  EXPECT_LT(max_warm, cold_iterations);
  EXPECT_LE(max_warm, 4);
  EXPECT_EQ(solver.stats().cold_starts, 1u);
}

TEST(MpcSolverTest, WorkCountersAreDeterministicAndBoundedByTheIterations) {
  MpcSolver a, b;
  ASSERT_EQ(a.Init(test::DeterministicConfig()), Status::kOk);
  ASSERT_EQ(b.Init(test::DeterministicConfig()), Status::kOk);
  const std::vector<core::MpcSolveWork> wa = PushedSequence(&a, 8);
  const std::vector<core::MpcSolveWork> wb = PushedSequence(&b, 8);
  ASSERT_EQ(wa.size(), wb.size());
  int most = 0;
  for (std::size_t i = 0; i < wa.size(); ++i) {
    const core::MpcSolveWork& w = wa[i];
    // Another solver instance, the same inputs: the same counts (nothing depends on time or the machine).
    EXPECT_EQ(w.iterations, wb[i].iterations);
    EXPECT_EQ(w.factorizations, wb[i].factorizations);
    EXPECT_EQ(w.backsolves, wb[i].backsolves);
    EXPECT_EQ(w.function_evals, wb[i].function_evals);
    EXPECT_EQ(w.derivative_evals, wb[i].derivative_evals);
    EXPECT_EQ(w.free_variables, wb[i].free_variables);
    // Every iteration factorises the KKT matrix and solves with it at least once, and evaluates the objective and
    // the constraints at its trial point, the gradient, the Jacobian and the Hessian at its iterate.
    EXPECT_GE(w.factorizations, std::max(1, w.iterations)) << "solve " << i;
    EXPECT_GE(w.backsolves, w.iterations) << "solve " << i;
    EXPECT_GE(w.function_evals, 2 * (w.iterations + 1)) << "solve " << i;
    EXPECT_GE(w.derivative_evals, 3 * w.iterations) << "solve " << i;
    EXPECT_EQ(w.kkt_dimension, w.free_variables + 13 * 20);
    most = std::max(most, w.iterations);
  }
  EXPECT_GE(most, 3);  // the push makes the bounds above non-trivial
}

TEST(MpcSolverTest, OutcomesAreClassifiedCountedAndPublished) {
  MpcConfig cfg = test::DeterministicConfig();
  MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), Status::kOk);
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  core::MpcPlan out;
  ASSERT_EQ(solver.Solve(Input(plan, test::StandingState(plan, cfg)), &out), Status::kOk);
  EXPECT_TRUE(out.outcome == core::MpcOutcome::kOptimal || out.outcome == core::MpcOutcome::kAcceptable);
  EXPECT_EQ(out.outcome, solver.stats().last_outcome);
  solver.ForceTimeouts(1);
  EXPECT_EQ(solver.Solve(Input(plan, Predicted(out, 0.075)), &out), Status::kTimeout);
  EXPECT_EQ(out.outcome, core::MpcOutcome::kFailed);  // the previous plan, re-published
  const MpcSolverStats& st = solver.stats();
  EXPECT_EQ(st.optimal + st.acceptable + st.capped + st.failures, st.solver_calls);
  EXPECT_EQ(st.capped, 0u);

  // One iteration from the cold guess: stopped by the cap. Its defects are within a loose acceptable_constr_viol_tol
  // (published, capped) but not within a tight one (failed; there is no previous plan to re-publish).
  for (const double viol_tol : {10.0, 1e-9}) {
    const bool loose = viol_tol > 1.0;
    cfg.solver.max_iter_cold = 1;
    cfg.solver.acceptable_constr_viol_tol = viol_tol;
    MpcSolver one;
    ASSERT_EQ(one.Init(cfg), Status::kOk);
    core::MpcPlan first;
    EXPECT_EQ(one.Solve(Input(plan, test::StandingState(plan, cfg)), &first),
              loose ? Status::kIterationLimit : Status::kSolverFailure);
    EXPECT_EQ(first.outcome, loose ? core::MpcOutcome::kCapped : core::MpcOutcome::kFailed);
    EXPECT_EQ(first.seq, loose ? 1u : 0u);
    EXPECT_EQ(one.stats().last_outcome, first.outcome);
    EXPECT_EQ(one.stats().capped, loose ? 1u : 0u);
  }
}

TEST(MpcSolverTest, WallAndCpuBudgetsStopTheRunAtItsFirstCheck) {
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  for (int budget = 0; budget < 2; ++budget) {
    MpcConfig cfg = test::DeterministicConfig();
    (budget == 0 ? cfg.solver.time_budget_cold_s : cfg.solver.max_cpu_time_cold_s) = 1e-9;
    MpcSolver solver;
    ASSERT_EQ(solver.Init(cfg), Status::kOk);
    core::MpcPlan out;
    // The cold guess does not meet the dynamics: the stopped run fails (no plan yet to re-publish).
    EXPECT_EQ(solver.Solve(Input(plan, test::StandingState(plan, cfg)), &out), Status::kTimeout) << budget;
    EXPECT_EQ(solver.stats().last_iterations, 0) << budget;
    EXPECT_EQ(solver.stats().last_outcome, core::MpcOutcome::kFailed) << budget;
  }
}

TEST(MpcSolverTest, AReplannedContactPlanKeepsTheFootholdWarmStart) {
  // The same contacts under a new plan seq (a landed foot committed, the planner replanned) must solve exactly as
  // under the old one: the footholds of the previous solution are found by foot and touchdown time.
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  core::ContactPlan replanned = plan;
  replanned.seq = plan.seq + 1;
  core::MpcPlan out_a, out_b;
  MpcSolver a, b;
  ASSERT_EQ(a.Init(test::DeterministicConfig()), Status::kOk);
  ASSERT_EQ(b.Init(test::DeterministicConfig()), Status::kOk);
  SrbdState s = test::StandingState(plan, a.config(), 0.3);
  s.rd = core::Vec3(0.3, 0.1, 0.0);  // pushed: the solution moves the free footholds off the plan
  ASSERT_EQ(a.Solve(Input(plan, s), &out_a), Status::kOk);
  ASSERT_EQ(b.Solve(Input(plan, s), &out_b), Status::kOk);
  const SrbdState next = Predicted(out_a, 0.375);
  ASSERT_EQ(a.Solve(Input(plan, next), &out_a), Status::kOk);
  ASSERT_EQ(b.Solve(Input(replanned, next), &out_b), Status::kOk);
  EXPECT_EQ(out_a.work.iterations, out_b.work.iterations);
  for (int k = 0; k < core::kMpcNodes; ++k) {
    EXPECT_EQ(out_a.node[static_cast<std::size_t>(k)].r, out_b.node[static_cast<std::size_t>(k)].r) << k;
    EXPECT_EQ(out_a.node[static_cast<std::size_t>(k)].p_foot[0], out_b.node[static_cast<std::size_t>(k)].p_foot[0]);
  }
}

TEST(MpcSolverTest, FailedSolveKeepsThePreviousPlanShiftedAndKFailuresColdStart) {
  MpcConfig cfg = test::DeterministicConfig();
  cfg.solver.cold_start_after_failures = 3;
  MpcSolver solver;
  ASSERT_EQ(solver.Init(cfg), Status::kOk);
  const core::ContactPlan plan = test::MakeWalkPlan(4);
  SrbdState s = test::StandingState(plan, cfg);
  core::MpcPlan good;
  ASSERT_EQ(solver.Solve(Input(plan, s), &good), Status::kOk);

  solver.ForceTimeouts(3);
  core::MpcPlan out;
  for (int n = 1; n <= 3; ++n) {
    s.t = 0.04 * n;
    EXPECT_EQ(solver.Solve(Input(plan, s), &out), Status::kTimeout);
    EXPECT_EQ(solver.stats().consecutive_failures, static_cast<std::uint32_t>(n));
    EXPECT_EQ(out.status, Status::kTimeout);
    EXPECT_EQ(out.outcome, core::MpcOutcome::kFailed);
    EXPECT_EQ(out.consecutive_failures, static_cast<std::uint32_t>(n));
    EXPECT_DOUBLE_EQ(out.t0, s.t);
    EXPECT_DOUBLE_EQ(out.t_solution, 0.0);
    EXPECT_GT(out.seq, good.seq);
    // The fallback is the last good plan, resampled on the new node grid.
    core::MpcPlan expect;
    ShiftPlan(good, s.t, &expect);
    for (int k = 0; k < core::kMpcNodes; ++k) {
      EXPECT_LT((out.node[static_cast<std::size_t>(k)].r - expect.node[static_cast<std::size_t>(k)].r).norm(), 1e-12);
      EXPECT_LT(
          (out.node[static_cast<std::size_t>(k)].force[0][0] - expect.node[static_cast<std::size_t>(k)].force[0][0])
              .norm(),
          1e-12);
    }
  }
  EXPECT_EQ(solver.stats().failures, 3u);
  // K = 3 consecutive failures: the next solve starts cold and succeeds.
  s.t = 0.16;
  EXPECT_EQ(solver.Solve(Input(plan, s), &out), Status::kOk);
  EXPECT_FALSE(solver.stats().last_warm);
  EXPECT_EQ(solver.stats().cold_starts, 2u);
  EXPECT_EQ(solver.stats().consecutive_failures, 0u);
  EXPECT_EQ(out.consecutive_failures, 0u);
  EXPECT_DOUBLE_EQ(out.t_solution, 0.16);
}

TEST(MpcSolverTest, ConfigErrorsNameTheField) {
  MpcSolver solver;
  MpcConfig cfg = test::DeterministicConfig();
  cfg.weights.foot_xy = cfg.weights.foot_z + 1.0;
  try {
    (void)solver.Init(cfg);
    FAIL() << "no ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("weights.foot_z"), std::string::npos) << e.what();
  }
  cfg = test::DeterministicConfig();
  cfg.solver.string_options = {{"no_such_ipopt_option", "yes"}};
  EXPECT_THROW((void)solver.Init(cfg), core::ConfigError);
}

}  // namespace
}  // namespace strider::mpc
