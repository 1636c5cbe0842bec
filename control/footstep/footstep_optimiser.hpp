// SPDX-License-Identifier: MIT
// Fixed-size contact-space local planner (paper Sec. III): adjusts the positions of the free footsteps of a nominal
// plan around (moving) obstacles with a block-banded Levenberg-Marquardt solver; no heap use after Init.
// The formulation (paper eq. 1-7 as implemented), the solver and the constants are explained in
// footstep_optimiser.cpp, next to the code.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "control/footstep/footstep_geometry.hpp"
#include "control/footstep/footstep_terms.hpp"

namespace strider::footstep {

/// Cost of each term at a solution (1/2 sum of squared residuals).
struct TermCosts {
  double prior = 0.0;
  double relative_distance = 0.0;  ///< eq. 4-5
  double collision = 0.0;          ///< eq. 6
  double height = 0.0;             ///< eq. 7 (0 by construction)
};

/// Outcome of FootstepOptimiser::Solve.
struct FootstepResult {
  /// kOk: converged and safe. kInfeasible: converged but not safe. kIterationLimit / kTimeout: stopped early (the
  /// plan is the best found; see `safe`). kInvalidInput / kCapacityExceeded / kNotInitialised: nothing computed,
  /// the output plan is untouched.
  core::Status status = core::Status::kNotInitialised;
  int iterations = 0;        ///< LM iterations over all candidates
  int inner_iterations = 0;  ///< semismooth Newton steps over all LM iterations
  int candidates = 0;        ///< initial guesses solved (0: the input plan was already optimal)
  double initial_cost = 0.0; ///< at the chosen candidate's initial guess
  double final_cost = 0.0;   ///< 1/2 sum |e|^2 at the solution
  TermCosts cost{};          ///< the same, per term
  double min_clearance_m = std::numeric_limits<double>::infinity();  ///< min distance over free contacts [m]
  double max_bound_violation_m = 0.0;  ///< max violation of the hard relative-distance bounds [m]
  double max_height_error_m = 0.0;     ///< max |z - z_support| over the free contacts [m]
  int num_free = 0;          ///< free contacts (2 unknowns each)
  bool warm_started = false;
  /// All free contacts clear every obstacle by >= d_th (whole-body distance per config) and the bounds hold.
  bool safe = false;
  /// Side switches since Init: an obstacle still present passed on the other side than remembered (cumulative, so
  /// a reader that skips replies loses none).
  std::uint32_t side_switches = 0;
};

/// Optional time budget: Solve stops with kTimeout at the first LM iteration that starts after `deadline_s` as
/// told by `now_s(context)` (a caller-supplied clock, e.g. CLOCK_MONOTONIC in the firmware; control/ has no clock).
struct TimeBudget {
  double (*now_s)(const void* context) = nullptr;
  const void* context = nullptr;
  double deadline_s = std::numeric_limits<double>::infinity();
};

/// Contact-space local planner with compile-time capacities (MaxContacts contacts in a plan, MaxObstacles
/// obstacles). Instantiated for <16, 8> and <core::kMaxContacts, core::kMaxObstacles> in footstep_optimiser.cpp.
/// The object is large (tens of kB of fixed workspace): create it once at start-up, e.g. on the heap.
template <int MaxContacts, int MaxObstacles>
class FootstepOptimiser {
 public:
  static_assert(MaxContacts >= 4 && MaxContacts <= core::kMaxContacts, "capacity of a core::ContactPlan");
  static_assert(MaxObstacles >= 1 && MaxObstacles <= core::kMaxObstacles, "capacity of a core::ObstacleSet");
  static constexpr int kMaxContacts = MaxContacts;
  static constexpr int kMaxObstacles = MaxObstacles;
  static constexpr int kMaxVars = 2 * MaxContacts;
  static constexpr int kBlockBand = 2;  ///< block half-bandwidth of the Hessian (contacts j-2..j)
  static constexpr int kMaxRows = MaxContacts * (MaxObstacles * kNumPrimitives + 4);

  /// Stacked (x, y) of the free contacts; one extra always-zero pair (index kMaxVars) stands for "no variable".
  using VarVector = Eigen::Matrix<double, kMaxVars + 2, 1>;

  FootstepOptimiser() = default;

  /// Validates and stores `config`, drops the warm start and the side memory. All buffers are members, so nothing
  /// is allocated here or later. Returns kInvalidInput for a bad config (the optimiser stays uninitialised).
  /// @rt init-only
  [[nodiscard]] core::Status Init(const FootstepConfig& config) noexcept;

  /// Adjusts the free contacts of `nominal` around `obstacles` at time `t_now` [s] and writes the plan to `out`
  /// (same count, feet, yaw, timing and z as `nominal`; out->seq = nominal.seq). `out` may alias `&nominal`.
  /// @param nominal   sorted by t_touchdown, feet alternating, the first two the initial stance (W, m, rad, s)
  /// @param t_now     current time [s], same clock as the plan and obstacles.t
  /// @param obstacles at most MaxObstacles, positive sizes, finite (W, m, m/s)
  /// @param budget    optional deadline (nullptr: iterations only)
  /// @pre Init() returned kOk. @rt safe
  [[nodiscard]] FootstepResult Solve(const core::ContactPlan& nominal, double t_now,
                                     const core::ObstacleSet& obstacles, core::ContactPlan* out,
                                     const TimeBudget* budget = nullptr) noexcept;

  /// Forgets the warm start and the side memory (next Solve is cold). @rt safe
  void Reset() noexcept;

  // ---- Read-only view of the last solve's problem (for reference solvers and tests). ----
  const FootstepConfig& config() const { return cfg_; }
  int num_contacts() const { return count_; }
  int first_free() const { return first_free_; }
  int num_obstacles() const { return nobs_; }
  const ContactGeom& contact_geom(int j) const { return geom_[Idx(j)]; }
  const ObstacleFootprint& footprint(int j, int o) const { return fp_[Idx(j)][Idx(o)]; }
  /// Initial guess of the candidate that was kept (W, m), for contact j (fixed contacts: their position).
  Vec2 initial_guess(int j) const { return Pos(best_x0_, j); }
  /// Side remembered for obstacle id: +1 left of the walking direction, -1 right, 0 none.
  int remembered_side(std::uint8_t id) const noexcept;
  /// 1/2 sum |e|^2 of the last solve's problem at positions `p` of all contacts (fixed ones are ignored). @rt safe
  double CostAt(const std::array<Vec2, MaxContacts>& p, TermCosts* terms = nullptr) const noexcept;
  /// Min whole-body distance [m] of the free contacts at positions `p` to obstacle o (all obstacles if o < 0).
  /// @rt safe
  double ClearanceAt(const std::array<Vec2, MaxContacts>& p, int o = -1) const noexcept;
  /// Cost of the last solve's problem at positions `p` and its analytic gradient with respect to each contact's
  /// horizontal position (0 for fixed contacts), as assembled by the solver. @rt safe
  double CostAndGradientAt(const std::array<Vec2, MaxContacts>& p, std::array<Vec2, MaxContacts>* grad) noexcept;

 private:
  static constexpr std::size_t Idx(int i) { return static_cast<std::size_t>(i); }
  static std::array<double, MaxContacts> MakeYawCache() {
    std::array<double, MaxContacts> a{};
    a.fill(std::numeric_limits<double>::quiet_NaN());  // never equal: the first Setup computes sin/cos
    return a;
  }
  /// Block row i of a symmetric block-banded matrix (2 x 2 blocks, one per free contact): D = A(i, i),
  /// E = A(i, i-1), F = A(i, i-2).
  struct BlockRow {
    Mat2 D = Mat2::Zero();
    Mat2 E = Mat2::Zero();
    Mat2 F = Mat2::Zero();
  };
  using Band = std::array<BlockRow, MaxContacts>;

  struct SideMemory {
    std::uint8_t id = 0;
    std::int8_t side = 0;
    bool used = false;
  };
  /// A one-sided residual linearised at x: the model uses max(0, r + jv . (s_j, s_other)). Collision rows (eq. 6):
  /// other = j-2 (swing), j-1 (body, upper), -1 (foot). Barrier rows (eq. 4): other = j-1; active: the barrier's
  /// value and slope; inactive: its tangent at the bound, r = -(distance to the bound) / sigma_rd.
  struct Row {
    double r = 0.0;
    std::array<double, 4> jv{};
    int v0 = 0;         // variable index of contact j
    int v1 = kMaxVars;  // variable index of the other contact, kMaxVars if it is fixed or absent
  };
  struct RowSet {
    TermCosts terms{};   // of the cost at the point the rows were built at
    double min_d = std::numeric_limits<double>::infinity();  // min distance over the collision rows [m]
    int n = 0;
    std::array<Row, kMaxRows> row{};
  };

  core::Status Setup(const core::ContactPlan& nominal, double t_now, const core::ObstacleSet& obstacles) noexcept;
  Vec2 Pos(const VarVector& x, int j) const {
    return geom_[Idx(j)].free ? Vec2(x.template segment<2>(2 * (j - first_free_))) : geom_[Idx(j)].p_ref;
  }
  int Var(int j) const { return geom_[Idx(j)].free ? 2 * (j - first_free_) : -1; }
  // True cost at x; with rows != nullptr also the model rows (barrier and collision) within the lookahead.
  double Evaluate(const VarVector& x, RowSet* rows, TermCosts* terms) const noexcept;
  // Gradient and generalised Hessian of the damped step model at x + s (rows linearised at x); returns the
  // number of active rows.
  int AssembleModel(const VarVector& x, const RowSet& rows, const VarVector& s, double lambda, VarVector* grad,
                    Band* H) const noexcept;
  // Value of the step model at x + s.
  double ModelValue(const VarVector& x, const RowSet& rows, const VarVector& s, double lambda) const noexcept;
  // Exact minimiser t in [0, 1] of the (convex, piecewise quadratic) model along s + t ds.
  double LineSearch(const VarVector& x, const RowSet& rows, const VarVector& s, const VarVector& ds,
                    double lambda) noexcept;
  double Clearance(const VarVector& x, int o) const noexcept;
  // True when some residual is non-zero at x (stops at the first one found).
  bool AnyActive(const VarVector& x) const noexcept;
  // True when obstacle o is closer than the activation distance to some free step at x (early exit).
  bool Blocks(const VarVector& x, int o) const noexcept;
  double BoundViolation(const VarVector& x) const noexcept;
  void ShiftToSide(VarVector* x, int o, int side, bool cold) const noexcept;
  core::Status RunLm(VarVector* x, const TimeBudget* budget, int* iterations, int* inner, double* cost,
                     double* initial_cost) noexcept;
  bool SolveBand(const Band& A, const VarVector& rhs, VarVector* sol) noexcept;
  double HessDiag(const Band& H, int i) const { return H[Idx(i / 2)].D(i % 2, i % 2); }
  bool Expired(const TimeBudget* budget) const noexcept;

  FootstepConfig cfg_{};
  bool initialised_ = false;

  // Problem of the current solve.
  int count_ = 0;
  int first_free_ = 0;
  int nvar_ = 0;
  int nobs_ = 0;
  std::array<ContactGeom, MaxContacts> geom_{};
  std::array<std::array<ObstacleFootprint, MaxObstacles>, MaxContacts> fp_{};
  std::array<std::uint8_t, MaxObstacles> obs_id_{};
  std::array<Mat2, MaxContacts> prior_P_{};
  std::array<double, MaxContacts> yaw_cache_ = MakeYawCache();  // Hessian of the prior of each free contact (block index)

  // Solver workspace.
  VarVector x_ = VarVector::Zero();
  VarVector x_try_ = VarVector::Zero();
  VarVector x_nom_ = VarVector::Zero();
  VarVector x_base_ = VarVector::Zero();
  VarVector best_x_ = VarVector::Zero();
  VarVector best_x0_ = VarVector::Zero();
  VarVector cand_x0_ = VarVector::Zero();
  VarVector x_base_alt_ = VarVector::Zero();
  VarVector s_ = VarVector::Zero();
  VarVector ds_ = VarVector::Zero();
  VarVector grad_ = VarVector::Zero();
  VarVector diag_ = VarVector::Zero();
  Band H_{};
  Band L_{};                                // block Cholesky factor (D holds inverse diagonal blocks)
  std::array<RowSet, 2> rows_{};
  std::array<double, kMaxRows> bp_t_{};   // line-search breakpoints
  std::array<double, kMaxRows> bp_b_{};
  int ls_crossings_ = 0;  // breakpoints in (0, 1) seen by the last line search
  int last_rows_ = 0;     // rows_ of the point RunLm returned

  // State kept between solves.
  bool warm_valid_ = false;
  std::uint32_t warm_seq_ = 0;
  int warm_count_ = 0;
  std::array<Vec2, MaxContacts> warm_pos_{};
  std::array<std::uint8_t, MaxContacts> warm_foot_{};
  std::array<SideMemory, MaxObstacles> sides_{};
  std::uint32_t side_switches_ = 0;  ///< FootstepResult::side_switches
};

// The capacities compiled in footstep_optimiser.cpp (the definitions live there).
extern template class FootstepOptimiser<16, 8>;
extern template class FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

}  // namespace strider::footstep
