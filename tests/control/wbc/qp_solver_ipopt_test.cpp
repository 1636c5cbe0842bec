// SPDX-License-Identifier: MIT
// Cross-check of the Goldfarb-Idnani QP solver against Ipopt on 240 seeded random feasible QPs of several sizes,
// including WBC-sized dense (55/18/100) and WBC-structured (friction pyramids, torque limits) problems.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "control/wbc/qp_solver_impl.hpp"
#include "tests/control/wbc/ipopt_qp_reference.hpp"
#include "tests/control/wbc/wbc_qp_fixture.hpp"
#include "tests/support/test_paths.hpp"
#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc {
namespace {

using test::DenseQp;
using test::QpGenerator;

// Agreement demanded of every problem (stated in the report):
//   |x - x_ipopt|_inf <= kXTol * (1 + |x_ipopt|_inf),  |f - f_ipopt| <= kFTol * (1 + |f_ipopt|),
//   our own KKT measures (test::CheckKkt, dimensionless) <= kKktTol.
constexpr double kXTol = 1e-6;
constexpr double kFTol = 1e-8;
constexpr double kKktTol = 1e-9;
// Multipliers are compared only where they are unique: no duplicated or equal-bound rows, fixed variables or pyramid
// apex by construction, and LICQ at the solution: |y - y_ipopt|_inf <= kYTol * (1 + |y_ipopt|_inf).
constexpr double kYTol = 1e-5;

// True when the constraints active at x (slack within 1e-7, row-normalised) are linearly independent (LICQ), so that
// the multipliers are unique and must agree between solvers.
bool MultipliersUnique(const DenseQp& qp, const Eigen::VectorXd& x) {
  Eigen::MatrixXd N(qp.m_eq() + qp.m_in() + (qp.has_bounds() ? qp.n() : 0), qp.n());
  int rows = 0;
  auto near = [](double v, double b, double nrm) {
    return std::isfinite(b) && std::fabs(v - b) / nrm <= 1e-7 * (1.0 + std::fabs(b) / nrm);
  };
  for (int i = 0; i < qp.m_eq(); ++i) N.row(rows++) = qp.A_eq.row(i).normalized();
  for (int i = 0; i < qp.m_in(); ++i) {
    const double nrm = qp.A_in.row(i).norm();
    const double v = qp.A_in.row(i).dot(x);
    if (near(v, qp.lower[i], nrm) || near(v, qp.upper[i], nrm)) N.row(rows++) = qp.A_in.row(i) / nrm;
  }
  for (int j = 0; qp.has_bounds() && j < qp.n(); ++j) {
    if (near(x[j], qp.x_lower[j], 1.0) || near(x[j], qp.x_upper[j], 1.0))
      N.row(rows++) = Eigen::RowVectorXd::Unit(qp.n(), j);
  }
  if (rows == 0) return true;
  if (rows > qp.n()) return false;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(N.topRows(rows));
  const Eigen::VectorXd sv = svd.singularValues();
  return sv[sv.size() - 1] > 1e-6 * sv[0];
}

struct Stats {
  int problems = 0;
  double max_x_dev = 0.0;
  double max_f_dev = 0.0;
  double max_y_dev = 0.0;
  double max_kkt = 0.0;
  int max_iterations = 0;
  int max_active = 0;
  int unique_multipliers = 0;
};

template <class Solver>
void CheckAgainstIpopt(const DenseQp& qp, Solver* solver, Stats* stats) {
  SCOPED_TRACE(qp.name);
  auto problem = std::make_unique<typename Solver::Problem>();
  auto sol = std::make_unique<typename Solver::Solution>();
  ASSERT_TRUE(test::CopyTo(qp, problem.get()));
  const Status st = solver->Solve(*problem, sol.get());
  ASSERT_EQ(st, Status::kOk) << ToString(st) << " detail " << static_cast<int>(sol->detail);

  // Ipopt solves the same problem without repeated rows (repeats break its LICQ-based linear algebra; the feasible
  // set is the same). Its answer is only a reference when it converged and passes the same KKT check.
  const DenseQp reduced = test::WithoutDuplicates(qp);
  const test::IpoptResult ref = test::SolveWithIpopt(reduced);
  ASSERT_TRUE(ref.solved) << "Ipopt status " << ref.status;
  const test::KktReport ref_kkt = test::CheckKkt(reduced, ref.x, ref.y_eq, ref.y_in, ref.y_bound);
  ASSERT_LE(ref_kkt.stationarity + ref_kkt.primal, 1e-8) << "Ipopt status " << ref.status << " is no reference";

  const Eigen::VectorXd x = sol->x;
  const double x_dev = (x - ref.x).lpNorm<Eigen::Infinity>() / (1.0 + ref.x.lpNorm<Eigen::Infinity>());
  const double f_dev = std::fabs(sol->objective - ref.objective) / (1.0 + std::fabs(ref.objective));
  EXPECT_LE(x_dev, kXTol);
  EXPECT_LE(f_dev, kFTol) << sol->objective << " vs " << ref.objective;
  EXPECT_NEAR(sol->objective, test::Objective(qp, x), 1e-9 * (1.0 + std::fabs(sol->objective)));

  const test::KktReport kkt = test::CheckKkt(qp, x, sol->y_eq, sol->y_in, sol->y_bound);
  EXPECT_LE(kkt.stationarity, kKktTol);
  EXPECT_LE(kkt.primal, kKktTol);
  EXPECT_LE(kkt.complementarity, kKktTol);
  EXPECT_LE(kkt.dual_sign, kKktTol);

  if (!qp.degenerate && MultipliersUnique(qp, ref.x)) {
    ++stats->unique_multipliers;
    double y_ref_max = 0.0;
    double y_dev = 0.0;
    auto cmp = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      if (a.size() == 0) return;
      y_ref_max = std::max(y_ref_max, b.lpNorm<Eigen::Infinity>());
      y_dev = std::max(y_dev, (a - b).lpNorm<Eigen::Infinity>());
    };
    cmp(sol->y_eq, ref.y_eq);
    cmp(sol->y_in, ref.y_in);
    cmp(sol->y_bound, ref.y_bound);
    y_dev /= 1.0 + y_ref_max;
    EXPECT_LE(y_dev, kYTol);
    stats->max_y_dev = std::max(stats->max_y_dev, y_dev);
  }
  ++stats->problems;
  stats->max_x_dev = std::max(stats->max_x_dev, x_dev);
  stats->max_f_dev = std::max(stats->max_f_dev, f_dev);
  stats->max_kkt = std::max(stats->max_kkt, kkt.Max());
  stats->max_iterations = std::max(stats->max_iterations, sol->iterations);
  stats->max_active = std::max(stats->max_active, sol->num_active);
}

void Print(const char* what, const Stats& s) {
  std::printf(
      "[%s] %d QPs: max |dx| %.2e, max |df| %.2e, max |dy| %.2e (%d with unique multipliers), max KKT %.2e, "
      "max iterations %d, max active %d\n",
      what, s.problems, s.max_x_dev, s.max_f_dev, s.max_y_dev, s.unique_multipliers, s.max_kkt, s.max_iterations,
      s.max_active);
}

TEST(QpSolverIpoptTest, SmallRandomProblemsMatchIpopt) {
  QpGenerator gen(20261213);
  auto solver = std::make_unique<QpSolver<10, 4, 24>>();
  Stats stats;
  for (int k = 0; k < 100; ++k) {
    const int n = gen.UniformInt(1, 10);
    const int m_eq = gen.UniformInt(0, std::min(4, n - 1));
    const int m_in = gen.UniformInt(0, 24);
    QpGenerator::DenseOptions o;
    o.bounds = gen.Chance(0.5);
    o.pull = gen.Uniform(0.5, 5.0);
    o.cond = std::pow(10.0, gen.Uniform(0.0, 4.0));
    if (k % 4 == 3) {  // a quarter with equal-bound rows, fixed variables and duplicated rows
      o.p_equal_row = 0.1;
      o.p_fixed_var = 0.1;
      o.p_duplicate = 0.15;
    }
    DenseQp qp = gen.Dense(n, m_eq, m_in, o);
    if (o.p_equal_row > 0.0) qp.degenerate = true;
    CheckAgainstIpopt(qp, solver.get(), &stats);
    if (HasFatalFailure()) return;
  }
  Print("small n<=10", stats);
  EXPECT_EQ(stats.problems, 100);
}

TEST(QpSolverIpoptTest, MediumRandomProblemsMatchIpopt) {
  QpGenerator gen(777);
  auto solver = std::make_unique<WbcQpSolver>();
  Stats stats;
  for (int k = 0; k < 60; ++k) {
    const int n = gen.UniformInt(11, 40);
    const int m_eq = gen.UniformInt(0, 10);
    const int m_in = gen.UniformInt(10, 80);
    QpGenerator::DenseOptions o;
    o.bounds = gen.Chance(0.5);
    o.pull = gen.Uniform(1.0, 5.0);
    o.cond = std::pow(10.0, gen.Uniform(0.0, 4.0));
    if (k % 3 == 2) {
      o.p_equal_row = 0.05;
      o.p_fixed_var = 0.05;
      o.p_duplicate = 0.1;
    }
    DenseQp qp = gen.Dense(n, m_eq, m_in, o);
    if (o.p_equal_row > 0.0) qp.degenerate = true;
    CheckAgainstIpopt(qp, solver.get(), &stats);
    if (HasFatalFailure()) return;
  }
  Print("medium n 11..40", stats);
  EXPECT_EQ(stats.problems, 60);
}

TEST(QpSolverIpoptTest, WbcSizedDenseProblemsMatchIpopt) {
  QpGenerator gen(5518100);
  auto solver = std::make_unique<WbcQpSolver>();
  Stats stats;
  for (int k = 0; k < 40; ++k) {
    QpGenerator::DenseOptions o;
    o.bounds = k % 2 == 1;
    o.pull = gen.Uniform(1.0, 4.0);
    o.cond = std::pow(10.0, gen.Uniform(1.0, 4.0));
    if (k % 4 == 3) {
      o.p_equal_row = 0.03;
      o.p_duplicate = 0.05;
    }
    DenseQp qp = gen.Dense(55, 18, 100, o);
    if (o.p_equal_row > 0.0) qp.degenerate = true;
    CheckAgainstIpopt(qp, solver.get(), &stats);
    if (HasFatalFailure()) return;
  }
  Print("dense 55/18/100", stats);
  EXPECT_EQ(stats.problems, 40);
}

TEST(QpSolverIpoptTest, WbcStructuredProblemsMatchIpopt) {
  QpGenerator gen(31415);
  auto solver = std::make_unique<WbcQpSolver>();
  Stats stats;
  for (int k = 0; k < 40; ++k) {
    const int stance = (k % 3 == 0) ? 8 : 4;  // double or single support
    const double reg = k % 2 == 0 ? 1e-4 : 1e-3;
    CheckAgainstIpopt(gen.WbcLike(stance, reg), solver.get(), &stats);
    if (HasFatalFailure()) return;
  }
  Print("wbc-structured 55/18/100", stats);
  EXPECT_EQ(stats.problems, 40);
}

// The controller's hardest captured ticks (fixtures/README.md: 109 and 47 active-set changes cold).
TEST(QpSolverIpoptTest, CapturedWbcTicksMatchIpopt) {
  auto solver = std::make_unique<WbcQpSolver>();
  Stats stats;
  for (const char* name : {"falling_it109.txt", "falling_it109_prev.txt", "walking_it047.txt",
                           "walking_it047_prev.txt"}) {
    DenseQp qp;
    std::string error;
    ASSERT_TRUE(test::LoadWbcQpFixture(strider::test::SourcePath(std::string("tests/control/wbc/fixtures/") + name),
                                       &qp, &error))
        << error;
    CheckAgainstIpopt(qp, solver.get(), &stats);
    if (HasFatalFailure()) return;
  }
  Print("captured wbc ticks 55/18/65", stats);
  EXPECT_EQ(stats.problems, 4);
}

}  // namespace
}  // namespace strider::wbc
