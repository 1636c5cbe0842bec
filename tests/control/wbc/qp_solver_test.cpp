// SPDX-License-Identifier: MIT
// QP solver cases with known answers: unconstrained and equality-only problems against direct solves, sign
// conventions, infeasible and invalid input, degenerate and redundant constraints, the iteration cap, warm starts.
#include "control/wbc/qp_solver_impl.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc {
namespace {

using test::DenseQp;
using test::kInf;
using test::QpGenerator;

template <class Solver>
struct Harness {
  std::unique_ptr<Solver> solver;
  std::unique_ptr<typename Solver::Problem> problem = std::make_unique<typename Solver::Problem>();
  std::unique_ptr<typename Solver::Solution> sol = std::make_unique<typename Solver::Solution>();
  explicit Harness(const QpSolverConfig& cfg = QpSolverConfig{}) : solver(std::make_unique<Solver>(cfg)) {}
  Status Solve(const DenseQp& qp) {
    EXPECT_TRUE(test::CopyTo(qp, problem.get()));
    return solver->Solve(*problem, sol.get());
  }
  Status Solve() { return solver->Solve(*problem, sol.get()); }
  Eigen::VectorXd x() const { return sol->x; }
  test::KktReport Kkt(const DenseQp& qp) const {
    return test::CheckKkt(qp, sol->x, sol->y_eq, sol->y_in, sol->y_bound);
  }
};

using Wbc = Harness<WbcQpSolver>;
using Small = Harness<QpSolver<6, 3, 8>>;

QpGenerator::DenseOptions Options(bool bounds, double pull = 3.0) {
  QpGenerator::DenseOptions o;
  o.bounds = bounds;
  o.pull = pull;
  return o;
}

double RelDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / (1.0 + b.lpNorm<Eigen::Infinity>());
}

// A DenseQp with only H and g (no constraints).
DenseQp Unconstrained(QpGenerator* gen, int n, double cond) {
  DenseQp qp;
  qp.H = gen->RandomSpd(n, cond);
  qp.g = gen->RandomVector(n, 10.0);
  qp.A_eq.resize(0, n);
  qp.A_in.resize(0, n);
  return qp;
}

// Direct solve of the equality-constrained QP: [H A^T; A 0] [x; y] = [-g; b].
void KktSolve(const DenseQp& qp, Eigen::VectorXd* x, Eigen::VectorXd* y) {
  const int n = qp.n();
  const int m = qp.m_eq();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = qp.H;
  K.topRightCorner(n, m) = qp.A_eq.transpose();
  K.bottomLeftCorner(m, n) = qp.A_eq;
  Eigen::VectorXd rhs(n + m);
  rhs << -qp.g, qp.b_eq;
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  *x = sol.head(n);
  *y = sol.tail(m);
}

TEST(QpSolverTest, UnconstrainedProblemGivesTheNewtonStep) {
  QpGenerator gen(1);
  Wbc h;
  for (int n : {1, 2, 7, 30, 55, 64}) {
    SCOPED_TRACE(n);
    const DenseQp qp = Unconstrained(&gen, n, 1e4);
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    const Eigen::VectorXd x_ref = -qp.H.llt().solve(qp.g);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-10);
    EXPECT_NEAR(h.sol->objective, 0.5 * qp.g.dot(x_ref), 1e-9 * (1.0 + std::fabs(h.sol->objective)));
    EXPECT_EQ(h.sol->iterations, 0);
    EXPECT_EQ(h.sol->num_active, 0);
  }
}

TEST(QpSolverTest, EqualityOnlyProblemsMatchTheDirectKktSolve) {
  QpGenerator gen(2);
  Wbc h;
  int solved = 0;
  for (int k = 0; k < 40; ++k) {
    const int n = gen.UniformInt(2, 64);
    const int m = gen.UniformInt(1, std::min(24, n - 1));
    DenseQp qp = Unconstrained(&gen, n, std::pow(10.0, gen.Uniform(0.0, 5.0)));
    qp.A_eq = gen.RandomMatrix(m, n);
    qp.b_eq = gen.RandomVector(m, 5.0);
    if (k % 2 == 1) {  // plus inequalities that are all inactive at the solution
      Eigen::VectorXd x_ref;
      Eigen::VectorXd y_ref;
      KktSolve(qp, &x_ref, &y_ref);
      qp.A_in = gen.RandomMatrix(20, n);
      qp.lower = qp.A_in * x_ref - Eigen::VectorXd::Constant(20, 1.0);
      qp.upper = qp.A_in * x_ref + Eigen::VectorXd::Constant(20, 1.0);
    }
    SCOPED_TRACE(qp.n());
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    Eigen::VectorXd x_ref;
    Eigen::VectorXd y_ref;
    KktSolve(qp, &x_ref, &y_ref);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-8);
    EXPECT_LE(RelDiff(h.sol->y_eq, y_ref), 1e-7);
    EXPECT_EQ(h.sol->num_active, m);
    EXPECT_EQ(h.sol->iterations, 0);
    EXPECT_LE(h.Kkt(qp).Max(), 1e-12);
    ++solved;
  }
  EXPECT_EQ(solved, 40);
}

TEST(QpSolverTest, MultiplierSignsFollowTheDocumentedConvention) {
  // min 1/2 |x|^2 - (x1 + x2): unconstrained minimiser (1, 1).
  DenseQp qp;
  qp.H = Eigen::Matrix2d::Identity();
  qp.g = Eigen::Vector2d(-1.0, -1.0);
  qp.A_eq.resize(0, 2);
  qp.A_in = Eigen::RowVector2d(1.0, 1.0);
  qp.lower = Eigen::VectorXd::Constant(1, -kInf);
  qp.upper = Eigen::VectorXd::Constant(1, 1.0);  // x1 + x2 <= 1: upper active, y = +0.5
  Small h;
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_NEAR(h.sol->x[0], 0.5, 1e-14);
  EXPECT_NEAR(h.sol->x[1], 0.5, 1e-14);
  EXPECT_NEAR(h.sol->y_in[0], 0.5, 1e-14);
  EXPECT_EQ(h.sol->active_in[0], QpActive::kUpper);
  EXPECT_NEAR(h.sol->objective, 0.25 - 1.0, 1e-14);

  qp.lower[0] = 3.0;  // 3 <= x1 + x2: lower active, y = -0.5
  qp.upper[0] = kInf;
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_NEAR(h.sol->x[0], 1.5, 1e-14);
  EXPECT_NEAR(h.sol->y_in[0], -0.5, 1e-14);
  EXPECT_EQ(h.sol->active_in[0], QpActive::kLower);

  // The same constraint as a variable bound on x1 (x1 >= 2): y_bound = -1, and as an equality x1 = 2: y_eq = -1.
  qp.A_in.resize(0, 2);
  qp.lower.resize(0);
  qp.upper.resize(0);
  qp.x_lower = Eigen::Vector2d(2.0, -kInf);
  qp.x_upper = Eigen::Vector2d(kInf, kInf);
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_NEAR(h.sol->x[0], 2.0, 1e-14);
  EXPECT_NEAR(h.sol->x[1], 1.0, 1e-14);
  EXPECT_NEAR(h.sol->y_bound[0], -1.0, 1e-14);
  EXPECT_EQ(h.sol->active_bound[0], QpActive::kLower);
  EXPECT_EQ(h.sol->active_bound[1], QpActive::kInactive);
  qp.x_lower.resize(0);
  qp.x_upper.resize(0);
  qp.A_eq = Eigen::RowVector2d(1.0, 0.0);
  qp.b_eq = Eigen::VectorXd::Constant(1, 2.0);
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_NEAR(h.sol->y_eq[0], -1.0, 1e-14);
}

TEST(QpSolverTest, BoxConstrainedDiagonalProblemClampsTheNewtonStep) {
  QpGenerator gen(3);
  Wbc h;
  for (int k = 0; k < 10; ++k) {
    const int n = gen.UniformInt(1, 64);
    DenseQp qp;
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = gen.Uniform(0.1, 10.0);
    qp.H = d.asDiagonal();
    qp.g = gen.RandomVector(n, 5.0);
    qp.A_eq.resize(0, n);
    qp.A_in.resize(0, n);
    qp.x_lower = Eigen::VectorXd::Constant(n, -0.3);
    qp.x_upper = Eigen::VectorXd::Constant(n, 0.4);
    if (k == 0) qp.x_lower[0] = -kInf;
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    const Eigen::VectorXd x_ref = (-qp.g.cwiseQuotient(d)).cwiseMax(qp.x_lower).cwiseMin(qp.x_upper);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-14);
    EXPECT_LE(h.Kkt(qp).Max(), 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Infeasible problems are reported as such, never as an answer.

TEST(QpSolverTest, ContradictoryRowsAreInfeasible) {
  DenseQp qp;
  qp.H = Eigen::Matrix2d::Identity();
  qp.g = Eigen::Vector2d::Zero();
  qp.A_eq.resize(0, 2);
  qp.A_in.resize(2, 2);
  qp.A_in << 1.0, 1.0, -2.0, -2.0;  // x1 + x2 >= 1 and -2 (x1 + x2) >= 0
  qp.lower = Eigen::Vector2d(1.0, 0.0);
  qp.upper = Eigen::Vector2d(kInf, kInf);
  Small h;
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
  EXPECT_EQ(h.sol->detail, QpDetail::kInfeasibleConstraints);
}

TEST(QpSolverTest, InconsistentEqualitiesAreInfeasible) {
  DenseQp qp;
  qp.H = Eigen::Matrix3d::Identity();
  qp.g = Eigen::Vector3d::Zero();
  qp.A_eq.resize(3, 3);
  qp.A_eq << 1, 2, 3, 0, 1, 1, 1, 3, 4;      // row 3 = row 1 + row 2 ...
  qp.b_eq = Eigen::Vector3d(1.0, 2.0, 3.5);  // ... but 1 + 2 != 3.5
  qp.A_in.resize(0, 3);
  Small h;
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
  EXPECT_EQ(h.sol->detail, QpDetail::kInconsistentEqualities);
  // An equal-bound row contradicting the equalities, and a fixed variable contradicting them.
  qp.A_eq.conservativeResize(2, 3);
  qp.b_eq.conservativeResize(2);
  qp.A_in = Eigen::RowVector3d(1.0, 3.0, 4.0);
  qp.lower = qp.upper = Eigen::VectorXd::Constant(1, 3.5);
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
  qp.lower = qp.upper = Eigen::VectorXd::Constant(1, 3.0);
  EXPECT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_EQ(h.sol->active_in[0], QpActive::kRedundant);
  qp.A_in.resize(0, 3);
  qp.lower.resize(0);
  qp.upper.resize(0);
  qp.A_eq.resize(2, 3);
  qp.A_eq << 1, 0, 0, 0, 1, 0;
  qp.b_eq = Eigen::Vector2d(1.0, 1.0);
  qp.x_lower = Eigen::Vector3d(-1.0, 2.0, -1.0);  // x2 >= 2 but x2 = 1
  qp.x_upper = Eigen::Vector3d(1.0, 3.0, 1.0);
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
  EXPECT_EQ(h.sol->detail, QpDetail::kInfeasibleConstraints);
}

TEST(QpSolverTest, ZeroRowsAreCheckedAgainstTheirBounds) {
  DenseQp qp;
  qp.H = Eigen::Matrix2d::Identity();
  qp.g = Eigen::Vector2d(1.0, -1.0);
  qp.A_eq = Eigen::RowVector2d::Zero();
  qp.b_eq = Eigen::VectorXd::Zero(1);
  qp.A_in = Eigen::RowVector2d::Zero();
  qp.lower = Eigen::VectorXd::Constant(1, -1.0);
  qp.upper = Eigen::VectorXd::Constant(1, 1.0);
  Small h;
  ASSERT_EQ(h.Solve(qp), Status::kOk);  // 0 = 0 and -1 <= 0 <= 1
  EXPECT_NEAR(h.sol->x[0], -1.0, 1e-15);
  qp.b_eq[0] = 1e-3;  // 0 = 1e-3
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
  qp.b_eq[0] = 0.0;
  qp.lower[0] = 0.5;  // 0.5 <= 0
  EXPECT_EQ(h.Solve(qp), Status::kInfeasible);
}

TEST(QpSolverTest, HiddenContradictionInAWbcSizedProblemIsInfeasible) {
  QpGenerator gen(4);
  Wbc h;
  for (int k = 0; k < 10; ++k) {
    DenseQp qp = k % 2 == 0 ? gen.Dense(55, 18, 100, {}) : gen.WbcLike();
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    // Replace two rows by a x >= c and a x <= c - 0.01 for a combination a of the equality rows and rows.
    const Eigen::RowVectorXd a = qp.A_eq.row(0) + 0.5 * qp.A_in.row(40) - qp.A_in.row(80);
    const double c = a.dot(h.x()) + gen.Uniform(-1.0, 1.0);
    qp.A_in.row(10) = a;
    qp.lower[10] = c;
    qp.upper[10] = kInf;
    qp.A_in.row(60) = -2.0 * a;
    qp.lower[60] = -2.0 * (c - 0.01);
    qp.upper[60] = kInf;
    EXPECT_EQ(h.Solve(qp), Status::kInfeasible) << k;
    EXPECT_EQ(h.sol->detail, QpDetail::kInfeasibleConstraints);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Invalid input is rejected before any work.

TEST(QpSolverTest, NonPositiveDefiniteOrAsymmetricHessianIsRejected) {
  QpGenerator gen(5);
  DenseQp qp = gen.Dense(5, 1, 4, {});
  Small h;
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  DenseQp bad = qp;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(qp.H);
  Eigen::VectorXd lambda = es.eigenvalues();
  lambda[0] = -0.1;  // indefinite
  bad.H = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  bad.H = 0.5 * (bad.H + bad.H.transpose());
  EXPECT_EQ(h.Solve(bad), Status::kInvalidInput);
  EXPECT_EQ(h.sol->detail, QpDetail::kNotPositiveDefinite);
  lambda[0] = 0.0;  // positive semi-definite only
  bad.H = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
  bad.H = 0.5 * (bad.H + bad.H.transpose());
  EXPECT_EQ(h.Solve(bad), Status::kInvalidInput);
  EXPECT_EQ(h.sol->detail, QpDetail::kNotPositiveDefinite);
  bad.H = -qp.H;
  EXPECT_EQ(h.Solve(bad), Status::kInvalidInput);
  bad.H = Eigen::MatrixXd::Zero(5, 5);
  EXPECT_EQ(h.Solve(bad), Status::kInvalidInput);
  EXPECT_EQ(h.sol->detail, QpDetail::kNotPositiveDefinite);
  bad.H = qp.H;
  bad.H(0, 3) += 1e-3;
  EXPECT_EQ(h.Solve(bad), Status::kInvalidInput);
  EXPECT_EQ(h.sol->detail, QpDetail::kNotSymmetric);
}

TEST(QpSolverTest, NonFiniteOrInconsistentInputIsRejected) {
  QpGenerator gen(6);
  const DenseQp qp = gen.Dense(5, 2, 6, Options(true));
  Small h;
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expect_invalid = [&](DenseQp bad, QpDetail detail, const char* what) {
    EXPECT_EQ(h.Solve(bad), Status::kInvalidInput) << what;
    EXPECT_EQ(h.sol->detail, detail) << what;
  };
  DenseQp bad = qp;
  bad.H(1, 1) = nan;
  expect_invalid(bad, QpDetail::kNonFinite, "NaN in H");
  bad = qp;
  bad.H(1, 2) = bad.H(2, 1) = kInf;
  expect_invalid(bad, QpDetail::kNonFinite, "Inf in H");
  bad = qp;
  bad.g[4] = nan;
  expect_invalid(bad, QpDetail::kNonFinite, "NaN in g");
  bad = qp;
  bad.A_eq(1, 0) = nan;
  expect_invalid(bad, QpDetail::kNonFinite, "NaN in A_eq");
  bad = qp;
  bad.b_eq[0] = kInf;
  expect_invalid(bad, QpDetail::kNonFinite, "Inf in b_eq");
  bad = qp;
  bad.A_in(5, 4) = -kInf;
  expect_invalid(bad, QpDetail::kNonFinite, "Inf in A_in");
  bad = qp;
  bad.lower[2] = nan;
  expect_invalid(bad, QpDetail::kNonFinite, "NaN lower");
  bad = qp;
  bad.lower[2] = kInf;
  expect_invalid(bad, QpDetail::kNonFinite, "lower = +inf");
  bad = qp;
  bad.upper[3] = -kInf;
  expect_invalid(bad, QpDetail::kNonFinite, "upper = -inf");
  bad = qp;
  bad.x_upper[0] = nan;
  expect_invalid(bad, QpDetail::kNonFinite, "NaN variable bound");
  bad = qp;
  bad.lower[1] = 1.0;
  bad.upper[1] = 0.5;
  expect_invalid(bad, QpDetail::kBoundsInverted, "lower > upper");
  bad = qp;
  bad.x_lower[2] = bad.x_upper[2] + 1e-9;
  expect_invalid(bad, QpDetail::kBoundsInverted, "x_lower > x_upper");

  // Sizes, set directly on the fixed-capacity problem.
  ASSERT_TRUE(test::CopyTo(qp, h.problem.get()));
  h.problem->g.resize(4);
  EXPECT_EQ(h.Solve(), Status::kInvalidInput);
  EXPECT_EQ(h.sol->detail, QpDetail::kBadSize);
  ASSERT_TRUE(test::CopyTo(qp, h.problem.get()));
  h.problem->upper.resize(5);
  EXPECT_EQ(h.Solve(), Status::kInvalidInput);
  ASSERT_TRUE(test::CopyTo(qp, h.problem.get()));
  h.problem->x_upper.resize(0);
  EXPECT_EQ(h.Solve(), Status::kInvalidInput);
  ASSERT_TRUE(test::CopyTo(qp, h.problem.get()));
  h.problem->A_in.resize(6, 4);
  EXPECT_EQ(h.Solve(), Status::kInvalidInput);
  ASSERT_TRUE(test::CopyTo(qp, h.problem.get()));
  EXPECT_EQ(h.Solve(), Status::kOk);  // and a good problem still solves after all that
  EXPECT_EQ(h.problem->Resize(7, 1, 1), Status::kCapacityExceeded);
  EXPECT_EQ(h.problem->Resize(6, 4, 1), Status::kCapacityExceeded);
  EXPECT_EQ(h.problem->Resize(0, 0, 0), Status::kCapacityExceeded);
  EXPECT_EQ(h.problem->num_vars(), 5);  // unchanged
  EXPECT_EQ(h.problem->Resize(6, 3, 8, true), Status::kOk);
}

// ---------------------------------------------------------------------------------------------------------------
// Degenerate and redundant constraints.

TEST(QpSolverTest, RedundantEqualitiesAreSkippedAndConsistentOnesSolve) {
  QpGenerator gen(7);
  Wbc h;
  for (int k = 0; k < 10; ++k) {
    DenseQp qp = gen.Dense(30, 8, 40, Options(k % 2 == 0));
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    const Eigen::VectorXd x_ref = h.x();
    const double f_ref = h.sol->objective;
    // Append combinations and copies of the equalities (consistent right-hand sides).
    DenseQp red = qp;
    red.A_eq.conservativeResize(12, Eigen::NoChange);
    red.b_eq.conservativeResize(12);
    red.A_eq.row(8) = qp.A_eq.row(0) + 2.0 * qp.A_eq.row(3);
    red.b_eq[8] = qp.b_eq[0] + 2.0 * qp.b_eq[3];
    red.A_eq.row(9) = qp.A_eq.row(5);
    red.b_eq[9] = qp.b_eq[5];
    red.A_eq.row(10) = -3.0 * qp.A_eq.row(7);
    red.b_eq[10] = -3.0 * qp.b_eq[7];
    red.A_eq.row(11) = qp.A_eq.row(1) - qp.A_eq.row(2) + qp.A_eq.row(6);
    red.b_eq[11] = qp.b_eq[1] - qp.b_eq[2] + qp.b_eq[6];
    ASSERT_EQ(h.Solve(red), Status::kOk) << static_cast<int>(h.sol->detail);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-9);
    EXPECT_NEAR(h.sol->objective, f_ref, 1e-9 * (1.0 + std::fabs(f_ref)));
    for (int i = 8; i < 12; ++i) EXPECT_EQ(h.sol->active_eq[static_cast<std::size_t>(i)], QpActive::kRedundant);
    EXPECT_LE(h.Kkt(red).Max(), 1e-9);
  }
}

TEST(QpSolverTest, DuplicatedAndOpposedRowsGiveTheSameSolution) {
  QpGenerator gen(8);
  Wbc h;
  for (int k = 0; k < 10; ++k) {
    DenseQp qp = gen.Dense(40, 5, 60, Options(true, 4.0));
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    const Eigen::VectorXd x_ref = h.x();
    // Repeat every active row three times (scaled, same bounds after scaling) and add each active variable bound
    // as a row as well: the working set sees many exactly dependent candidates.
    DenseQp dup = qp;
    std::vector<int> rows;
    for (int i = 0; i < qp.m_in(); ++i) {
      if (h.sol->active_in[static_cast<std::size_t>(i)] != QpActive::kInactive) rows.push_back(i);
    }
    ASSERT_GT(rows.size(), 3u);
    rows.resize(std::min<std::size_t>(rows.size(), static_cast<std::size_t>((128 - qp.m_in()) / 3)));
    const int extra = static_cast<int>(rows.size()) * 3;
    ASSERT_LE(qp.m_in() + extra, 128);
    dup.A_in.conservativeResize(qp.m_in() + extra, Eigen::NoChange);
    dup.lower.conservativeResize(qp.m_in() + extra);
    dup.upper.conservativeResize(qp.m_in() + extra);
    int r = qp.m_in();
    for (int i : rows) {
      for (double s : {1.0, 2.5, 1e-3}) {
        dup.A_in.row(r) = s * qp.A_in.row(i);
        dup.lower[r] = s * qp.lower[i];
        dup.upper[r] = s * qp.upper[i];
        ++r;
      }
    }
    ASSERT_EQ(h.Solve(dup), Status::kOk);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-9);
    EXPECT_LE(h.Kkt(dup).Max(), 1e-9);

    // An equality written as two opposed inequalities a x <= b and -a x <= -b.
    DenseQp opp = qp;
    opp.A_eq.conservativeResize(4, Eigen::NoChange);
    opp.b_eq.conservativeResize(4);
    opp.A_in.conservativeResize(qp.m_in() + 2, Eigen::NoChange);
    opp.lower.conservativeResize(qp.m_in() + 2);
    opp.upper.conservativeResize(qp.m_in() + 2);
    opp.A_in.row(qp.m_in()) = qp.A_eq.row(4);
    opp.lower[qp.m_in()] = -kInf;
    opp.upper[qp.m_in()] = qp.b_eq[4];
    opp.A_in.row(qp.m_in() + 1) = -qp.A_eq.row(4);
    opp.lower[qp.m_in() + 1] = -kInf;
    opp.upper[qp.m_in() + 1] = -qp.b_eq[4];
    ASSERT_EQ(h.Solve(opp), Status::kOk);
    EXPECT_LE(RelDiff(h.x(), x_ref), 1e-8);
    EXPECT_LE(h.Kkt(opp).Max(), 1e-9);
  }
}

TEST(QpSolverTest, VertexWithMoreActiveRowsThanVariablesSolves) {
  // 3 n rows a_i x <= a_i p all pass through p. With g = -H (p + 10 dir) and a_0 = H dir, p is the minimiser
  // (y_0 = 10, the rest 0), and all 3 n rows are active there: a maximally degenerate vertex.
  QpGenerator gen(9);
  Wbc h;
  for (int k = 0; k < 10; ++k) {
    const int n = gen.UniformInt(2, 40);
    DenseQp qp = Unconstrained(&gen, n, 100.0);
    const Eigen::VectorXd p = gen.RandomVector(n);
    const Eigen::VectorXd dir = gen.RandomVector(n).normalized();
    qp.g = -qp.H * (p + 10.0 * dir);
    const int m = 3 * n;
    qp.A_in = gen.RandomMatrix(m, n);
    qp.A_in.row(0) = (qp.H * dir).transpose();
    qp.lower = Eigen::VectorXd::Constant(m, -kInf);
    qp.upper = qp.A_in * p;
    ASSERT_EQ(h.Solve(qp), Status::kOk);
    EXPECT_LE(RelDiff(h.x(), p), 1e-9);
    EXPECT_LE(h.Kkt(qp).Max(), 1e-10);
    EXPECT_LE(h.sol->num_active, n);
  }
}

TEST(QpSolverTest, AllVariablesFixedIsAPoint) {
  QpGenerator gen(10);
  Small h;
  DenseQp qp = Unconstrained(&gen, 6, 10.0);
  qp.x_lower = gen.RandomVector(6);
  qp.x_upper = qp.x_lower;
  ASSERT_EQ(h.Solve(qp), Status::kOk);
  EXPECT_LE(RelDiff(h.x(), qp.x_lower), 1e-15);
  EXPECT_EQ(h.sol->num_active, 6);
  EXPECT_LE(h.Kkt(qp).stationarity, 1e-12);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(h.sol->active_bound[static_cast<std::size_t>(j)], QpActive::kEquality);
}

// ---------------------------------------------------------------------------------------------------------------
// Bounded work, warm starts.

TEST(QpSolverTest, IterationCapIsRespected) {
  QpGenerator gen(11);
  const DenseQp qp = gen.WbcLike();
  Wbc free_run;
  ASSERT_EQ(free_run.Solve(qp), Status::kOk);
  ASSERT_GT(free_run.sol->iterations, 10);
  for (int cap : {0, 1, 2, 5, free_run.sol->iterations - 1}) {
    QpSolverConfig cfg;
    cfg.max_iterations = cap;
    Wbc h(cfg);
    EXPECT_EQ(h.Solve(qp), Status::kIterationLimit) << cap;
    EXPECT_EQ(h.sol->iterations, cap);
    EXPECT_EQ(h.sol->detail, QpDetail::kIterationLimit);
    EXPECT_TRUE(h.sol->x.allFinite());
    // The capped iterate is reported with its violation (the constraints not yet added), for the caller's check.
    EXPECT_GT(h.sol->max_violation, h.solver->config().feasibility_tolerance) << cap;
  }
  EXPECT_EQ(free_run.sol->max_violation, 0.0);
  QpSolverConfig cfg;
  cfg.max_iterations = free_run.sol->iterations;
  Wbc exact(cfg);
  EXPECT_EQ(exact.Solve(qp), Status::kOk);
}

TEST(QpSolverTest, WarmStartGivesTheColdSolutionWithFewerIterations) {
  QpGenerator gen(12);
  QpSolverConfig warm_cfg;
  warm_cfg.warm_start = true;
  Wbc warm(warm_cfg);
  Wbc cold;
  const DenseQp base = gen.WbcLike();
  const Eigen::VectorXd dg = gen.RandomVector(base.n(), 0.02 * base.g.lpNorm<Eigen::Infinity>());
  const Eigen::VectorXd db = gen.RandomVector(base.m_eq(), 0.05);
  int warm_iterations = 0;
  int cold_iterations = 0;
  for (int k = 0; k < 30; ++k) {
    DenseQp qp = base;
    qp.g += std::sin(0.2 * k) * dg;
    qp.b_eq += std::cos(0.3 * k) * db;
    if (k == 20) qp.g = -qp.g;  // a jump: the previous working set is a poor guess, the answer must still be right
    ASSERT_EQ(cold.Solve(qp), Status::kOk);
    ASSERT_EQ(warm.Solve(qp), Status::kOk);
    EXPECT_EQ(warm.sol->warm_started, k > 0);
    EXPECT_LE(RelDiff(warm.x(), cold.x()), 1e-9) << k;
    EXPECT_LE(warm.Kkt(qp).Max(), 1e-9);
    if (k > 0) {
      warm_iterations += warm.sol->iterations;
      cold_iterations += cold.sol->iterations;
    }
  }
  std::printf("warm-start iterations over 29 ticks: warm %d, cold %d\n", warm_iterations, cold_iterations);
  EXPECT_LT(warm_iterations * 5, cold_iterations);
  // A different size is not warm started; ResetWarmStart forgets.
  ASSERT_EQ(warm.Solve(gen.Dense(20, 2, 10, {})), Status::kOk);
  EXPECT_FALSE(warm.sol->warm_started);
  warm.solver->ResetWarmStart();
  ASSERT_EQ(warm.Solve(base), Status::kOk);
  EXPECT_FALSE(warm.sol->warm_started);
}

TEST(QpSolverTest, WarmStartFromAnUnrelatedProblemOfTheSameSizeIsStillCorrect) {
  QpGenerator gen(13);
  QpSolverConfig cfg;
  cfg.warm_start = true;
  Wbc warm(cfg);
  Wbc cold;
  for (int k = 0; k < 20; ++k) {
    const DenseQp qp = k % 2 == 0 ? gen.WbcLike(4) : gen.Dense(55, 18, 100, Options(false));
    ASSERT_EQ(cold.Solve(qp), Status::kOk);
    ASSERT_EQ(warm.Solve(qp), Status::kOk);
    EXPECT_LE(RelDiff(warm.x(), cold.x()), 1e-9) << k;
    EXPECT_LE(warm.Kkt(qp).Max(), 1e-9);
  }
}

TEST(QpSolverTest, TinyCapacitiesInstantiate) {
  QpSolver<1, 0, 0> s1;
  QpSolver<1, 0, 0>::Problem p1;
  QpSolver<1, 0, 0>::Solution o1;
  ASSERT_EQ(p1.Resize(1, 0, 0, true), Status::kOk);
  p1.H(0, 0) = 2.0;
  p1.g[0] = -4.0;  // minimiser 2
  p1.x_upper[0] = 1.5;
  ASSERT_EQ(s1.Solve(p1, &o1), Status::kOk);
  EXPECT_DOUBLE_EQ(o1.x[0], 1.5);
  EXPECT_NEAR(o1.y_bound[0], 1.0, 1e-14);  // 2 * 1.5 - 4 + y = 0

  QpSolver<3, 0, 2> s2;
  QpSolver<3, 0, 2>::Problem p2;
  QpSolver<3, 0, 2>::Solution o2;
  ASSERT_EQ(p2.Resize(3, 0, 2), Status::kOk);
  p2.H.setIdentity();
  p2.g.setConstant(-1.0);
  p2.A_in.setOnes();
  p2.upper.setConstant(1.0);  // the same row twice
  ASSERT_EQ(s2.Solve(p2, &o2), Status::kOk);
  EXPECT_NEAR(o2.x.sum(), 1.0, 1e-15);
  EXPECT_NEAR(o2.y_in.sum(), 2.0 / 3.0, 1e-15);
}

}  // namespace
}  // namespace strider::wbc
