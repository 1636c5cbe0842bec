// SPDX-License-Identifier: MIT
// Seeded generators of feasible convex QPs (dense random and WBC-structured) and an independent KKT checker, shared
// by the QP solver tests and benchmarks. Test-side code: uses dynamic Eigen and may allocate.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "control/core/status.hpp"

namespace strider::wbc::test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A QP in plain dynamic matrices: min 1/2 x'Hx + g'x, A_eq x = b_eq, lower <= A_in x <= upper,
/// x_lower <= x <= x_upper (empty vectors: no variable bounds).
struct DenseQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd A_in;
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  Eigen::VectorXd x_lower;
  Eigen::VectorXd x_upper;
  Eigen::VectorXd x_feasible;     ///< the point the constraints were built around
  bool degenerate = false;        ///< by construction the multipliers need not be unique (dependent active rows)
  std::vector<int> duplicate_of;  ///< per row of A_in: the earlier row it repeats (scaled), or -1
  std::string name;

  int n() const { return static_cast<int>(H.rows()); }
  int m_eq() const { return static_cast<int>(A_eq.rows()); }
  int m_in() const { return static_cast<int>(A_in.rows()); }
  bool has_bounds() const { return x_lower.size() != 0; }
};

/// The same QP without the rows that repeat earlier ones (the same feasible set, for a reference solver that needs
/// linearly independent constraints).
inline DenseQp WithoutDuplicates(const DenseQp& qp) {
  DenseQp out = qp;
  int keep = 0;
  for (int i = 0; i < qp.m_in(); ++i) {
    if (!qp.duplicate_of.empty() && qp.duplicate_of[static_cast<std::size_t>(i)] >= 0) continue;
    out.A_in.row(keep) = qp.A_in.row(i);
    out.lower[keep] = qp.lower[i];
    out.upper[keep] = qp.upper[i];
    ++keep;
  }
  out.A_in.conservativeResize(keep, qp.n());
  out.lower.conservativeResize(keep);
  out.upper.conservativeResize(keep);
  out.duplicate_of.assign(static_cast<std::size_t>(keep), -1);
  return out;
}

/// Copies a DenseQp into a solver's fixed-capacity problem (test setup, not RT).
template <class Problem>
bool CopyTo(const DenseQp& qp, Problem* p) {
  if (p->Resize(qp.n(), qp.m_eq(), qp.m_in(), qp.has_bounds()) != strider::core::Status::kOk) return false;
  p->H = qp.H;
  p->g = qp.g;
  if (qp.m_eq() > 0) p->A_eq = qp.A_eq;
  p->b_eq = qp.b_eq;
  if (qp.m_in() > 0) p->A_in = qp.A_in;
  p->lower = qp.lower;
  p->upper = qp.upper;
  if (qp.has_bounds()) {
    p->x_lower = qp.x_lower;
    p->x_upper = qp.x_upper;
  }
  return true;
}

class QpGenerator {
 public:
  explicit QpGenerator(std::uint64_t seed) : rng_(seed) {}

  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int UniformInt(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  Eigen::MatrixXd RandomMatrix(int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = Uniform(-1.0, 1.0);
    return m;
  }
  Eigen::VectorXd RandomVector(int n, double scale = 1.0) { return scale * RandomMatrix(n, 1).col(0); }

  /// H = Q diag(lambda) Q^T with log-uniform eigenvalues of condition number `cond`.
  Eigen::MatrixXd RandomSpd(int n, double cond) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(RandomMatrix(n, n));
    const Eigen::MatrixXd Q = qr.householderQ();
    Eigen::VectorXd lambda(n);
    for (int i = 0; i < n; ++i) lambda[i] = std::pow(cond, Uniform(0.0, 1.0)) / std::sqrt(cond);
    Eigen::MatrixXd H = Q * lambda.asDiagonal() * Q.transpose();
    return 0.5 * (H + H.transpose());
  }

  struct DenseOptions {
    bool bounds = false;
    double p_equal_row = 0.0;  ///< probability that an inequality row has lower == upper
    double p_fixed_var = 0.0;  ///< probability that a variable bound is fixed (x_lower == x_upper)
    double p_duplicate = 0.0;  ///< probability that a row repeats an earlier row (degenerate)
    double cond = 1e3;
    double pull = 3.0;  ///< distance of the unconstrained minimiser from the feasible point (x scale)
  };

  /// A random dense feasible QP: constraints are built around a random point x0 (so x0 is feasible), the
  /// unconstrained minimiser is placed `pull` away so that a fair share of the rows end up active.
  DenseQp Dense(int n, int m_eq, int m_in, const DenseOptions& o) {
    DenseQp qp;
    qp.H = RandomSpd(n, o.cond);
    const Eigen::VectorXd x0 = RandomVector(n);
    qp.x_feasible = x0;
    const Eigen::VectorXd x_unc = x0 + RandomVector(n, o.pull);
    qp.g = -qp.H * x_unc;
    qp.A_eq = RandomMatrix(m_eq, n);
    qp.b_eq = qp.A_eq * x0;
    int equality_count = m_eq;
    qp.A_in = RandomMatrix(m_in, n);
    qp.lower.resize(m_in);
    qp.upper.resize(m_in);
    qp.duplicate_of.assign(static_cast<std::size_t>(m_in), -1);
    for (int i = 0; i < m_in; ++i) {
      if (i > 0 && Chance(o.p_duplicate)) {
        const int src = UniformInt(0, i - 1);
        // A repeated equality counts as one more equality for Ipopt (it needs fewer equalities than variables).
        const bool equality = qp.lower[src] == qp.upper[src];
        if (!equality || equality_count < n - 1) {
          if (equality) ++equality_count;
          const double scale = Chance(0.5) ? 1.0 : Uniform(0.5, 2.0);
          qp.A_in.row(i) = qp.A_in.row(src) * scale;
          qp.lower[i] = qp.lower[src] * scale;
          qp.upper[i] = qp.upper[src] * scale;
          qp.degenerate = true;
          qp.duplicate_of[static_cast<std::size_t>(i)] = src;
          continue;
        }
      }
      if (Chance(0.2)) {  // sparse row
        for (int j = 0; j < n; ++j)
          if (Chance(0.6)) qp.A_in(i, j) = 0.0;
        if (qp.A_in.row(i).squaredNorm() == 0.0) qp.A_in(i, UniformInt(0, n - 1)) = 1.0;
      }
      const double v = qp.A_in.row(i).dot(x0);
      const double type = Uniform(0.0, 1.0);
      // Some rows pass through x0: when x0 becomes the optimal vertex, more than n rows can be active there.
      const double lo_margin = Chance(0.15) ? 0.0 : Uniform(0.0, 1.0);
      const double up_margin = Chance(0.15) ? 0.0 : Uniform(0.0, 1.0);
      if (equality_count < n - 1 && Chance(o.p_equal_row)) {
        qp.lower[i] = qp.upper[i] = v;
        ++equality_count;
      } else if (type < 0.35) {
        qp.lower[i] = v - lo_margin;
        qp.upper[i] = v + (lo_margin == 0.0 && up_margin == 0.0 ? Uniform(0.1, 1.0) : up_margin);
      } else if (type < 0.65) {
        qp.lower[i] = v - lo_margin;
        qp.upper[i] = kInf;
      } else if (type < 0.95) {
        qp.lower[i] = -kInf;
        qp.upper[i] = v + up_margin;
      } else {
        qp.lower[i] = -kInf;
        qp.upper[i] = kInf;
      }
    }
    if (o.bounds) {
      qp.x_lower.resize(n);
      qp.x_upper.resize(n);
      for (int j = 0; j < n; ++j) {
        if (equality_count < n - 1 && Chance(o.p_fixed_var)) {
          qp.x_lower[j] = qp.x_upper[j] = x0[j];
          ++equality_count;
          continue;
        }
        qp.x_lower[j] = Chance(0.15) ? -kInf : x0[j] - Uniform(0.0, 1.5);
        qp.x_upper[j] = Chance(0.15) ? kInf : x0[j] + Uniform(0.0, 1.5);
      }
    }
    qp.name = "dense " + std::to_string(n) + "/" + std::to_string(m_eq) + "/" + std::to_string(m_in) +
              (o.bounds ? "+bounds" : "");
    return qp;
  }

  /// A QP shaped like the whole-body controller's: x = [qdd (31), f (8 contact points x 3)] = 55 variables;
  /// 18 equalities (6 floating-base dynamics rows + 12 stance contact-acceleration rows); 100 rows: 32 friction
  /// pyramid faces, 8 normal-force bounds (swing points: 0 <= f_z <= 0, i.e. lower == upper), 25 torque limits,
  /// 25 joint-acceleration limits, 10 dense rows. Swing points sit at the pyramid's apex f = 0 where five faces meet
  /// in three dimensions: a degenerate vertex with dependent active rows. Tasks give H = J^T W J + w_f I_f + reg I.
  DenseQp WbcLike(int stance_points = 4, double reg = 1e-4) {
    constexpr int kNv = 31;
    constexpr int kPoints = 8;
    constexpr int kNf = 3 * kPoints;
    constexpr int n = kNv + kNf;
    constexpr double kMu = 0.5;
    DenseQp qp;
    qp.degenerate = true;
    // Feasible point: stance points inside the cone, swing points at zero force.
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
    x0.head(kNv) = RandomVector(kNv, 3.0);
    for (int c = 0; c < stance_points; ++c) {
      const double fz = Uniform(40.0, 150.0);
      x0[kNv + 3 * c + 0] = Uniform(-0.7, 0.7) * kMu * fz;
      x0[kNv + 3 * c + 1] = Uniform(-0.7, 0.7) * kMu * fz;
      x0[kNv + 3 * c + 2] = fz;
    }
    qp.x_feasible = x0;
    // Equalities: dense dynamics rows on all variables, contact rows on qdd only.
    qp.A_eq = Eigen::MatrixXd::Zero(18, n);
    qp.A_eq.block(0, 0, 6, kNv) = RandomMatrix(6, kNv) * 10.0;
    qp.A_eq.block(0, kNv, 6, kNf) = RandomMatrix(6, kNf);
    qp.A_eq.block(6, 0, 12, kNv) = RandomMatrix(12, kNv);
    qp.b_eq = qp.A_eq * x0;
    // Rows.
    qp.A_in = Eigen::MatrixXd::Zero(100, n);
    qp.lower = Eigen::VectorXd::Constant(100, -kInf);
    qp.upper = Eigen::VectorXd::Constant(100, kInf);
    int r = 0;
    for (int c = 0; c < kPoints; ++c) {
      const int f = kNv + 3 * c;
      for (int t = 0; t < 2; ++t) {
        for (double s : {1.0, -1.0}) {  // s f_t - mu f_z <= 0
          qp.A_in(r, f + t) = s;
          qp.A_in(r, f + 2) = -kMu;
          qp.upper[r] = 0.0;
          ++r;
        }
      }
    }
    for (int c = 0; c < kPoints; ++c) {
      qp.A_in(r, kNv + 3 * c + 2) = 1.0;
      qp.lower[r] = 0.0;
      qp.upper[r] = c < stance_points ? 500.0 : 0.0;
      ++r;
    }
    const Eigen::MatrixXd M_a = RandomMatrix(25, kNv) * 5.0;
    const Eigen::MatrixXd J_a = RandomMatrix(25, kNf) * 0.3;
    for (int j = 0; j < 25; ++j, ++r) {
      qp.A_in.block(r, 0, 1, kNv) = M_a.row(j);
      qp.A_in.block(r, kNv, 1, kNf) = -J_a.row(j);
      const double tau0 = qp.A_in.row(r).dot(x0);
      const double limit = std::fabs(tau0) + (Chance(0.3) ? 0.0 : Uniform(1.0, 40.0));
      qp.lower[r] = -limit;
      qp.upper[r] = limit;
    }
    for (int j = 0; j < 25; ++j, ++r) {
      qp.A_in(r, 6 + j) = 1.0;
      const double limit = std::fabs(x0[6 + j]) + Uniform(0.0, 10.0);
      qp.lower[r] = -limit;
      qp.upper[r] = limit;
    }
    for (int j = 0; j < 10; ++j, ++r) {
      qp.A_in.row(r) = RandomMatrix(1, n);
      const double v = qp.A_in.row(r).dot(x0);
      qp.lower[r] = v - Uniform(0.0, 20.0);
      qp.upper[r] = v + Uniform(0.0, 20.0);
    }
    // Objective: 30 task rows on qdd with weights, force tracking of an "MPC" force, regularisation.
    const Eigen::MatrixXd J_t = RandomMatrix(30, kNv);
    Eigen::VectorXd W(30);
    for (int i = 0; i < 30; ++i) W[i] = std::pow(10.0, Uniform(0.0, 2.0));
    const Eigen::VectorXd a_des = RandomVector(30, 20.0);
    Eigen::VectorXd f_ref = Eigen::VectorXd::Zero(kNf);
    for (int c = 0; c < kPoints; ++c) {
      f_ref[3 * c + 0] = Uniform(-30.0, 30.0);
      f_ref[3 * c + 1] = Uniform(-30.0, 30.0);
      f_ref[3 * c + 2] = Uniform(0.0, 200.0);
    }
    const double w_f = 1e-2;
    qp.H = Eigen::MatrixXd::Zero(n, n);
    qp.H.topLeftCorner(kNv, kNv) = J_t.transpose() * W.asDiagonal() * J_t;
    qp.H.bottomRightCorner(kNf, kNf) += w_f * Eigen::MatrixXd::Identity(kNf, kNf);
    qp.H += reg * Eigen::MatrixXd::Identity(n, n);
    qp.H = 0.5 * (qp.H + qp.H.transpose());
    qp.g = Eigen::VectorXd::Zero(n);
    qp.g.head(kNv) = -J_t.transpose() * W.asDiagonal() * a_des;
    qp.g.tail(kNf) = -w_f * f_ref;
    qp.name = "wbc-like 55/18/100, " + std::to_string(stance_points) + " stance points";
    return qp;
  }

  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

/// Independent KKT measures of (x, y) for a DenseQp, each scaled to be dimensionless:
/// H x + g + A_eq^T y_eq + A_in^T y_in + y_bound = 0, feasibility, complementarity and the sign of each multiplier
/// (y <= 0 at a lower bound, >= 0 at an upper bound, only where the bound is finite).
struct KktReport {
  double stationarity = 0.0;
  double primal = 0.0;
  double complementarity = 0.0;
  double dual_sign = 0.0;
  double Max() const { return std::max({stationarity, primal, complementarity, dual_sign}); }
};

inline KktReport CheckKkt(const DenseQp& qp, const Eigen::VectorXd& x, const Eigen::VectorXd& y_eq,
                          const Eigen::VectorXd& y_in, const Eigen::VectorXd& y_bound) {
  KktReport rep;
  Eigen::VectorXd grad = qp.H * x + qp.g;
  if (qp.m_eq() > 0) grad += qp.A_eq.transpose() * y_eq;
  if (qp.m_in() > 0) grad += qp.A_in.transpose() * y_in;
  if (qp.has_bounds()) grad += y_bound;
  double scale = 1.0 + qp.g.lpNorm<Eigen::Infinity>() + qp.H.lpNorm<Eigen::Infinity>() * x.lpNorm<Eigen::Infinity>();
  rep.stationarity = grad.lpNorm<Eigen::Infinity>() / scale;
  auto side = [&rep](double ax, double lo, double up, double y, double row_norm) {
    const double nrm = std::max(row_norm, 1e-300);
    const double viol = std::max({0.0, lo - ax, ax - up}) / nrm;
    rep.primal = std::max(
        rep.primal,
        viol /
            (1.0 + std::max(std::isfinite(lo) ? std::fabs(lo) : 0.0, std::isfinite(up) ? std::fabs(up) : 0.0) / nrm));
    if (y < 0.0) {  // lower side
      const double slack = std::isfinite(lo) ? std::fabs(ax - lo) / nrm : kInf;
      rep.complementarity = std::max(rep.complementarity, -y * nrm * std::min(slack, 1e300));
      if (!std::isfinite(lo)) rep.dual_sign = std::max(rep.dual_sign, -y * nrm);
    } else if (y > 0.0) {
      const double slack = std::isfinite(up) ? std::fabs(up - ax) / nrm : kInf;
      rep.complementarity = std::max(rep.complementarity, y * nrm * std::min(slack, 1e300));
      if (!std::isfinite(up)) rep.dual_sign = std::max(rep.dual_sign, y * nrm);
    }
  };
  const Eigen::VectorXd aeq = qp.m_eq() > 0 ? Eigen::VectorXd(qp.A_eq * x) : Eigen::VectorXd();
  for (int i = 0; i < qp.m_eq(); ++i) {
    const double nrm = std::max(qp.A_eq.row(i).norm(), 1e-300);
    rep.primal = std::max(rep.primal, std::fabs(aeq[i] - qp.b_eq[i]) / nrm / (1.0 + std::fabs(qp.b_eq[i]) / nrm));
  }
  const Eigen::VectorXd ain = qp.m_in() > 0 ? Eigen::VectorXd(qp.A_in * x) : Eigen::VectorXd();
  for (int i = 0; i < qp.m_in(); ++i) side(ain[i], qp.lower[i], qp.upper[i], y_in[i], qp.A_in.row(i).norm());
  if (qp.has_bounds()) {
    for (int j = 0; j < qp.n(); ++j) side(x[j], qp.x_lower[j], qp.x_upper[j], y_bound[j], 1.0);
  }
  rep.complementarity /= scale;
  rep.dual_sign /= scale;
  return rep;
}

/// Objective value 1/2 x'Hx + g'x.
inline double Objective(const DenseQp& qp, const Eigen::VectorXd& x) { return 0.5 * x.dot(qp.H * x) + qp.g.dot(x); }

}  // namespace strider::wbc::test
