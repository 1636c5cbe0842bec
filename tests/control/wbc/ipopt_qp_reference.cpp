// SPDX-License-Identifier: MIT
// A small Ipopt TNLP for min 1/2 x'Hx + g'x over linear constraints; dense Jacobian, dense lower-triangle Hessian.
#include "tests/control/wbc/ipopt_qp_reference.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

namespace strider::wbc::test {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats |bound| >= 1e19 as infinite (nlp_lower/upper_bound_inf).
Number IpoptBound(double v) {
  if (v == kInf) return 2e19;
  if (v == -kInf) return -2e19;
  return v;
}

class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const DenseQp& qp, IpoptResult* out) : qp_(qp), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = qp_.n();
    m = qp_.m_eq() + qp_.m_in();
    nnz_jac_g = m * n;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = qp_.has_bounds() ? IpoptBound(qp_.x_lower[j]) : -2e19;
      x_u[j] = qp_.has_bounds() ? IpoptBound(qp_.x_upper[j]) : 2e19;
    }
    for (Index i = 0; i < qp_.m_eq(); ++i) g_l[i] = g_u[i] = qp_.b_eq[i];
    for (Index i = 0; i < qp_.m_in(); ++i) {
      g_l[qp_.m_eq() + i] = IpoptBound(qp_.lower[i]);
      g_u[qp_.m_eq() + i] = IpoptBound(qp_.upper[i]);
    }
    (void)m;
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index j = 0; j < n; ++j) x[j] = 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    f = Objective(qp_, xv);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = qp_.H * xv + qp_.g;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* gv) override {
    Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd> out(gv, m);
    if (qp_.m_eq() > 0) out.head(qp_.m_eq()) = qp_.A_eq * xv;
    if (qp_.m_in() > 0) out.tail(qp_.m_in()) = qp_.A_in * xv;
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* row, Index* col, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < m; ++i) {
      for (Index j = 0; j < n; ++j, ++k) {
        if (values == nullptr) {
          row[k] = i;
          col[k] = j;
        } else {
          values[k] = i < qp_.m_eq() ? qp_.A_eq(i, j) : qp_.A_in(i - qp_.m_eq(), j);
        }
      }
    }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* row,
              Index* col, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) {
        if (values == nullptr) {
          row[k] = i;
          col[k] = j;
        } else {
          values[k] = obj_factor * qp_.H(i, j);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_l, const Number* z_u, Index m,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_->x = Eigen::Map<const Eigen::VectorXd>(x, n);
    const Eigen::VectorXd lam = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    // Ipopt: grad f + J^T lambda - z_L + z_U = 0, the same convention as ours (y = lambda, y_bound = z_U - z_L).
    out_->y_eq = lam.head(qp_.m_eq());
    out_->y_in = lam.tail(qp_.m_in());
    if (qp_.has_bounds()) {
      out_->y_bound = Eigen::Map<const Eigen::VectorXd>(z_u, n) - Eigen::Map<const Eigen::VectorXd>(z_l, n);
    }
    out_->objective = obj;
  }

 private:
  const DenseQp& qp_;
  IpoptResult* out_;
};

}  // namespace

IpoptResult SolveWithIpopt(const DenseQp& qp, double tol) {
  IpoptResult result;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", tol);
  app->Options()->SetNumericValue("constr_viol_tol", tol);
  app->Options()->SetNumericValue("dual_inf_tol", tol);
  app->Options()->SetNumericValue("compl_inf_tol", tol);
  app->Options()->SetNumericValue("acceptable_tol", 100.0 * tol);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", 3000);
  // Fixed variables as equality constraints, so that Ipopt reports their bound multipliers too.
  app->Options()->SetStringValue("fixed_variable_treatment", "make_constraint");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  if (app->Initialize() != Ipopt::Solve_Succeeded) return result;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QpTnlp(qp, &result);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  result.status = static_cast<int>(st);
  result.solved = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  result.infeasible = st == Ipopt::Infeasible_Problem_Detected;
  if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  return result;
}

}  // namespace strider::wbc::test
