// SPDX-License-Identifier: MIT
// The hand-written gradient, Jacobian and Hessian of the SRBD NLP against central finite differences, and the
// structural properties Ipopt relies on (lower triangle, no duplicates, pattern covers every nonzero).
#include "control/mpc/srbd_problem.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/srbd_math.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "tests/control/mpc/mpc_test_support.hpp"

namespace strider::mpc {
namespace {

using P = SrbdProblem;
constexpr int kN = P::kNumVars;
constexpr int kM = P::kNumRows;

// A plausible, generic point: walking references, random perturbations, unit quaternions, positive ray weights,
// random multipliers. Node 0 is perturbed too (the derivatives must hold for every x).
struct Point {
  std::vector<double> x = std::vector<double>(kN);
  std::vector<double> mult = std::vector<double>(kM);
};

Point MakePoint(P* prob, unsigned seed, double t0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MpcConfig cfg = test::DeterministicConfig();
  cfg.inertia_B << 3.6, 0.1, -0.2, 0.1, 3.3, 0.05, -0.2, 0.05, 0.75;  // full inertia exercises all terms
  cfg.weights.orientation = 3.0;
  cfg.weights.tilt = 7.0;  // differs from orientation: the derivatives must weight each component by its own
  cfg.weights.tilt_open_floor = 11.0;  // ... and so does the open-floor tilt weight (one horizon of the two below)
  cfg.weights.com_xy = 2.0;
  prob->Init(cfg);
  core::ContactPlan plan = test::MakeWalkPlan(6);
  for (int c = 2; c < plan.count; ++c) plan.contact[static_cast<std::size_t>(c)].yaw = 0.3 * u(rng);  // turning
  SrbdState st = test::StandingState(plan, cfg, t0);
  EXPECT_EQ(BuildSchedule(plan, st, cfg, &prob->params()), core::Status::kOk);
  prob->params().open_floor = t0 > 1.0;
  prob->Prepare();
  int slots = 0;
  for (const auto& sl : prob->params().slot) slots += sl.used ? 1 : 0;
  EXPECT_GE(slots, 3);  // the horizon spans stance on several contacts
  Point pt;
  for (int k = 0; k <= P::kN; ++k) {
    double* xk = pt.x.data() + P::X(k);
    xk[P::kR + 0] = 0.1 * k + 0.05 * u(rng);
    xk[P::kR + 1] = 0.05 * u(rng);
    xk[P::kR + 2] = 0.7 + 0.05 * u(rng);
    Eigen::Vector4d q(0.1 * u(rng), 0.1 * u(rng), 0.3 * u(rng), 1.0);
    q.normalize();
    for (int c = 0; c < 4; ++c) xk[P::kQ + c] = q[c];
    for (int o = 0; o < 3; ++o) xk[P::kV + o] = 0.5 * u(rng);
    for (int o = 0; o < 3; ++o) xk[P::kW + o] = 1.5 * u(rng);
    if (k == P::kN) break;
    double* uk = pt.x.data() + P::U(k);
    for (int l = 0; l < P::kNu; ++l) uk[l] = 40.0 + 30.0 * u(rng);
  }
  for (int s = 0; s < P::kSlots; ++s)
    for (int a = 0; a < 3; ++a) pt.x[static_cast<std::size_t>(P::F(s) + a)] = 0.3 * u(rng);
  for (int r = 0; r < kM; ++r) pt.mult[static_cast<std::size_t>(r)] = u(rng);
  return pt;
}

Eigen::MatrixXd DenseJacobian(const P& prob, const double* x) {
  std::vector<int> rows(static_cast<std::size_t>(prob.nnz_jac())), cols(rows.size());
  std::vector<double> vals(rows.size());
  prob.JacobianStructure(rows.data(), cols.data());
  prob.JacobianValues(x, vals.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kM, kN);
  for (std::size_t e = 0; e < rows.size(); ++e) J(rows[e], cols[e]) += vals[e];
  return J;
}

Eigen::MatrixXd DenseHessian(const P& prob, const double* x, double sigma, const double* mult) {
  std::vector<int> rows(static_cast<std::size_t>(prob.nnz_hess())), cols(rows.size());
  std::vector<double> vals(rows.size());
  prob.HessianStructure(rows.data(), cols.data());
  prob.HessianValues(x, sigma, mult, vals.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kN, kN);
  for (std::size_t e = 0; e < rows.size(); ++e) {
    H(rows[e], cols[e]) += vals[e];
    if (rows[e] != cols[e]) H(cols[e], rows[e]) += vals[e];
  }
  return H;
}

Eigen::VectorXd LagrangianGradient(const P& prob, const std::vector<double>& x, double sigma,
                                   const std::vector<double>& mult) {
  std::vector<double> g(kN);
  prob.Gradient(x.data(), g.data());
  const Eigen::MatrixXd J = DenseJacobian(prob, x.data());
  const Eigen::Map<const Eigen::VectorXd> mu(mult.data(), kM);
  return sigma * Eigen::Map<const Eigen::VectorXd>(g.data(), kN) + J.transpose() * mu;
}

// Max |a - b| / (1 + |b|) over entries.
double RelErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return ((a - b).array().abs() / (1.0 + b.array().abs())).maxCoeff();
}

class SrbdProblemTest : public ::testing::TestWithParam<double> {};

TEST_P(SrbdProblemTest, GradientMatchesFiniteDifferences) {
  P prob;
  Point pt = MakePoint(&prob, 1, GetParam());
  std::vector<double> g(kN);
  prob.Gradient(pt.x.data(), g.data());
  Eigen::VectorXd fd(kN);
  for (int v = 0; v < kN; ++v) {
    std::vector<double> xp = pt.x, xm = pt.x;
    const double h = 1e-6 * std::max(1.0, std::abs(pt.x[static_cast<std::size_t>(v)]));
    xp[static_cast<std::size_t>(v)] += h;
    xm[static_cast<std::size_t>(v)] -= h;
    fd[v] = (prob.Objective(xp.data()) - prob.Objective(xm.data())) / (2 * h);
  }
  EXPECT_LT(RelErr(Eigen::Map<Eigen::VectorXd>(g.data(), kN), fd), 1e-5);
}

TEST_P(SrbdProblemTest, JacobianMatchesFiniteDifferences) {
  P prob;
  Point pt = MakePoint(&prob, 2, GetParam());
  const Eigen::MatrixXd J = DenseJacobian(prob, pt.x.data());
  Eigen::MatrixXd fd(kM, kN);
  std::vector<double> gp(kM), gm(kM);
  for (int v = 0; v < kN; ++v) {
    std::vector<double> xp = pt.x, xm = pt.x;
    const double h = 1e-6;
    xp[static_cast<std::size_t>(v)] += h;
    xm[static_cast<std::size_t>(v)] -= h;
    prob.Constraints(xp.data(), gp.data());
    prob.Constraints(xm.data(), gm.data());
    for (int r = 0; r < kM; ++r)
      fd(r, v) = (gp[static_cast<std::size_t>(r)] - gm[static_cast<std::size_t>(r)]) / (2 * h);
  }
  EXPECT_LT(RelErr(J, fd), 1e-6);
  // The pattern covers every nonzero of the true Jacobian.
  std::vector<int> rows(static_cast<std::size_t>(prob.nnz_jac())), cols(rows.size());
  prob.JacobianStructure(rows.data(), cols.data());
  Eigen::MatrixXi in(kM, kN);
  in.setZero();
  for (std::size_t e = 0; e < rows.size(); ++e) in(rows[e], cols[e]) = 1;
  double outside = 0.0;
  for (int r = 0; r < kM; ++r)
    for (int v = 0; v < kN; ++v)
      if (!in(r, v)) outside = std::max(outside, std::abs(fd(r, v)));
  EXPECT_LT(outside, 1e-7);
}

TEST_P(SrbdProblemTest, HessianMatchesFiniteDifferencesOfTheLagrangianGradient) {
  P prob;
  Point pt = MakePoint(&prob, 3, GetParam());
  const double sigma = 0.7;
  const Eigen::MatrixXd H = DenseHessian(prob, pt.x.data(), sigma, pt.mult.data());
  Eigen::MatrixXd fd(kN, kN);
  for (int v = 0; v < kN; ++v) {
    std::vector<double> xp = pt.x, xm = pt.x;
    const double h = 1e-5;
    xp[static_cast<std::size_t>(v)] += h;
    xm[static_cast<std::size_t>(v)] -= h;
    fd.col(v) = (LagrangianGradient(prob, xp, sigma, pt.mult) - LagrangianGradient(prob, xm, sigma, pt.mult)) / (2 * h);
  }
  EXPECT_LT(RelErr(H, fd), 1e-5);
  std::vector<int> rows(static_cast<std::size_t>(prob.nnz_hess())), cols(rows.size());
  prob.HessianStructure(rows.data(), cols.data());
  Eigen::MatrixXi in(kN, kN);
  in.setZero();
  for (std::size_t e = 0; e < rows.size(); ++e) in(rows[e], cols[e]) = in(cols[e], rows[e]) = 1;
  double outside = 0.0;
  for (int a = 0; a < kN; ++a)
    for (int b = 0; b < kN; ++b)
      if (!in(a, b)) outside = std::max(outside, std::abs(fd(a, b)));
  EXPECT_LT(outside, 1e-6);
}

// t0 = 0.3: double stance then the first swing; t0 = 1.13: mid-walk, node times off the gait grid.
INSTANTIATE_TEST_SUITE_P(Horizons, SrbdProblemTest, ::testing::Values(0.3, 1.13));

TEST(SrbdProblemTiltTest, OpenFloorChangesOnlyTheTiltWeight) {
  // The same point with and without open_floor: the objectives differ by exactly
  // (tilt_open_floor - tilt) * sum over nodes 1..N of (q_x^2 + q_y^2) (q_ref has no tilt), nothing else.
  P prob;
  Point pt = MakePoint(&prob, 3, 0.3);
  ASSERT_FALSE(prob.params().open_floor);
  const double off = prob.Objective(pt.x.data());
  prob.params().open_floor = true;
  const double on = prob.Objective(pt.x.data());
  double tilt2 = 0.0;
  for (int k = 1; k <= P::kN; ++k) {
    const double* q = pt.x.data() + P::X(k) + P::kQ;
    tilt2 += q[0] * q[0] + q[1] * q[1];
  }
  ASSERT_GT(tilt2, 1e-4);
  EXPECT_NEAR(on - off, (11.0 - 7.0) * tilt2, 1e-9 * std::abs(off));
}

TEST(SrbdProblemStructureTest, LowerTriangleNoDuplicatesAndSizes) {
  P prob;
  MakePoint(&prob, 4, 1.13);
  std::vector<int> rows(static_cast<std::size_t>(prob.nnz_hess())), cols(rows.size());
  prob.HessianStructure(rows.data(), cols.data());
  std::set<std::pair<int, int>> seen;
  for (std::size_t e = 0; e < rows.size(); ++e) {
    EXPECT_GE(rows[e], cols[e]);
    EXPECT_LT(rows[e], kN);
    EXPECT_TRUE(seen.insert({rows[e], cols[e]}).second);
  }
  std::vector<int> jr(static_cast<std::size_t>(prob.nnz_jac())), jc(jr.size());
  prob.JacobianStructure(jr.data(), jc.data());
  std::set<std::pair<int, int>> js;
  for (std::size_t e = 0; e < jr.size(); ++e) {
    EXPECT_LT(jr[e], kM);
    EXPECT_LT(jc[e], kN);
    EXPECT_TRUE(js.insert({jr[e], jc[e]}).second);
  }
  EXPECT_EQ(kN, 13 * 21 + 16 * 20 + 24);
  EXPECT_EQ(kM, 13 * 20);
  RecordProperty("nnz_jac", prob.nnz_jac());
  RecordProperty("nnz_hess", prob.nnz_hess());
}

// Everything the Ipopt callbacks and the per-solve set-up call reuses the arrays sized in Init.
TEST(SrbdProblemNoAllocTest, CallbacksAndScheduleNeverAllocate) {
  P prob;
  Point pt = MakePoint(&prob, 5, 0.6);
  std::vector<double> xl(kN), xu(kN), grad(kN), g(kM);
  std::vector<int> jr(1000 * 10), jc(jr.size()), hr(jr.size()), hc(jr.size());
  std::vector<double> jv(jr.size()), hv(jr.size());
  const core::ContactPlan plan = test::MakeWalkPlan(6);
  const MpcConfig cfg = test::DeterministicConfig();
  double acc = 0.0;
  firmware::ScopedAllocCount count;
  for (int n = 0; n < 200; ++n) {
    (void)BuildSchedule(plan, test::StandingState(plan, cfg, 0.01 * n), cfg, &prob.params());
    prob.Prepare();
    prob.Bounds(xl.data(), xu.data());
    acc += prob.Objective(pt.x.data());
    prob.Gradient(pt.x.data(), grad.data());
    prob.Constraints(pt.x.data(), g.data());
    prob.JacobianStructure(jr.data(), jc.data());
    prob.JacobianValues(pt.x.data(), jv.data());
    prob.HessianStructure(hr.data(), hc.data());
    prob.HessianValues(pt.x.data(), 1.0, pt.mult.data(), hv.data());
  }
  EXPECT_EQ(count.Stop(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
  EXPECT_LE(prob.nnz_jac(), static_cast<int>(jr.size()));
  EXPECT_LE(prob.nnz_hess(), static_cast<int>(hr.size()));
}

TEST(SrbdMathTest, HomogeneousRotationMatchesEigenOnUnitQuaternions) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int t = 0; t < 20; ++t) {
    Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    const Eigen::Quaterniond e(q[3], q[0], q[1], q[2]);
    EXPECT_LT((detail::RotHom(q) - e.toRotationMatrix()).norm(), 1e-12);
    // Euler's theorem for a quadratic form: sum_c q_c dR/dq_c = 2 R.
    core::Mat3 s = core::Mat3::Zero();
    for (int c = 0; c < 4; ++c) s += q[c] * detail::RotHomDeriv(q, c);
    EXPECT_LT((s - 2 * detail::RotHom(q)).norm(), 1e-12);
  }
}

TEST(SrbdMathTest, IncrementIsUnitAndRotatesAboutTheAngularVelocity) {
  const core::Vec3 w(0.3, -0.8, 1.1);
  const double dt = 0.075;
  detail::Increment inc;
  detail::EvalIncrement(0.5 * dt * w, true, &inc);
  EXPECT_NEAR(inc.h.norm(), 1.0, 1e-15);
  const Eigen::Quaterniond h(inc.h[3], inc.h[0], inc.h[1], inc.h[2]);
  const Eigen::AngleAxisd aa(h);
  EXPECT_LT((aa.axis() - w.normalized()).norm(), 1e-12);
  EXPECT_NEAR(aa.angle(), w.norm() * dt, 1e-4);  // third-order error of the Cayley map
  // First and second derivatives against central differences.
  const core::Vec3 u = 0.5 * dt * w;
  for (int a = 0; a < 3; ++a) {
    detail::Increment p, m;
    const double h1 = 1e-6;
    detail::EvalIncrement(u + h1 * core::Vec3::Unit(a), true, &p);
    detail::EvalIncrement(u - h1 * core::Vec3::Unit(a), true, &m);
    EXPECT_LT(((p.h - m.h) / (2 * h1) - inc.dh.col(a)).norm(), 1e-8);
    for (int c = 0; c < 4; ++c) {
      const auto uc = static_cast<std::size_t>(c);
      EXPECT_LT(((p.dh.row(c) - m.dh.row(c)).transpose() / (2 * h1) - inc.d2h[uc].col(a)).norm(), 1e-7);
    }
  }
}

}  // namespace
}  // namespace strider::mpc
