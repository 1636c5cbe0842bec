// SPDX-License-Identifier: MIT
// Fixed-capacity, allocation-free dense convex QP solver for the whole-body controller: the dual active-set method
// of Goldfarb & Idnani (1983), with the J = L^-T Q / R factorisation updated by Householder (add) and Givens (drop).
// The definitions are in qp_solver_impl.hpp: qp_solver.cpp instantiates the WBC's size, and a user of another size
// includes qp_solver_impl.hpp and instantiates it.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "control/core/status.hpp"

namespace strider::wbc {

using core::Status;

/// Role of one constraint in the solver's final working set.
enum class QpActive : std::uint8_t {
  kInactive = 0,   ///< not in the working set; its multiplier is 0
  kLower = 1,      ///< lower bound active: a^T x = lower
  kUpper = 2,      ///< upper bound active: a^T x = upper
  kEquality = 3,   ///< an equality (row of A_eq, or lower == upper) in the working set
  kRedundant = 4,  ///< an equality linearly dependent on earlier ones and consistent with them; multiplier 0
};

/// Why Solve() returned what it returned (finer than Status, for logs and tests).
enum class QpDetail : std::uint8_t {
  kNone = 0,
  kBadSize,                 ///< a size exceeds the capacity or the sizes are inconsistent     (kInvalidInput)
  kNonFinite,               ///< NaN/Inf in H, g, A, b; NaN bound; lower = +inf or upper = -inf (kInvalidInput)
  kBoundsInverted,          ///< lower > upper for a row or a variable                         (kInvalidInput)
  kNotSymmetric,            ///< H differs from H^T by more than the symmetry tolerance         (kInvalidInput)
  kNotPositiveDefinite,     ///< a Cholesky pivot of H is below the positive-definiteness floor (kInvalidInput)
  kInconsistentEqualities,  ///< the equalities (incl. lower == upper rows) contradict each other (kInfeasible)
  kInfeasibleConstraints,   ///< no point satisfies the inequalities together with the equalities (kInfeasible)
  kNumerical,               ///< a non-finite value appeared during the iterations             (kSolverFailure)
  kIterationLimit,          ///< max_iterations active-set changes were made                   (kIterationLimit)
};

/// Solver settings. Tolerances act on row-normalised constraints (a / |a|, b / |a|), so they are distances in x.
struct QpSolverConfig {
  /// Cap on active-set changes (adds + drops) per Solve after the equality phase: bounds the solve time. Each
  /// change costs O(n^2) flops; the equality phase and the warm-start factorisation (at most n factor updates) come
  /// on top, so the solve's work is bounded by (fixed part) + max_iterations x (one change), whatever the data.
  int max_iterations = 500;
  /// A constraint is violated when its normalised residual is below -tol * (1 + |b| / |a|).
  double feasibility_tolerance = 1e-9;
  /// A constraint is linearly dependent on the working set when the sine of its angle to the working set's span
  /// (in the metric of H) is below this.
  double dependence_tolerance = 1e-10;
  /// H is rejected as not positive definite when a squared Cholesky pivot is <= tol * max_i H_ii.
  double pd_tolerance = 1e-13;
  /// H is rejected as not symmetric when |H_ij - H_ji| > tol * max |H_ij|.
  double symmetry_tolerance = 1e-10;
  /// Start from the previous Solve's working set when (n, m_eq, m_in, bounds) are unchanged. The working set of a
  /// solve stopped at max_iterations is kept as well (it is linearly independent and is trimmed to dual feasibility
  /// like any other), so that a sequence of capped solves of slowly changing problems continues where the last one
  /// stopped instead of starting over.
  bool warm_start = false;
};

namespace qp_detail {
// Storage capacity of a buffer that may hold 0 rows: Eigen's zero-capacity types trip its debug assertions, so a
// capacity of 0 is stored as 1 (the runtime size is still checked against the template capacity).
constexpr int StorageCap(int capacity) { return capacity > 0 ? capacity : 1; }
// Row-major storage for constraint matrices (rows are what the solver reads); Eigen needs column-major when the
// matrix can only have one column.
template <int MaxRows, int MaxCols>
using RowsMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                 (MaxCols == 1 ? Eigen::ColMajor : Eigen::RowMajor), StorageCap(MaxRows), MaxCols>;
template <int MaxRows>
using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, StorageCap(MaxRows), 1>;
template <int MaxN>
using SquareMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxN, MaxN>;
}  // namespace qp_detail

/// The problem
///   minimise 1/2 x^T H x + g^T x  subject to  A_eq x = b_eq,  lower <= A_in x <= upper,  x_lower <= x <= x_upper.
/// The caller fills it in place (it holds the matrices; Solve() reads them by reference). Bounds may be +-inf and
/// lower == upper is allowed (treated as an equality). Variable bounds are optional: leave x_lower and x_upper empty
/// (size 0) for none. All storage is fixed-capacity: resizing within the capacities never allocates.
template <int MaxVars, int MaxEq, int MaxIneq>
struct QpProblem {
  static_assert(MaxVars >= 1 && MaxEq >= 0 && MaxIneq >= 0, "capacities must be non-negative (MaxVars >= 1)");
  using HessianMatrix = qp_detail::SquareMatrix<MaxVars>;
  using VarVector = qp_detail::Vector<MaxVars>;
  using EqMatrix = qp_detail::RowsMatrix<MaxEq, MaxVars>;
  using EqVector = qp_detail::Vector<MaxEq>;
  using IneqMatrix = qp_detail::RowsMatrix<MaxIneq, MaxVars>;
  using IneqVector = qp_detail::Vector<MaxIneq>;

  HessianMatrix H;    ///< (n x n) symmetric positive definite; both triangles must be filled
  VarVector g;        ///< (n)
  EqMatrix A_eq;      ///< (m_eq x n)
  EqVector b_eq;      ///< (m_eq)
  IneqMatrix A_in;    ///< (m_in x n)
  IneqVector lower;   ///< (m_in), may be -inf (not NaN, not +inf)
  IneqVector upper;   ///< (m_in), may be +inf (not NaN, not -inf); lower <= upper
  VarVector x_lower;  ///< (n) or empty for no variable bounds; may be -inf
  VarVector x_upper;  ///< (n) or empty for no variable bounds; may be +inf

  /// Sizes every member and resets it: H, g, A, b to zero, row bounds to (-inf, +inf), variable bounds to
  /// (-inf, +inf) when `with_bounds` (else empty). Returns kCapacityExceeded (nothing changed) when a size is out of
  /// [0, capacity] or n < 1. @rt safe
  Status Resize(int n, int m_eq, int m_in, bool with_bounds = false) noexcept {
    if (n < 1 || n > MaxVars || m_eq < 0 || m_eq > MaxEq || m_in < 0 || m_in > MaxIneq) {
      return Status::kCapacityExceeded;
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    H.setZero(n, n);
    g.setZero(n);
    A_eq.setZero(m_eq, n);
    b_eq.setZero(m_eq);
    A_in.setZero(m_in, n);
    lower.setConstant(m_in, -kInf);
    upper.setConstant(m_in, kInf);
    x_lower.setConstant(with_bounds ? n : 0, -kInf);
    x_upper.setConstant(with_bounds ? n : 0, kInf);
    return Status::kOk;
  }
  int num_vars() const noexcept { return static_cast<int>(H.rows()); }
  int num_eq() const noexcept { return static_cast<int>(A_eq.rows()); }
  int num_ineq() const noexcept { return static_cast<int>(A_in.rows()); }
  bool has_bounds() const noexcept { return x_lower.size() != 0; }
};

/// Result of a Solve(). Multipliers follow one sign convention for every constraint kind:
///   H x + g + A_eq^T y_eq + A_in^T y_in + y_bound = 0,
/// with y_in_i <= 0 when the lower bound of row i is active, >= 0 when the upper is, 0 when inactive.
template <int MaxVars, int MaxEq, int MaxIneq>
struct QpSolution {
  qp_detail::Vector<MaxVars> x;               ///< (n) the minimiser (kOk); the last iterate otherwise
  qp_detail::Vector<MaxEq> y_eq;              ///< (m_eq) multipliers of A_eq x = b_eq
  qp_detail::Vector<MaxIneq> y_in;            ///< (m_in) multipliers of the rows of A_in
  qp_detail::Vector<MaxVars> y_bound;         ///< (n, or 0 without variable bounds) multipliers of the variable bounds
  std::array<QpActive, MaxEq> active_eq{};    ///< [m_eq] kEquality or kRedundant
  std::array<QpActive, MaxIneq> active_in{};  ///< [m_in] working-set role of each row of A_in
  std::array<QpActive, MaxVars> active_bound{};  ///< [n] working-set role of each variable bound
  int num_active = 0;                            ///< constraints in the final working set (equalities included), <= n
  int iterations = 0;                            ///< active-set changes (adds + drops) after the equality phase
  double objective = 0.0;                        ///< 1/2 x^T H x + g^T x at x
  bool warm_started = false;                     ///< the previous working set was used
  /// kIterationLimit only (0 otherwise): the largest violation of x over all constraints, in the solver's
  /// normalised units (distance in x: (lower - a^T x) / |a|, |a_eq^T x - b_eq| / |a_eq|, x_lower - x_j, ...), for
  /// the caller's check of the capped iterate. A kOk solution is feasible to feasibility_tolerance.
  double max_violation = 0.0;
  QpDetail detail = QpDetail::kNone;
};

/// Dense strictly convex QP solver, the dual active-set method of
///   D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly convex quadratic programs",
///   Mathematical Programming 27 (1983) 1-33.
/// Capacities are compile-time, sizes are runtime (n <= MaxVars, m_eq <= MaxEq, m_in <= MaxIneq). Construction
/// sizes every buffer; Solve() never allocates, and its time is bounded by config().max_iterations. An object is
/// large (about 2 * MaxVars^2 doubles): create it at init, not on the RT stack.
///
/// Method: H = L L^T once per Solve; the dual iterates keep J = L^-T Q and R with L^-1 N = Q [R; 0] for the
/// working-set normals N (all constraints row-normalised). Equalities enter first and never leave; a constraint
/// whose normal is (numerically) in the span of the working set is never added, so duplicated rows, redundant
/// equalities and degenerate vertices keep R well conditioned. With config().warm_start, the previous working set
/// is factorised directly and trimmed to dual feasibility before the first step: for a WBC that changes little from
/// tick to tick this replaces most of the iterations (and their constraint scans) by one pass of factor updates.
template <int MaxVars, int MaxEq, int MaxIneq>
class QpSolver {
 public:
  using Problem = QpProblem<MaxVars, MaxEq, MaxIneq>;
  using Solution = QpSolution<MaxVars, MaxEq, MaxIneq>;

  /// @rt init-only
  explicit QpSolver(const QpSolverConfig& config = QpSolverConfig{}) noexcept;

  /// Solves `problem`. Returns
  ///  - kOk: `solution` holds the minimiser, multipliers, working set, iterations and objective;
  ///  - kInfeasible: no feasible point (detail says whether the equalities already contradict each other);
  ///  - kIterationLimit: max_iterations reached; x is the last iterate of the dual method: dual feasible, but it
  ///    may violate constraints not yet added (not a usable command without a check: max_violation says by how
  ///    much); with warm_start its working set seeds the next Solve;
  ///  - kInvalidInput: sizes, non-finite data, lower > upper, H not symmetric or not positive definite (detail);
  ///  - kSolverFailure: a non-finite value appeared (detail kNumerical).
  /// @param problem  the QP (n vars, m_eq equalities, m_in two-sided rows, optional variable bounds)
  /// @param solution output, sized to the problem; must not be null
  /// @rt safe
  Status Solve(const Problem& problem, Solution* solution) noexcept;

  /// Forgets the working set kept for warm starts. @rt safe
  void ResetWarmStart() noexcept { warm_valid_ = false; }
  /// @rt safe
  const QpSolverConfig& config() const noexcept { return config_; }
  /// @rt init-only
  void set_config(const QpSolverConfig& config) noexcept { config_ = config; }

 private:
  using Index = Eigen::Index;
  using VarVector = qp_detail::Vector<MaxVars>;
  using Matrix = qp_detail::SquareMatrix<MaxVars>;
  // Constraint ids: [0, m_eq) rows of A_eq, [m_eq, m_eq + m_in) rows of A_in, then n variable bounds.
  static constexpr int kMaxCons = MaxEq + MaxIneq + MaxVars;
  // Per-constraint state. For equality-type constraints (A_eq rows, lower == upper) only kInactive, kEquality and
  // kRedundant occur; kLower/kUpper say which side of a two-sided constraint is in the working set.
  using State = QpActive;

  Status Validate(const Problem& p, QpDetail* detail) const noexcept;
  bool FactorHessian(const Problem& p) noexcept;
  void Prepare(const Problem& p) noexcept;
  bool IsEqualityType(int id, const Problem& p) const noexcept;
  double NormalisedRhs(int id, int sign, const Problem& p) const noexcept;
  double NormalisedResidual(int id, int sign, const Problem& p, const VarVector& x) const noexcept;
  double FeasTol(int id, int sign, const Problem& p) const noexcept;
  void ComputeD(int id, int sign, const Problem& p) noexcept;
  bool IsDependent() const noexcept;
  void AddToWorkingSet(int id, int sign) noexcept;
  void DropFromWorkingSet(Index k) noexcept;
  void RotateColumns(Index a, Index b, double c, double s) noexcept;
  void SolveR(Index q, VarVector* v) const noexcept;
  void SolveRTransposed(Index q, VarVector* v) const noexcept;
  void ComputeUFromFactorisation(const Problem& p) noexcept;
  void ComputeXFromFactorisation(const Problem& p) noexcept;
  bool FindMostViolated(const Problem& p, int* id, int* sign) noexcept;
  void TryAddInitial(int id, int sign, const Problem& p) noexcept;
  Status Finish(const Problem& p, Solution* out, Status status, QpDetail detail, int iterations) noexcept;
  double MaxViolation(const Problem& p) const noexcept;
  void KeepWorkingSetForWarmStart(Index q_equalities) noexcept;

  QpSolverConfig config_;
  Index n_ = 0;
  Index m_eq_ = 0;
  Index m_in_ = 0;
  bool bounds_ = false;

  Matrix J_;       // (n x n) J = L^-T Q; columns [0, q) span the working set (Goldfarb-Idnani's J1), rest J2
  Matrix R_;       // (q x q) upper triangular, L^-1 N = Q [R; 0] for the working-set normals N
  Index q_ = 0;    // working-set size
  VarVector x_;    // current primal iterate
  VarVector u_;    // (q) multipliers of the working set (normalised constraints)
  VarVector d_;    // (n) J^T n+ for the constraint being added
  VarVector z_;    // (n) primal step direction
  VarVector r_;    // (q) negative dual step direction
  VarVector w_;    // (n) scratch
  VarVector nrm_;  // (n) scratch: a normalised constraint normal
  VarVector hv_;   // (n) Householder vector
  qp_detail::Vector<MaxIneq> s_;                    // (m_in) A_in x
  std::array<int, MaxVars> active_id_{};            // working set, in factorisation order
  std::array<std::int8_t, MaxVars> active_sign_{};  // +1: n = a/|a| (lower side, equality); -1: n = -a/|a|
  std::array<double, MaxEq + MaxIneq> inv_norm_{};  // 1/|a| per row of A_eq, A_in (0 for a zero row)
  // Non-zero pattern of sparse rows: count (-1 for a dense row) and column indices.
  static constexpr int kMaxSparse = MaxVars / 4 + 1;
  std::array<std::int16_t, MaxEq + MaxIneq> sparse_count_{};
  std::array<std::array<std::uint16_t, kMaxSparse>, MaxEq + MaxIneq> sparse_index_{};
  Index num_sparse_rows_ = 0;
  std::array<State, kMaxCons> state_{};

  // Warm start: the previous working set (inequality-type constraints only) and the sizes it refers to.
  bool warm_valid_ = false;
  Index warm_n_ = 0;
  Index warm_m_eq_ = 0;
  Index warm_m_in_ = 0;
  bool warm_bounds_ = false;
  int warm_q_ = 0;
  std::array<int, MaxVars> warm_id_{};
  std::array<std::int8_t, MaxVars> warm_sign_{};
};

/// A WBC-class size with headroom (64 variables, 24 equalities, 128 rows; the controller's own size is in
/// whole_body_controller.hpp), compiled once in qp_solver.cpp for the tests and benchmarks.
using WbcQpSolver = QpSolver<64, 24, 128>;
extern template class QpSolver<64, 24, 128>;

}  // namespace strider::wbc
