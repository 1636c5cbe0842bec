// SPDX-License-Identifier: MIT
// The whole-body QP at its hardest captured ticks (fixtures/README.md): the controller's own QP size and settings.
// Cold, they take 109 and 47 active-set changes; the WBC's cap (DefaultWbcQpConfig, 60) stops the first one, and
// the check of the capped iterate and the warm start from the previous tick decide what the controller commands.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "control/wbc/whole_body_controller.hpp"
#include "tests/control/wbc/wbc_qp_fixture.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::wbc {
namespace {

using Qp = WholeBodyController::Qp;

test::DenseQp Load(const std::string& name) {
  test::DenseQp qp;
  std::string error;
  EXPECT_TRUE(test::LoadWbcQpFixture(strider::test::SourcePath("tests/control/wbc/fixtures/" + name), &qp, &error)) << error;
  return qp;
}

struct QpRun {
  std::unique_ptr<Qp> solver;
  std::unique_ptr<Qp::Problem> problem = std::make_unique<Qp::Problem>();
  std::unique_ptr<Qp::Solution> sol = std::make_unique<Qp::Solution>();
  explicit QpRun(const QpSolverConfig& cfg) : solver(std::make_unique<Qp>(cfg)) {}
  Status Solve(const test::DenseQp& qp) {
    EXPECT_TRUE(test::CopyTo(qp, problem.get()));
    return solver->Solve(*problem, sol.get());
  }
  Eigen::VectorXd x() const { return sol->x; }
};

QpSolverConfig Uncapped() {
  QpSolverConfig c;
  c.max_iterations = 100000;
  return c;
}

double RelDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / (1.0 + b.lpNorm<Eigen::Infinity>());
}

// Independent normalised violation (the solver's units: row residual / row norm, bound residual).
double Violation(const test::DenseQp& qp, const Eigen::VectorXd& x) {
  double worst = 0.0;
  for (int i = 0; i < qp.m_eq(); ++i)
    worst = std::max(worst, std::abs(qp.A_eq.row(i).dot(x) - qp.b_eq[i]) / qp.A_eq.row(i).norm());
  for (int i = 0; i < qp.m_in(); ++i) {
    const double ax = qp.A_in.row(i).dot(x);
    worst = std::max({worst, (qp.lower[i] - ax) / qp.A_in.row(i).norm(), (ax - qp.upper[i]) / qp.A_in.row(i).norm()});
  }
  for (int j = 0; j < qp.n() && qp.has_bounds(); ++j)
    worst = std::max({worst, qp.x_lower[j] - x[j], x[j] - qp.x_upper[j]});
  return worst;
}

struct Case {
  const char* file;
  const char* prev;
  int cold_iterations;
};
constexpr Case kCases[] = {{"falling_it109.txt", "falling_it109_prev.txt", 109},
                           {"walking_it047.txt", "walking_it047_prev.txt", 47}};

TEST(WbcQpFixtureTest, FixturesLoadAndSolveColdAsCaptured) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.file);
    const test::DenseQp qp = Load(c.file);
    ASSERT_EQ(qp.n(), 55);
    ASSERT_EQ(qp.m_eq(), 18);
    ASSERT_EQ(qp.m_in(), 65);
    QpRun cold(Uncapped());
    ASSERT_EQ(cold.Solve(qp), Status::kOk);
    EXPECT_EQ(cold.sol->iterations, c.cold_iterations);  // what the run's controller did in that tick
    const test::KktReport kkt = test::CheckKkt(qp, cold.x(), cold.sol->y_eq, cold.sol->y_in, cold.sol->y_bound);
    EXPECT_LE(kkt.Max(), 1e-9);
    EXPECT_LE(Violation(qp, cold.x()), 1e-7);
  }
}

// The WBC's cap stops the falling tick's cold solve; the capped iterate is exact on the equalities, its reported
// violation is the independent one, and it is far outside the acceptance bound (the controller holds).
TEST(WbcQpFixtureTest, TheCapStopsTheHardestColdSolveAndReportsItsViolation) {
  const QpSolverConfig wbc_cfg = DefaultWbcQpConfig();
  ASSERT_LT(wbc_cfg.max_iterations, 109);
  const test::DenseQp qp = Load("falling_it109.txt");
  QpSolverConfig cfg = wbc_cfg;
  cfg.warm_start = false;
  QpRun capped(cfg);
  ASSERT_EQ(capped.Solve(qp), Status::kIterationLimit);
  EXPECT_EQ(capped.sol->iterations, wbc_cfg.max_iterations);
  EXPECT_EQ(capped.sol->detail, QpDetail::kIterationLimit);
  ASSERT_TRUE(capped.x().allFinite());
  const double v = Violation(qp, capped.x());
  EXPECT_GT(v, WbcConfig{}.capped_accept_violation);
  EXPECT_NEAR(capped.sol->max_violation, v, 1e-9 * (1.0 + v));
  double eq = 0.0;
  for (int i = 0; i < qp.m_eq(); ++i)
    eq = std::max(eq, std::abs(qp.A_eq.row(i).dot(capped.x()) - qp.b_eq[i]) / qp.A_eq.row(i).norm());
  EXPECT_LE(eq, 1e-8);  // the dynamics and stance rows hold exactly at every dual iterate
}

// With the WBC's settings (warm start from the previous tick, the cap), each captured tick converges within the
// cap to the uncapped solution.
TEST(WbcQpFixtureTest, WarmFromThePreviousTickBothSolveWithinTheCapToTheUncappedSolution) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.file);
    const test::DenseQp prev = Load(c.prev);
    const test::DenseQp qp = Load(c.file);
    QpRun reference(Uncapped());
    ASSERT_EQ(reference.Solve(qp), Status::kOk);
    // The previous tick as the controller solves it from a cold start: capped solves of `prev` continue from the
    // capped working set until one converges, and leave its optimal working set for this tick.
    QpRun warm(DefaultWbcQpConfig());
    Status st = Status::kIterationLimit;
    for (int k = 0; k < 4 && st == Status::kIterationLimit; ++k) st = warm.Solve(prev);
    ASSERT_EQ(st, Status::kOk);
    ASSERT_EQ(warm.Solve(qp), Status::kOk);
    EXPECT_TRUE(warm.sol->warm_started);
    EXPECT_LE(warm.sol->iterations, DefaultWbcQpConfig().max_iterations);
    EXPECT_LE(RelDiff(warm.x(), reference.x()), 1e-9);
    std::printf("%s: cold %d changes, warm from the previous tick %d\n", c.file, reference.sol->iterations,
                warm.sol->iterations);
  }
}

// A run of capped solves continues from the capped working set: solving the same hard problem repeatedly with a
// small cap reaches the uncapped solution (the working set is kept at the cap), instead of stopping at the same
// iterate every time.
TEST(WbcQpFixtureTest, CappedSolvesResumeFromTheCappedWorkingSet) {
  const test::DenseQp qp = Load("falling_it109.txt");
  QpRun reference(Uncapped());
  ASSERT_EQ(reference.Solve(qp), Status::kOk);
  QpSolverConfig cfg;
  cfg.max_iterations = 20;
  cfg.warm_start = true;
  QpRun run(cfg);
  int solves = 0;
  double last_violation = 1e300;
  Status st = Status::kIterationLimit;
  while (st == Status::kIterationLimit && solves < 30) {
    st = run.Solve(qp);
    ++solves;
    EXPECT_LE(run.sol->iterations, 20);
    if (st == Status::kIterationLimit) last_violation = run.sol->max_violation;
  }
  ASSERT_EQ(st, Status::kOk) << "after " << solves << " capped solves, violation " << last_violation;
  EXPECT_GT(solves, 1);
  EXPECT_LE(RelDiff(run.x(), reference.x()), 1e-9);
  std::printf("cap 20: %d solves to converge (cold: %d changes)\n", solves, reference.sol->iterations);
  // Without the warm start the same capped solve never gets further.
  cfg.warm_start = false;
  QpRun cold(cfg);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(cold.Solve(qp), Status::kIterationLimit);
}

}  // namespace
}  // namespace strider::wbc
