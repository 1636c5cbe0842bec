// SPDX-License-Identifier: MIT
// Definitions of the QpSolver template (qp_solver.hpp): included by qp_solver.cpp, which instantiates the whole-body
// controller's size, and by users that instantiate other sizes (the tests).
#pragma once

#include "control/wbc/qp_solver.hpp"

namespace strider::wbc {

template <int MaxVars, int MaxEq, int MaxIneq>
QpSolver<MaxVars, MaxEq, MaxIneq>::QpSolver(const QpSolverConfig& config) noexcept : config_(config) {
  J_.setZero(MaxVars, MaxVars);
  R_.setZero(MaxVars, MaxVars);
  x_.setZero(MaxVars);
  u_.setZero(MaxVars);
  d_.setZero(MaxVars);
  z_.setZero(MaxVars);
  r_.setZero(MaxVars);
  w_.setZero(MaxVars);
  nrm_.setZero(MaxVars);
  hv_.setZero(MaxVars);
  s_.setZero(qp_detail::StorageCap(MaxIneq));
}

namespace qp_detail {
// True when every entry is finite: x * 0 is 0 for finite x and NaN for +-inf and NaN; Eigen's vectorised sum keeps
// a NaN. (Eigen's allFinite() compares x - x elementwise, several times slower on these fixed-capacity types.)
template <class Derived>
bool AllFinite(const Eigen::DenseBase<Derived>& m) noexcept {
  return (m.derived().array() * 0.0).sum() == 0.0;
}
}  // namespace qp_detail

template <int MaxVars, int MaxEq, int MaxIneq>
Status QpSolver<MaxVars, MaxEq, MaxIneq>::Validate(const Problem& p, QpDetail* detail) const noexcept {
  const Index n = p.H.rows();
  const Index m_eq = p.A_eq.rows();
  const Index m_in = p.A_in.rows();
  const bool sizes_ok = n >= 1 && p.H.cols() == n && p.g.size() == n && (m_eq == 0 || p.A_eq.cols() == n) &&
                        p.b_eq.size() == m_eq && (m_in == 0 || p.A_in.cols() == n) && p.lower.size() == m_in &&
                        p.upper.size() == m_in && p.x_lower.size() == p.x_upper.size() &&
                        (p.x_lower.size() == 0 || p.x_lower.size() == n);
  if (!sizes_ok) {
    *detail = QpDetail::kBadSize;
    return Status::kInvalidInput;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  using qp_detail::AllFinite;
  if (!AllFinite(p.H) || !AllFinite(p.g) || !AllFinite(p.A_eq) || !AllFinite(p.b_eq) || !AllFinite(p.A_in)) {
    *detail = QpDetail::kNonFinite;
    return Status::kInvalidInput;
  }
  // Bounds: NaN is invalid, lower = +inf / upper = -inf can never hold, lower > upper is inverted.
  auto check_bounds = [detail](const auto& lo, const auto& up) noexcept {
    for (Index i = 0; i < lo.size(); ++i) {
      const double l = lo[i];
      const double u = up[i];
      if (std::isnan(l) || std::isnan(u) || l == kInf || u == -kInf) {
        *detail = QpDetail::kNonFinite;
        return false;
      }
      if (l > u) {
        *detail = QpDetail::kBoundsInverted;
        return false;
      }
    }
    return true;
  };
  if (!check_bounds(p.lower, p.upper) || !check_bounds(p.x_lower, p.x_upper)) return Status::kInvalidInput;
  const double max_abs = p.H.cwiseAbs().maxCoeff();
  double max_asym = 0.0;
  for (Index j = 1; j < n; ++j) {
    for (Index i = 0; i < j; ++i) max_asym = std::max(max_asym, std::fabs(p.H(i, j) - p.H(j, i)));
  }
  if (max_asym > config_.symmetry_tolerance * max_abs) {
    *detail = QpDetail::kNotSymmetric;
    return Status::kInvalidInput;
  }
  return Status::kOk;
}

// Cholesky H = U^T U (U = L^T upper triangular, column by column: U(0:j,0:j)^T u_j = h_j by contiguous dot
// products), then J = U^-1 = L^-T in place: Goldfarb-Idnani start with an empty working set, Q = I, J = L^-T (paper,
// Sec. 4). Eigen's blocked LLT and triangular solves were not faster at these sizes.
template <int MaxVars, int MaxEq, int MaxIneq>
bool QpSolver<MaxVars, MaxEq, MaxIneq>::FactorHessian(const Problem& p) noexcept {
  const Index n = n_;
  J_.resize(n, n);
  double max_diag = 0.0;
  for (Index j = 0; j < n; ++j) max_diag = std::max(max_diag, p.H(j, j));
  if (!(max_diag > 0.0)) return false;
  const double pivot_floor = config_.pd_tolerance * max_diag;
  for (Index j = 0; j < n; ++j) {
    double* uj = J_.col(j).data();
    for (Index i = 0; i < j; ++i) {
      uj[i] = (p.H(i, j) - J_.col(i).head(i).dot(J_.col(j).head(i))) / J_(i, i);
    }
    const double piv = p.H(j, j) - J_.col(j).head(j).squaredNorm();
    if (!(piv > pivot_floor)) return false;  // also rejects NaN
    uj[j] = std::sqrt(piv);
    for (Index i = j + 1; i < n; ++i) uj[i] = 0.0;
  }
  // In-place inverse of the upper triangular U (LAPACK dtrti2's column order): column j of U^-1 is
  // -U^-1(0:j,0:j) U(0:j,j) / U(j,j), an upper triangular matrix-vector product with the already inverted block,
  // done in place by column axpys in increasing k.
  for (Index j = 0; j < n; ++j) {
    double* xj = J_.col(j).data();
    xj[j] = 1.0 / xj[j];
    const double ajj = -xj[j];
    for (Index k = 0; k < j; ++k) {
      const double t = xj[k];
      if (t != 0.0) {
        J_.col(j).head(k) += t * J_.col(k).head(k);
        xj[k] = t * J_(k, k);
      }
    }
    for (Index i = 0; i < j; ++i) xj[i] *= ajj;
  }
  return true;
}

// Row norms (constraints are used normalised) and the non-zero pattern of sparse rows (at most n/4 non-zeros, e.g.
// friction faces and single-variable rows), which J^T a and the constraint scan then use instead of the full row.
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::Prepare(const Problem& p) noexcept {
  auto analyse = [this](const auto& row, std::size_t k) noexcept {
    const double nn = row.norm();
    inv_norm_[k] = nn > 0.0 ? 1.0 / nn : 0.0;
    int nnz = 0;
    for (Index j = 0; j < n_ && nnz <= kMaxSparse; ++j) {
      if (row[j] != 0.0) {
        if (nnz < kMaxSparse) sparse_index_[k][static_cast<std::size_t>(nnz)] = static_cast<std::uint16_t>(j);
        ++nnz;
      }
    }
    sparse_count_[k] = static_cast<std::int16_t>(4 * nnz <= n_ && nnz <= kMaxSparse ? nnz : -1);
  };
  for (Index i = 0; i < m_eq_; ++i) analyse(p.A_eq.row(i), static_cast<std::size_t>(i));
  num_sparse_rows_ = 0;
  for (Index i = 0; i < m_in_; ++i) {
    const std::size_t k = static_cast<std::size_t>(m_eq_ + i);
    analyse(p.A_in.row(i), k);
    num_sparse_rows_ += sparse_count_[k] >= 0 ? 1 : 0;
  }
  d_.setZero(n_);
  x_.setZero(n_);
  z_.setZero(n_);
  r_.setZero(n_);
  w_.setZero(n_);
  hv_.setZero(n_);
  nrm_.setZero(n_);
  const Index total = m_eq_ + m_in_ + (bounds_ ? n_ : 0);
  for (Index k = 0; k < total; ++k) state_[static_cast<std::size_t>(k)] = State::kInactive;
  q_ = 0;
  R_.resize(n_, n_);  // only the triangle of the working set is ever read, and it is written first
  u_.setZero(n_);
}

template <int MaxVars, int MaxEq, int MaxIneq>
bool QpSolver<MaxVars, MaxEq, MaxIneq>::IsEqualityType(int id, const Problem& p) const noexcept {
  const Index k = id;
  if (k < m_eq_) return true;
  if (k < m_eq_ + m_in_) return p.lower[k - m_eq_] == p.upper[k - m_eq_];
  return p.x_lower[k - m_eq_ - m_in_] == p.x_upper[k - m_eq_ - m_in_];
}

// Right-hand side b of the normalised constraint n^T x >= b (or = b), n = sign * a / |a|.
template <int MaxVars, int MaxEq, int MaxIneq>
double QpSolver<MaxVars, MaxEq, MaxIneq>::NormalisedRhs(int id, int sign, const Problem& p) const noexcept {
  const Index k = id;
  if (k < m_eq_) return p.b_eq[k] * inv_norm_[static_cast<std::size_t>(k)];
  if (k < m_eq_ + m_in_) {
    const Index i = k - m_eq_;
    const double inv = inv_norm_[static_cast<std::size_t>(k)];
    return sign > 0 ? p.lower[i] * inv : -p.upper[i] * inv;
  }
  const Index j = k - m_eq_ - m_in_;
  return sign > 0 ? p.x_lower[j] : -p.x_upper[j];
}

// n^T x - b for the normalised constraint: >= 0 when satisfied (inequality), = 0 for an equality.
template <int MaxVars, int MaxEq, int MaxIneq>
double QpSolver<MaxVars, MaxEq, MaxIneq>::NormalisedResidual(int id, int sign, const Problem& p,
                                                             const VarVector& x) const noexcept {
  const Index k = id;
  if (k < m_eq_) return (p.A_eq.row(k).dot(x.head(n_)) - p.b_eq[k]) * inv_norm_[static_cast<std::size_t>(k)];
  if (k < m_eq_ + m_in_) {
    const Index i = k - m_eq_;
    const double ax = p.A_in.row(i).dot(x.head(n_));
    const double inv = inv_norm_[static_cast<std::size_t>(k)];
    return sign > 0 ? (ax - p.lower[i]) * inv : (p.upper[i] - ax) * inv;
  }
  const Index j = k - m_eq_ - m_in_;
  return sign > 0 ? x[j] - p.x_lower[j] : p.x_upper[j] - x[j];
}

template <int MaxVars, int MaxEq, int MaxIneq>
double QpSolver<MaxVars, MaxEq, MaxIneq>::FeasTol(int id, int sign, const Problem& p) const noexcept {
  return config_.feasibility_tolerance * (1.0 + std::fabs(NormalisedRhs(id, sign, p)));
}

// d = J^T n for the normalised normal n of constraint (id, sign) (paper: d = J^T n+).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::ComputeD(int id, int sign, const Problem& p) noexcept {
  const Index n = n_;
  const Index k = id;
  if (k >= m_eq_ + m_in_) {
    const Index j = k - m_eq_ - m_in_;
    d_.resize(n);
    const double sg = static_cast<double>(sign);
    for (Index c = 0; c < n; ++c) d_[c] = sg * J_(j, c);
    return;
  }
  const std::size_t ks = static_cast<std::size_t>(k);
  const double scale = static_cast<double>(sign) * inv_norm_[ks];
  const double* a = k < m_eq_ ? p.A_eq.row(k).data() : p.A_in.row(k - m_eq_).data();  // rows are contiguous
  const int nnz = sparse_count_[ks];
  if (nnz >= 0) {
    // Sparse row: d = sum_j n_j J(j, :)^T over its non-zeros.
    d_.setZero(n);
    for (int t = 0; t < nnz; ++t) {
      const Index j = sparse_index_[ks][static_cast<std::size_t>(t)];
      d_.head(n) += (scale * a[j]) * J_.row(j).transpose();
    }
  } else {
    nrm_.noalias() = scale * Eigen::Map<const Eigen::VectorXd>(a, n);
    d_.noalias() = J_.transpose() * nrm_;
  }
}

// The new constraint is (numerically) a combination of the working set when the part of d outside the working set's
// span, |d2|, is tiny relative to |d| = |L^-1 n| (paper: z = J2 d2 = 0).
template <int MaxVars, int MaxEq, int MaxIneq>
bool QpSolver<MaxVars, MaxEq, MaxIneq>::IsDependent() const noexcept {
  const double d2 = d_.tail(n_ - q_).squaredNorm();
  const double dd = d_.squaredNorm();
  const double tol = config_.dependence_tolerance;
  return !(d2 > tol * tol * dd) || dd == 0.0;
}

// Columns (a, b) of J <- (c * J_a + s * J_b, -s * J_a + c * J_b): J <- J G^T for the Givens rotation G that acted on
// the rows (a, b) of Q^T.
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::RotateColumns(Index a, Index b, double c, double s) noexcept {
  double* ja = J_.col(a).data();
  double* jb = J_.col(b).data();
  const Index n = n_;
  for (Index i = 0; i < n; ++i) {
    const double xa = ja[i];
    const double xb = jb[i];
    ja[i] = c * xa + s * xb;
    jb[i] = c * xb - s * xa;
  }
}

// Adds the constraint whose d = J^T n is in d_: an orthogonal transformation of J2 maps d2 = d(q..n-1) onto
// alpha e_1, then R gains the column (d1, alpha) (paper, Sec. 4, "adding a constraint"). The paper's sequence of
// Givens rotations and the single Householder reflection P = I - beta v v^T used here give the same span; the
// reflection costs 4 n (n - q) flops (two matrix-vector passes over J2) instead of 6 n (n - q).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::AddToWorkingSet(int id, int sign) noexcept {
  const Index q = q_;
  const Index m = n_ - q;
  if (m > 1) {
    const double sigma = d_.segment(q, m).norm();
    const double dq = d_[q];
    const double alpha = dq >= 0.0 ? -sigma : sigma;  // v_0 = dq - alpha has no cancellation
    hv_.head(m) = d_.segment(q, m);
    hv_[0] = dq - alpha;
    const double beta = 1.0 / (sigma * (sigma + std::fabs(dq)));  // 2 / v^T v
    // J2 <- J2 P: w = J2 v, then J2 -= beta w v^T.
    w_.head(n_).noalias() = J_.middleCols(q, m) * hv_.head(m);
    for (Index k = 0; k < m; ++k) {
      const double vk = hv_[k];
      if (vk != 0.0) J_.col(q + k).head(n_) -= (beta * vk) * w_.head(n_);
    }
    d_[q] = alpha;
    d_.segment(q + 1, m - 1).setZero();
  }
  for (Index i = 0; i <= q; ++i) R_(i, q) = d_[i];
  active_id_[static_cast<std::size_t>(q)] = id;
  active_sign_[static_cast<std::size_t>(q)] = static_cast<std::int8_t>(sign);
  q_ = q + 1;
}

// Removes working-set entry k: R loses column k and becomes upper Hessenberg from column k on; Givens rotations on
// rows (i, i+1) restore the triangle and act on the columns (i, i+1) of J (paper, Sec. 4, "dropping a constraint")
// and on d = J^T n+.
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::DropFromWorkingSet(Index k) noexcept {
  const Index q = q_;
  for (Index c = k; c + 1 < q; ++c) {
    for (Index i = 0; i <= c + 1; ++i) R_(i, c) = R_(i, c + 1);
    active_id_[static_cast<std::size_t>(c)] = active_id_[static_cast<std::size_t>(c + 1)];
    active_sign_[static_cast<std::size_t>(c)] = active_sign_[static_cast<std::size_t>(c + 1)];
    u_[c] = u_[c + 1];
  }
  for (Index i = 0; i < q; ++i) R_(i, q - 1) = 0.0;
  for (Index c = k; c + 1 < q; ++c) {
    const double b = R_(c + 1, c);
    if (b == 0.0) continue;
    const double a = R_(c, c);
    const double h = std::sqrt(a * a + b * b);
    const double cs = a / h;
    const double sn = b / h;
    R_(c, c) = h;
    R_(c + 1, c) = 0.0;
    for (Index cc = c + 1; cc + 1 < q; ++cc) {
      const double xa = R_(c, cc);
      const double xb = R_(c + 1, cc);
      R_(c, cc) = cs * xa + sn * xb;
      R_(c + 1, cc) = cs * xb - sn * xa;
    }
    RotateColumns(c, c + 1, cs, sn);
    // Keep d = J^T n+ of the constraint being added current (paper step 2 after a drop reuses it).
    const double da = d_[c];
    const double db = d_[c + 1];
    d_[c] = cs * da + sn * db;
    d_[c + 1] = cs * db - sn * da;
  }
  u_[q - 1] = 0.0;
  q_ = q - 1;
}

// v(0:q) <- R^-1 v(0:q) (back substitution, column oriented).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::SolveR(Index q, VarVector* v) const noexcept {
  for (Index k = q - 1; k >= 0; --k) {
    const double vk = (*v)[k] / R_(k, k);
    (*v)[k] = vk;
    const double* rk = R_.col(k).data();
    for (Index i = 0; i < k; ++i) (*v)[i] -= vk * rk[i];
  }
}

// v(0:q) <- R^-T v(0:q) (forward substitution with contiguous dot products).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::SolveRTransposed(Index q, VarVector* v) const noexcept {
  for (Index k = 0; k < q; ++k) {
    const double* rk = R_.col(k).data();
    double acc = (*v)[k];
    for (Index i = 0; i < k; ++i) acc -= rk[i] * (*v)[i];
    (*v)[k] = acc / R_(k, k);
  }
}

// Multipliers of the working set at its equality-constrained minimiser: with N = L Q1 R and J1 = L^-T Q1,
// H x + g = N u gives u = R^-1 (R^-T b_A + J1^T g).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::ComputeUFromFactorisation(const Problem& p) noexcept {
  const Index q = q_;
  r_.resize(n_);
  for (Index k = 0; k < q; ++k) {
    r_[k] = NormalisedRhs(active_id_[static_cast<std::size_t>(k)], active_sign_[static_cast<std::size_t>(k)], p);
  }
  SolveRTransposed(q, &r_);
  for (Index k = 0; k < q; ++k) r_[k] += J_.col(k).dot(p.g);
  SolveR(q, &r_);
  for (Index k = 0; k < q; ++k) u_[k] = r_[k];
}

// Minimiser of the QP restricted to the working set (as equalities): x = J1 R^-T b_A - J2 J2^T g.
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::ComputeXFromFactorisation(const Problem& p) noexcept {
  const Index n = n_;
  const Index q = q_;
  w_.resize(n);
  for (Index k = 0; k < q; ++k) {
    w_[k] = NormalisedRhs(active_id_[static_cast<std::size_t>(k)], active_sign_[static_cast<std::size_t>(k)], p);
  }
  SolveRTransposed(q, &w_);
  for (Index k = q; k < n; ++k) w_[k] = -J_.col(k).dot(p.g);
  x_.noalias() = J_ * w_.head(n);
}

// Goldfarb-Idnani step 1: the most violated constraint not in the working set, measured as a distance (normalised
// residual). Equality-type constraints are never candidates (they were all added first), nor is the other side of
// a row whose one side is active (its residual is upper - lower > 0).
template <int MaxVars, int MaxEq, int MaxIneq>
bool QpSolver<MaxVars, MaxEq, MaxIneq>::FindMostViolated(const Problem& p, int* id, int* sign) noexcept {
  double worst = 0.0;
  int best_id = -1;
  int best_sign = 0;
  const double ftol = config_.feasibility_tolerance;
  if (m_in_ > 0) {
    if (4 * num_sparse_rows_ < m_in_) {  // mostly dense: one matrix-vector product is faster
      s_.noalias() = p.A_in * x_.head(n_);
    } else {
      s_.resize(m_in_);
      for (Index i = 0; i < m_in_; ++i) {
        const std::size_t k = static_cast<std::size_t>(m_eq_ + i);
        const int nnz = sparse_count_[k];
        if (nnz < 0) {
          s_[i] = p.A_in.row(i).dot(x_.head(n_));
        } else {
          double acc = 0.0;
          for (int t = 0; t < nnz; ++t) {
            const Index j = sparse_index_[k][static_cast<std::size_t>(t)];
            acc += p.A_in(i, j) * x_[j];
          }
          s_[i] = acc;
        }
      }
    }
    for (Index i = 0; i < m_in_; ++i) {
      const std::size_t k = static_cast<std::size_t>(m_eq_ + i);
      if (state_[k] != State::kInactive) continue;
      const double l = p.lower[i];
      const double u = p.upper[i];
      if (l == u) continue;
      const double inv = inv_norm_[k];
      if (inv == 0.0) continue;             // zero row: checked once in Solve()
      const double lo = (s_[i] - l) * inv;  // -inf bounds give +inf: never violated
      if (lo < -ftol * (1.0 + std::fabs(l) * inv) && -lo > worst) {
        worst = -lo;
        best_id = static_cast<int>(k);
        best_sign = 1;
      }
      const double up = (u - s_[i]) * inv;
      if (up < -ftol * (1.0 + std::fabs(u) * inv) && -up > worst) {
        worst = -up;
        best_id = static_cast<int>(k);
        best_sign = -1;
      }
    }
  }
  if (bounds_) {
    for (Index j = 0; j < n_; ++j) {
      const std::size_t k = static_cast<std::size_t>(m_eq_ + m_in_ + j);
      if (state_[k] != State::kInactive) continue;
      const double l = p.x_lower[j];
      const double u = p.x_upper[j];
      if (l == u) continue;
      const double lo = x_[j] - l;
      if (lo < -ftol * (1.0 + std::fabs(l)) && -lo > worst) {
        worst = -lo;
        best_id = static_cast<int>(k);
        best_sign = 1;
      }
      const double up = u - x_[j];
      if (up < -ftol * (1.0 + std::fabs(u)) && -up > worst) {
        worst = -up;
        best_id = static_cast<int>(k);
        best_sign = -1;
      }
    }
  }
  *id = best_id;
  *sign = best_sign;
  return best_id >= 0;
}

// Equality phase / warm start: adds (id, sign) to the factorisation without a step, unless it is linearly dependent
// on the working set (then an equality is marked redundant; its consistency is checked once x is known).
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::TryAddInitial(int id, int sign, const Problem& p) noexcept {
  const std::size_t k = static_cast<std::size_t>(id);
  const bool equality = IsEqualityType(id, p);
  if (q_ >= n_) {
    if (equality) state_[k] = State::kRedundant;
    return;
  }
  ComputeD(id, sign, p);
  if (IsDependent()) {
    if (equality) state_[k] = State::kRedundant;
    return;
  }
  AddToWorkingSet(id, sign);
  state_[k] = equality ? State::kEquality : (sign > 0 ? State::kLower : State::kUpper);
}

template <int MaxVars, int MaxEq, int MaxIneq>
Status QpSolver<MaxVars, MaxEq, MaxIneq>::Solve(const Problem& p, Solution* out) noexcept {
  out->iterations = 0;
  out->warm_started = false;
  out->max_violation = 0.0;
  out->detail = QpDetail::kNone;
  QpDetail detail = QpDetail::kNone;
  const Status valid = Validate(p, &detail);
  if (valid != Status::kOk) {
    out->detail = detail;
    return valid;
  }
  n_ = p.H.rows();
  m_eq_ = p.A_eq.rows();
  m_in_ = p.A_in.rows();
  bounds_ = p.has_bounds();
  if (!FactorHessian(p)) {
    out->detail = QpDetail::kNotPositiveDefinite;
    return Status::kInvalidInput;
  }
  Prepare(p);

  // Equality phase: every equality-type constraint enters the working set first and never leaves it; their
  // multipliers are free. The paper adds them with full steps; adding them to the factorisation and then computing
  // x and u directly from it is the same S-pair in closed form.
  for (Index i = 0; i < m_eq_; ++i) TryAddInitial(static_cast<int>(i), 1, p);
  for (Index i = 0; i < m_in_; ++i) {
    if (p.lower[i] == p.upper[i]) TryAddInitial(static_cast<int>(m_eq_ + i), 1, p);
  }
  if (bounds_) {
    for (Index j = 0; j < n_; ++j) {
      if (p.x_lower[j] == p.x_upper[j]) TryAddInitial(static_cast<int>(m_eq_ + m_in_ + j), 1, p);
    }
  }
  const Index q_equalities = q_;

  // Warm start: the previous working set's inequalities enter as if they were equalities; then constraints with
  // negative multipliers leave (most negative first) until the pair (x, working set) is dual feasible, which is all
  // the dual method needs to continue from step 1.
  const bool warm = config_.warm_start && warm_valid_ && warm_n_ == n_ && warm_m_eq_ == m_eq_ && warm_m_in_ == m_in_ &&
                    warm_bounds_ == bounds_;
  if (warm) {
    out->warm_started = true;
    for (int w = 0; w < warm_q_; ++w) {
      const int id = warm_id_[static_cast<std::size_t>(w)];
      const int sign = warm_sign_[static_cast<std::size_t>(w)];
      if (IsEqualityType(id, p) || state_[static_cast<std::size_t>(id)] != State::kInactive) continue;
      if (id < m_eq_ + m_in_ && inv_norm_[static_cast<std::size_t>(id)] == 0.0) continue;
      if (!std::isfinite(NormalisedRhs(id, sign, p))) continue;  // that side is now unbounded
      TryAddInitial(id, sign, p);
    }
    for (;;) {
      ComputeUFromFactorisation(p);
      Index worst = -1;
      double most_negative = 0.0;
      for (Index k = q_equalities; k < q_; ++k) {
        if (u_[k] < most_negative) {
          most_negative = u_[k];
          worst = k;
        }
      }
      if (worst < 0) break;
      state_[static_cast<std::size_t>(active_id_[static_cast<std::size_t>(worst)])] = State::kInactive;
      DropFromWorkingSet(worst);
    }
  } else {
    ComputeUFromFactorisation(p);
  }
  ComputeXFromFactorisation(p);

  // Redundant equalities must agree with the ones they depend on; zero rows must hold at any x.
  for (Index k = 0; k < m_eq_ + m_in_ + (bounds_ ? n_ : 0); ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    if (state_[ks] != State::kRedundant) continue;
    const int id = static_cast<int>(k);
    double res;
    double tol;
    if (k < m_eq_ + m_in_ && inv_norm_[ks] == 0.0) {
      res = k < m_eq_ ? p.b_eq[k] : p.lower[k - m_eq_];
      tol = config_.feasibility_tolerance;
    } else {
      res = NormalisedResidual(id, 1, p, x_);
      tol = FeasTol(id, 1, p);
    }
    if (!(std::fabs(res) <= tol)) return Finish(p, out, Status::kInfeasible, QpDetail::kInconsistentEqualities, 0);
  }
  for (Index i = 0; i < m_in_; ++i) {
    if (inv_norm_[static_cast<std::size_t>(m_eq_ + i)] == 0.0 && (p.lower[i] > 0.0 || p.upper[i] < 0.0)) {
      return Finish(p, out, Status::kInfeasible, QpDetail::kInfeasibleConstraints, 0);
    }
  }

  // Main loop of the dual method (paper, Sec. 3, steps 1-2).
  int iterations = 0;
  bool refined = false;
  const double inf = std::numeric_limits<double>::infinity();
  for (;;) {
    int pid = -1;
    int psign = 0;
    if (!FindMostViolated(p, &pid, &psign)) {
      if (refined) break;
      // Optimal up to rounding: recompute x and u for the final working set in closed form (removes the drift of
      // the incremental updates) and check once more.
      ComputeUFromFactorisation(p);
      ComputeXFromFactorisation(p);
      refined = true;
      continue;
    }
    refined = false;
    double u_plus = 0.0;      // multiplier of the constraint being added (u+_{q+1} in the paper)
    ComputeD(pid, psign, p);  // kept current through drops by DropFromWorkingSet
    for (;;) {
      if (iterations >= config_.max_iterations) {
        KeepWorkingSetForWarmStart(q_equalities);
        return Finish(p, out, Status::kIterationLimit, QpDetail::kIterationLimit, iterations);
      }
      // Step 2(a): primal direction z = J2 d2, negative dual direction r = R^-1 d1.
      const Index q = q_;
      const bool dependent = q >= n_ || IsDependent();
      double d2_sq = 0.0;
      if (!dependent) {
        d2_sq = d_.segment(q, n_ - q).squaredNorm();
        z_.head(n_).noalias() = J_.middleCols(q, n_ - q) * d_.segment(q, n_ - q);
      }
      r_.resize(n_);
      r_.head(q) = d_.head(q);
      SolveR(q, &r_);
      // Step 2(b): partial step t1 (largest dual step keeping the working set's inequality multipliers >= 0) and
      // full step t2 (makes the new constraint active).
      double r_max = 0.0;
      for (Index k = q_equalities; k < q; ++k) r_max = std::max(r_max, std::fabs(r_[k]));
      const double r_tol = 1e-12 * std::max(1.0, r_max);
      double t1 = inf;
      Index drop = -1;
      for (Index k = q_equalities; k < q; ++k) {
        if (r_[k] > r_tol) {
          const double ratio = std::max(u_[k], 0.0) / r_[k];
          if (ratio < t1) {
            t1 = ratio;
            drop = k;
          }
        }
      }
      const double s_p = NormalisedResidual(pid, psign, p, x_);
      const double t2 = dependent ? inf : -s_p / d2_sq;
      // Step 2(c).
      if (t1 == inf && t2 == inf) {
        return Finish(p, out, Status::kInfeasible, QpDetail::kInfeasibleConstraints, iterations);
      }
      ++iterations;
      if (t2 == inf) {  // dual step only: the new normal is a combination of the working set
        for (Index k = 0; k < q; ++k) u_[k] -= t1 * r_[k];
        u_plus += t1;
        state_[static_cast<std::size_t>(active_id_[static_cast<std::size_t>(drop)])] = State::kInactive;
        DropFromWorkingSet(drop);
        continue;
      }
      const double t = std::fmin(t1, t2);
      x_.head(n_) += t * z_.head(n_);
      for (Index k = 0; k < q; ++k) u_[k] -= t * r_[k];
      u_plus += t;
      if (!std::isfinite(x_[0]) || !std::isfinite(u_plus)) {
        return Finish(p, out, Status::kSolverFailure, QpDetail::kNumerical, iterations);
      }
      if (t2 <= t1) {  // full step: the constraint joins the working set
        AddToWorkingSet(pid, psign);
        u_[q] = u_plus;
        state_[static_cast<std::size_t>(pid)] = psign > 0 ? State::kLower : State::kUpper;
        break;
      }
      // partial step: the blocking constraint leaves, then the same constraint is tried again
      u_[drop] = 0.0;
      state_[static_cast<std::size_t>(active_id_[static_cast<std::size_t>(drop)])] = State::kInactive;
      DropFromWorkingSet(drop);
    }
  }
  if (!x_.head(n_).allFinite() || !u_.head(q_).allFinite()) {
    return Finish(p, out, Status::kSolverFailure, QpDetail::kNumerical, iterations);
  }
  KeepWorkingSetForWarmStart(q_equalities);
  return Finish(p, out, Status::kOk, QpDetail::kNone, iterations);
}

// Keeps the working set's inequalities (entries q_equalities..q-1) for the next warm start.
template <int MaxVars, int MaxEq, int MaxIneq>
void QpSolver<MaxVars, MaxEq, MaxIneq>::KeepWorkingSetForWarmStart(Index q_equalities) noexcept {
  warm_valid_ = true;
  warm_n_ = n_;
  warm_m_eq_ = m_eq_;
  warm_m_in_ = m_in_;
  warm_bounds_ = bounds_;
  warm_q_ = 0;
  for (Index k = q_equalities; k < q_; ++k) {
    warm_id_[static_cast<std::size_t>(warm_q_)] = active_id_[static_cast<std::size_t>(k)];
    warm_sign_[static_cast<std::size_t>(warm_q_)] = active_sign_[static_cast<std::size_t>(k)];
    ++warm_q_;
  }
}

// The largest normalised violation of x_ over every constraint (equalities as |residual|, both sides of every row
// and bound); 0 when x_ is feasible. Rows that are zero count through their bounds (0 must lie in [lower, upper]).
template <int MaxVars, int MaxEq, int MaxIneq>
double QpSolver<MaxVars, MaxEq, MaxIneq>::MaxViolation(const Problem& p) const noexcept {
  if (!x_.head(n_).allFinite()) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (Index i = 0; i < m_eq_; ++i) {
    const double inv = inv_norm_[static_cast<std::size_t>(i)];
    const double r = p.A_eq.row(i).dot(x_.head(n_)) - p.b_eq[i];
    worst = std::max(worst, std::fabs(inv > 0.0 ? r * inv : r));
  }
  for (Index i = 0; i < m_in_; ++i) {
    const double inv = inv_norm_[static_cast<std::size_t>(m_eq_ + i)];
    const double ax = p.A_in.row(i).dot(x_.head(n_));
    const double scale = inv > 0.0 ? inv : 1.0;
    if (ax < p.lower[i]) worst = std::max(worst, (p.lower[i] - ax) * scale);
    if (ax > p.upper[i]) worst = std::max(worst, (ax - p.upper[i]) * scale);
  }
  if (bounds_) {
    for (Index j = 0; j < n_; ++j) {
      if (x_[j] < p.x_lower[j]) worst = std::max(worst, p.x_lower[j] - x_[j]);
      if (x_[j] > p.x_upper[j]) worst = std::max(worst, x_[j] - p.x_upper[j]);
    }
  }
  return worst;
}

// Copies the iterate, converts the working-set multipliers back to the caller's constraints and sign convention
// (y = -sign * u / |a|), and fills the working-set roles.
template <int MaxVars, int MaxEq, int MaxIneq>
Status QpSolver<MaxVars, MaxEq, MaxIneq>::Finish(const Problem& p, Solution* out, Status status, QpDetail detail,
                                                 int iterations) noexcept {
  const Index n = n_;
  out->x = x_.head(n);
  out->y_eq.setZero(m_eq_);
  out->y_in.setZero(m_in_);
  out->y_bound.setZero(bounds_ ? n : 0);
  for (Index i = 0; i < m_eq_; ++i) {
    const State st = state_[static_cast<std::size_t>(i)];
    out->active_eq[static_cast<std::size_t>(i)] = st == State::kRedundant ? QpActive::kRedundant : QpActive::kEquality;
  }
  for (Index i = 0; i < m_in_; ++i)
    out->active_in[static_cast<std::size_t>(i)] = state_[static_cast<std::size_t>(m_eq_ + i)];
  if (bounds_) {
    for (Index j = 0; j < n; ++j) {
      out->active_bound[static_cast<std::size_t>(j)] = state_[static_cast<std::size_t>(m_eq_ + m_in_ + j)];
    }
  }
  for (Index k = 0; k < q_; ++k) {
    const Index id = active_id_[static_cast<std::size_t>(k)];
    const double sg = static_cast<double>(active_sign_[static_cast<std::size_t>(k)]);
    if (id < m_eq_) {
      out->y_eq[id] = -sg * u_[k] * inv_norm_[static_cast<std::size_t>(id)];
    } else if (id < m_eq_ + m_in_) {
      out->y_in[id - m_eq_] = -sg * u_[k] * inv_norm_[static_cast<std::size_t>(id)];
    } else {
      out->y_bound[id - m_eq_ - m_in_] = -sg * u_[k];
    }
  }
  w_.noalias() = p.H * x_.head(n);
  out->objective = 0.5 * x_.head(n).dot(w_.head(n)) + p.g.dot(x_.head(n));
  out->num_active = static_cast<int>(q_);
  out->iterations = iterations;
  out->max_violation = status == Status::kIterationLimit ? MaxViolation(p) : 0.0;
  out->detail = detail;
  return status;
}

}  // namespace strider::wbc
