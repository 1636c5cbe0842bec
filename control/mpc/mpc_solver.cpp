// SPDX-License-Identifier: MIT
// MpcSolver over Ipopt 3.11: the TNLP adapter of SrbdProblem, receding-horizon options, warm starts, failure policy.
#include "control/mpc/mpc_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <IpTimingStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/foot_trajectory.hpp"
#include "control/mpc/plan_interpolation.hpp"
#include "control/mpc/srbd_problem.hpp"
#include "control/mpc/warm_start.hpp"

namespace strider::mpc {

using core::MpcPlan;
using core::Status;
using core::Vec3;

namespace {

using Clock = std::chrono::steady_clock;
using P = SrbdProblem;
using Ipopt::Index;
using Ipopt::Number;

double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Accumulates the wall time of one callback.
class EvalTimer {
 public:
  explicit EvalTimer(double* acc_ms) : acc_(acc_ms), t0_(Clock::now()) {}
  ~EvalTimer() { *acc_ += MsSince(t0_); }
  EvalTimer(const EvalTimer&) = delete;
  EvalTimer& operator=(const EvalTimer&) = delete;

 private:
  double* acc_;
  Clock::time_point t0_;
};

// TNLP view of SrbdProblem. Every array it touches was sized in MpcSolver::Init; the callbacks only copy and evaluate.
class SrbdTnlp final : public Ipopt::TNLP {
 public:
  SrbdTnlp(const P* prob, const Iterate* init, Iterate* sol) : prob_(prob), init_(init), sol_(sol) {}

  void BeginRun(bool use_deadline, Clock::time_point deadline) {
    use_deadline_ = use_deadline;
    deadline_ = deadline;
    eval_ms_ = 0.0;
    iterations_ = 0;
    regularized_ = 0;
    finalized_ = false;
    constraint_violation_ = 0.0;
    free_vars_ = 0;
  }
  double eval_ms() const { return eval_ms_; }
  int iterations() const { return iterations_; }
  int regularized() const { return regularized_; }
  bool finalized() const { return finalized_; }
  double constraint_violation() const { return constraint_violation_; }
  int free_vars() const { return free_vars_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = P::kNumVars;
    m = P::kNumRows;
    nnz_jac_g = prob_->nnz_jac();
    nnz_h_lag = prob_->nnz_hess();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    prob_->Bounds(x_l, x_u);
    free_vars_ = 0;
    for (Index v = 0; v < n; ++v) free_vars_ += x_l[v] < x_u[v] ? 1 : 0;
    std::fill(g_l, g_l + m, 0.0);  // every row is an equality (dynamics defects)
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    const auto un = static_cast<std::ptrdiff_t>(n);
    if (init_x) std::copy(init_->x.begin(), init_->x.begin() + un, x);
    if (init_z) {
      std::copy(init_->z_l.begin(), init_->z_l.begin() + un, z_L);
      std::copy(init_->z_u.begin(), init_->z_u.begin() + un, z_U);
    }
    if (init_lambda) std::copy(init_->lam.begin(), init_->lam.begin() + static_cast<std::ptrdiff_t>(m), lambda);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    EvalTimer t(&eval_ms_);
    obj_value = prob_->Objective(x);
    return std::isfinite(obj_value);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    EvalTimer t(&eval_ms_);
    prob_->Gradient(x, grad_f);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    EvalTimer t(&eval_ms_);
    prob_->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol, Number* values) override {
    EvalTimer t(&eval_ms_);
    if (values == nullptr) {
      prob_->JacobianStructure(iRow, jCol);
    } else {
      prob_->JacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    EvalTimer t(&eval_ms_);
    if (values == nullptr) {
      prob_->HessianStructure(iRow, jCol);
    } else {
      prob_->HessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number* g, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, sol_->x.begin());
    std::copy(z_L, z_L + n, sol_->z_l.begin());
    std::copy(z_U, z_U + n, sol_->z_u.begin());
    std::copy(lambda, lambda + m, sol_->lam.begin());
    double viol = 0.0;
    for (Index r = 0; r < m; ++r) viol = std::max(viol, std::abs(g[r]));
    constraint_violation_ = std::isfinite(viol) ? viol : 1e300;
    finalized_ = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number,
                             Number regularization_size, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (regularization_size > 0.0) ++regularized_;
    // Ipopt checks its own limits once per iteration; this adds a wall-clock budget (Ipopt 3.11 has only CPU time).
    return !(use_deadline_ && Clock::now() > deadline_);
  }

 private:
  const P* prob_;
  const Iterate* init_;
  Iterate* sol_;
  bool use_deadline_ = false;
  Clock::time_point deadline_{};
  double eval_ms_ = 0.0;
  int iterations_ = 0;
  int regularized_ = 0;
  bool finalized_ = false;
  double constraint_violation_ = 0.0;
  int free_vars_ = 0;
};

void SetOption(Ipopt::OptionsList& o, const std::string& name, const std::string& value) {
  if (!o.SetStringValue(name, value))
    throw core::ConfigError("mpc config: Ipopt rejected option " + name + "=" + value);
}
void SetOption(Ipopt::OptionsList& o, const std::string& name, double value) {
  if (!o.SetNumericValue(name, value)) {
    std::ostringstream os;
    os << "mpc config: Ipopt rejected option " << name << "=" << value;
    throw core::ConfigError(os.str());
  }
}
void SetOption(Ipopt::OptionsList& o, const std::string& name, int value) {
  if (!o.SetIntegerValue(name, value)) {
    throw core::ConfigError("mpc config: Ipopt rejected option " + name + "=" + std::to_string(value));
  }
}

}  // namespace

struct MpcSolver::Impl {
  MpcConfig cfg;
  P prob;
  Iterate init, sol, prev;
  bool have_prev = false;
  double t_prev = 0.0;
  MpcPlan prev_plan;
  bool have_plan = false;
  std::uint64_t seq = 0;
  int forced_timeouts = 0;
  MpcSolverStats stats;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<SrbdTnlp> tnlp;
  bool initialised = false;

  // Previous solution's footholds, per contact of the plan it solved (warm start of the slots).
  std::array<int, P::kSlots> prev_slot_contact{};
  std::array<Vec3, P::kSlots> prev_slot_value{};
  std::uint32_t prev_plan_seq = 0;
  std::array<Vec3, core::kMaxContacts> foothold{};
  FootTrajectory feet;

  void FillX0(const SrbdState& s) {
    auto& x0 = prob.params().x0;
    const Eigen::Vector4d q = s.quat_WB.normalized();
    for (int a = 0; a < 3; ++a) {
      x0[static_cast<std::size_t>(P::kR + a)] = s.r[a];
      x0[static_cast<std::size_t>(P::kV + a)] = s.rd[a];
      x0[static_cast<std::size_t>(P::kW + a)] = s.w_W[a];
    }
    for (int c = 0; c < 4; ++c) x0[static_cast<std::size_t>(P::kQ + c)] = q[c];
  }

  // Free footholds start where the previous solution put the same contact of the same plan, else at the reference.
  void WarmSlots(std::uint32_t plan_seq) {
    P::Params& pr = prob.params();
    for (int s = 0; s < P::kSlots; ++s) {
      P::SlotParams& sp = pr.slot[static_cast<std::size_t>(s)];
      if (!sp.used || sp.fixed) continue;
      for (int t = 0; t < P::kSlots && plan_seq == prev_plan_seq; ++t) {
        if (prev_slot_contact[static_cast<std::size_t>(t)] == sp.contact)
          sp.value = prev_slot_value[static_cast<std::size_t>(t)];
      }
      for (int a = 0; a < 3; ++a) init.x[static_cast<std::size_t>(P::F(s) + a)] = sp.value[a];
    }
  }

  void KeepSlots(std::uint32_t plan_seq) {
    const P::Params& pr = prob.params();
    prev_plan_seq = plan_seq;
    for (int s = 0; s < P::kSlots; ++s) {
      const P::SlotParams& sp = pr.slot[static_cast<std::size_t>(s)];
      prev_slot_contact[static_cast<std::size_t>(s)] = sp.used ? sp.contact : -1;
      prev_slot_value[static_cast<std::size_t>(s)] =
          Vec3(sol.x[static_cast<std::size_t>(P::F(s))], sol.x[static_cast<std::size_t>(P::F(s) + 1)],
               sol.x[static_cast<std::size_t>(P::F(s) + 2)]);
    }
  }

  void BuildPlan(const double* x, const MpcInput& in, Status status, double solve_ms, MpcPlan* out) {
    const SrbdState& s = in.state;
    const P::Params& pr = prob.params();
    out->seq = ++seq;
    out->t0 = s.t;
    out->dt = cfg.dt;
    out->status = status;
    out->iterations = stats.last_iterations;
    out->solve_ms = solve_ms;
    out->contact_plan_seq = in.plan.seq;
    out->t_solution = s.t;
    out->consecutive_failures = 0;
    // Footholds per contact: the plan's p_WS, the measured sole for the contacts the feet stand on, the solution's.
    for (int c = 0; c < in.plan.count; ++c)
      foothold[static_cast<std::size_t>(c)] = in.plan.contact[static_cast<std::size_t>(c)].p_WS;
    for (int i = 0; i < core::kNumFeet; ++i) {
      const int c = ActiveContact(in.plan, i, s.t);
      if (c >= 0) foothold[static_cast<std::size_t>(c)] = s.p_foot[static_cast<std::size_t>(i)];
    }
    for (int sl = 0; sl < P::kSlots; ++sl) {
      const P::SlotParams& sp = pr.slot[static_cast<std::size_t>(sl)];
      if (sp.used) foothold[static_cast<std::size_t>(sp.contact)] = Vec3(x[P::F(sl)], x[P::F(sl) + 1], x[P::F(sl) + 2]);
    }
    feet.Setup(&in.plan, s, foothold);
    const Vec3 g(0, 0, -cfg.gravity);
    for (int k = 0; k <= P::kN; ++k) {
      const double* xk = x + P::X(k);
      core::MpcNode& n = out->node[static_cast<std::size_t>(k)];
      Eigen::Vector4d q(xk[P::kQ], xk[P::kQ + 1], xk[P::kQ + 2], xk[P::kQ + 3]);
      q.normalize();
      n.r = Vec3(xk[P::kR], xk[P::kR + 1], xk[P::kR + 2]);
      n.quat = q;
      n.rd = Vec3(xk[P::kV], xk[P::kV + 1], xk[P::kV + 2]);
      n.w = Vec3(xk[P::kW], xk[P::kW + 1], xk[P::kW + 2]);
      const int ki = std::min(k, P::kN - 1);  // node N repeats the last interval's inputs
      Vec3 f_tot = Vec3::Zero();
      for (int i = 0; i < core::kNumFeet; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const FootState fs = feet.Eval(i, s.t + k * cfg.dt);
        n.p_foot[ui] = fs.p;
        n.pd_foot[ui] = fs.pd;
        n.pdd_foot[ui] = fs.pdd;
        n.stance[ui] = pr.interval[static_cast<std::size_t>(ki)].stance[ui];
        for (int j = 0; j < core::kMpcPointsPerFoot; ++j) {
          n.force[ui][static_cast<std::size_t>(j)] = prob.PointForce(x, ki, i, j);
          f_tot += n.force[ui][static_cast<std::size_t>(j)];
        }
      }
      n.rdd = f_tot / cfg.mass + g;
    }
  }

  void ApplyOptions() {
    Ipopt::OptionsList& o = *app->Options();
    const MpcSolverOptions& s = cfg.solver;
    SetOption(o, "print_level", s.print_level);
    SetOption(o, "sb", std::string("yes"));
    SetOption(o, "linear_solver", s.linear_solver);
    if (s.linear_solver == "mumps") {
      SetOption(o, "mumps_pivot_order", s.mumps_pivot_order);
      SetOption(o, "mumps_permuting_scaling", s.mumps_permuting_scaling);
      SetOption(o, "mumps_scaling", s.mumps_scaling);
      SetOption(o, "mumps_pivtol", s.mumps_pivtol);
      SetOption(o, "mumps_mem_percent", s.mumps_mem_percent);
    }
    SetOption(o, "hessian_approximation", std::string("exact"));
    SetOption(o, "fixed_variable_treatment", std::string("make_parameter"));
    SetOption(o, "mu_strategy", std::string("monotone"));
    SetOption(o, "tol", s.tol);
    SetOption(o, "acceptable_tol", s.acceptable_tol);
    SetOption(o, "acceptable_iter", s.acceptable_iter);
    SetOption(o, "constr_viol_tol", s.constr_viol_tol);
    SetOption(o, "acceptable_constr_viol_tol", s.acceptable_constr_viol_tol);
    SetOption(o, "print_timing_statistics", std::string(s.print_timing_statistics ? "yes" : "no"));
    SetOption(o, "fast_step_computation", std::string(s.fast_step_computation ? "yes" : "no"));
    // Warm starts: keep the shifted iterate (and its multipliers) where it is instead of pushing it inside.
    SetOption(o, "warm_start_bound_push", s.bound_push_warm);
    SetOption(o, "warm_start_bound_frac", s.bound_push_warm);
    SetOption(o, "warm_start_slack_bound_push", s.bound_push_warm);
    SetOption(o, "warm_start_slack_bound_frac", s.bound_push_warm);
    SetOption(o, "warm_start_mult_bound_push", s.bound_push_warm);
    for (const auto& [k, v] : s.string_options) SetOption(o, k, v);
    for (const auto& [k, v] : s.numeric_options) SetOption(o, k, v);
    for (const auto& [k, v] : s.integer_options) SetOption(o, k, v);
  }

  // Per-run options (the rest is set once in Init; config extras there override the defaults above).
  void ApplyRunOptions(bool warm) {
    Ipopt::OptionsList& o = *app->Options();
    const MpcSolverOptions& s = cfg.solver;
    o.SetStringValue("warm_start_init_point", warm ? "yes" : "no");
    o.SetNumericValue("mu_init", warm ? s.mu_init_warm : 0.1);
    o.SetIntegerValue("max_iter", warm ? s.max_iter_warm : s.max_iter_cold);
    const double cpu = warm ? s.max_cpu_time_s : s.max_cpu_time_cold_s;
    o.SetNumericValue("max_cpu_time", forced_timeouts > 0 ? 1e-9 : (cpu > 0.0 ? cpu : 1e6));
  }
};

MpcSolver::MpcSolver() : impl_(std::make_unique<Impl>()) {}
MpcSolver::~MpcSolver() = default;

const MpcSolverStats& MpcSolver::stats() const noexcept { return impl_->stats; }
const MpcConfig& MpcSolver::config() const noexcept { return impl_->cfg; }

void MpcSolver::ForceTimeouts(int count) noexcept { impl_->forced_timeouts = std::max(0, count); }

void MpcSolver::Reset() noexcept {
  impl_->have_prev = false;
  impl_->have_plan = false;
  impl_->stats.consecutive_failures = 0;
}

Status MpcSolver::Init(const MpcConfig& config) {
  ValidateConfig(config);
  Impl& m = *impl_;
  m.cfg = config;
  m.prob.Init(config);
  m.init.Resize();
  m.sol.Resize();
  m.prev.Resize();
  m.have_prev = m.have_plan = false;
  m.stats = MpcSolverStats{};
  m.app = new Ipopt::IpoptApplication();
  m.ApplyOptions();
  // Options come from the config only: an empty stream instead of a stray ipopt.opt in the working directory.
  std::istringstream no_option_file;
  if (m.app->Initialize(no_option_file) != Ipopt::Solve_Succeeded) return Status::kSolverFailure;
  m.tnlp = new SrbdTnlp(&m.prob, &m.init, &m.sol);
  m.initialised = true;
  return Status::kOk;
}

Status MpcSolver::Solve(const MpcInput& in, MpcPlan* out) {
  Impl& m = *impl_;
  MpcSolverStats& st = m.stats;
  ++st.calls;
  if (!m.initialised) return Status::kNotInitialised;
  if (ValidateState(in.state) != Status::kOk || ValidateContactPlan(in.plan) != Status::kOk) {
    ++st.invalid_inputs;
    return Status::kInvalidInput;
  }
  const double t0 = in.state.t;
  P::Params& params = m.prob.params();
  const Status sched = BuildSchedule(in.plan, in.state, m.cfg, &params);
  if (sched != Status::kOk) {
    ++st.invalid_inputs;
    return sched;
  }
  m.FillX0(in.state);
  m.prob.Prepare();

  const MpcSolverOptions& so = m.cfg.solver;
  const double shift_s = t0 - m.t_prev;
  const bool warm = m.have_prev && st.consecutive_failures < static_cast<std::uint32_t>(so.cold_start_after_failures) &&
                    shift_s >= 0.0 && shift_s <= so.max_warm_shift_s;
  if (warm) {
    ShiftIterate(m.prev, shift_s / m.cfg.dt, m.cfg.dt, &m.init);
    m.WarmSlots(in.plan.seq);
  } else {
    ColdIterate(params, m.cfg, &m.init);
    ++st.cold_starts;
  }
  AdaptIterate(m.cfg, warm ? so.mu_init_warm : 0.1, &params, &m.init);

  Ipopt::ApplicationReturnStatus rs = Ipopt::Internal_Error;
  const Clock::time_point start = Clock::now();
  const double budget = warm ? so.time_budget_s : so.time_budget_cold_s;
  try {
    m.ApplyRunOptions(warm);
    m.tnlp->BeginRun(budget > 0.0, start + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(std::max(budget, 0.0))));
    ++st.solver_calls;
    rs = m.app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(m.tnlp)));
  } catch (...) {
    rs = Ipopt::NonIpopt_Exception_Thrown;
  }
  const double wall_ms = MsSince(start);
  const bool forced = m.forced_timeouts > 0;
  if (forced) --m.forced_timeouts;

  st.last_warm = warm;
  st.last_ipopt_status = static_cast<int>(rs);
  st.last_iterations = m.tnlp->iterations();
  st.last_constraint_violation = m.tnlp->constraint_violation();
  st.last_free_variables = m.tnlp->free_vars();
  st.last_kkt_dimension = st.last_free_variables + P::kNumRows;
  MpcSolveTiming& tm = st.last_timing;
  tm.total_ms = wall_ms;
  tm.eval_ms = m.tnlp->eval_ms();
  tm.regularized_iterations = m.tnlp->regularized();
  try {
    Ipopt::TimingStatistics& ts = m.app->IpoptDataObject()->TimingStats();
    tm.symbolic_ms = 1e3 * ts.LinearSystemSymbolicFactorization().TotalWallclockTime();
    tm.backsolve_ms = 1e3 * ts.LinearSystemBackSolve().TotalWallclockTime();
    tm.linear_total_ms = 1e3 * ts.StdAugSystemSolverMultiSolve().TotalWallclockTime();
    tm.factor_ms = std::max(0.0, tm.linear_total_ms - tm.symbolic_ms - tm.backsolve_ms -
                                     1e3 * ts.LinearSystemStructureConverter().TotalWallclockTime());
  } catch (...) {
    tm.symbolic_ms = tm.factor_ms = tm.backsolve_ms = tm.linear_total_ms = 0.0;
  }

  // An iteration cap, the wall budget or the CPU limit stop Ipopt between iterations: an iterate that satisfies the
  // dynamics to acceptable_constr_viol_tol (the bounds, i.e. the friction cones, hold at every iterate) is a usable
  // plan, published as kIterationLimit; otherwise the run failed.
  const bool usable = st.last_constraint_violation <= so.acceptable_constr_viol_tol;
  Status status = Status::kSolverFailure;
  switch (rs) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      status = Status::kOk;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      status = usable ? Status::kIterationLimit : Status::kSolverFailure;
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:
      status = usable ? Status::kIterationLimit : Status::kTimeout;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      status = Status::kInfeasible;
      break;
    default:
      status = Status::kSolverFailure;
      break;
  }
  if (forced) status = Status::kTimeout;  // fault injection: a timeout whatever Ipopt made of the 1e-9 s limit
  if (!m.tnlp->finalized() && (status == Status::kOk || status == Status::kIterationLimit)) {
    status = Status::kSolverFailure;
  }
  if ((status == Status::kOk || status == Status::kIterationLimit) && warm && so.late_after_s > 0.0 &&
      wall_ms > 1e3 * so.late_after_s) {
    status = Status::kTimeout;
    ++st.late;
  }
  st.last_status = status;

  if (status == Status::kOk || status == Status::kIterationLimit) {
    ++st.successes;
    st.consecutive_failures = 0;
    m.BuildPlan(m.sol.x.data(), in, status, wall_ms, out);
    m.KeepSlots(in.plan.seq);
    std::swap(m.prev, m.sol);  // the accepted solution becomes the next warm start
    m.have_prev = true;
    m.t_prev = t0;
    m.prev_plan = *out;
    m.have_plan = true;
    return status;
  }
  ++st.failures;
  ++st.consecutive_failures;
  if (m.have_plan) {
    ShiftPlan(m.prev_plan, t0, out);
    out->seq = ++m.seq;
    out->consecutive_failures = st.consecutive_failures;
  }
  out->status = status;
  out->iterations = st.last_iterations;
  out->solve_ms = wall_ms;
  return status;
}

}  // namespace strider::mpc
