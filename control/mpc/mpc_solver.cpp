// SPDX-License-Identifier: MIT
// MpcSolver over Ipopt 3.11: the TNLP adapter of SrbdProblem, receding-horizon options, warm starts, budgets, work
// counters and the outcome policy (optimal / acceptable / capped / failed, previous plan kept on failure).
#include "control/mpc/mpc_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpJournalist.hpp>
#include <IpTNLP.hpp>
#include <IpTimingStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>

#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/foot_trajectory.hpp"
#include "control/mpc/plan_interpolation.hpp"
#include "control/mpc/srbd_problem.hpp"
#include "control/mpc/warm_start.hpp"

// Ipopt 3.11 times every phase of every iteration (TimedTask, always on: 3.11 has no timing_statistics option) and
// reads the process CPU and system time with one getrusage() system call each, about a hundred calls per iteration:
// 12 % of a warm solve's thread CPU time, measured side by side (FORMULATION.md §4). Defining the two readers here
// overrides libipopt's (ELF symbol interposition: libipopt calls its exported functions through the PLT). They
// return the steady clock: Ipopt's CPU-time figures become wall-clock figures, and its max_cpu_time would be a
// wall-clock limit, so MpcSolver leaves it unlimited and checks its budgets in the intermediate callback.
// Process-wide, but control/mpc is the only Ipopt user (DESIGN.md). With a static or -Bsymbolic libipopt the
// override would have no effect (and do no harm).
namespace Ipopt {
Number CpuTime() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
Number SysTime() { return 0.0; }
}  // namespace Ipopt

namespace strider::mpc {

using core::MpcOutcome;
using core::MpcPlan;
using core::Status;
using core::Vec3;

namespace {

using Clock = std::chrono::steady_clock;
using P = SrbdProblem;
using Ipopt::Index;
using Ipopt::Number;

constexpr double kSameTouchdownS = 1e-6;  // touchdown times this close belong to the same contact [s]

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

// Counts the linear-algebra work of a run from Ipopt's own journal: Ipopt 3.11 reports it nowhere else. Its MUMPS
// interface announces every numeric factorisation (job 2) and every solve (job 3) with a fixed message at
// J_MOREDETAILED in J_LINEAR_ALGEBRA; the journal accepts only that category and level and compares the format
// strings, so nothing is formatted. (The messages' arguments, CPU and wall clock readings, are computed by Ipopt
// whether or not any journal accepts them.)
class WorkJournal final : public Ipopt::Journal {
 public:
  WorkJournal() : Ipopt::Journal("strider-work", Ipopt::J_NONE) {
    SetAllPrintLevels(Ipopt::J_NONE);
    SetPrintLevel(Ipopt::J_LINEAR_ALGEBRA, Ipopt::J_MOREDETAILED);
  }
  void Reset() { factorizations_ = backsolves_ = 0; }
  int factorizations() const { return factorizations_; }
  int backsolves() const { return backsolves_; }

 private:
  static bool Starts(const char* s, const char* prefix) { return std::strncmp(s, prefix, std::strlen(prefix)) == 0; }
  void Count(Ipopt::EJournalCategory category, Ipopt::EJournalLevel level, const char* text) {
    if (category != Ipopt::J_LINEAR_ALGEBRA || level != Ipopt::J_MOREDETAILED) return;
    if (Starts(text, "Calling MUMPS-2")) ++factorizations_;
    if (Starts(text, "Calling MUMPS-3")) ++backsolves_;
  }
  void PrintImpl(Ipopt::EJournalCategory category, Ipopt::EJournalLevel level, const char* str) override {
    Count(category, level, str);
  }
  void PrintfImpl(Ipopt::EJournalCategory category, Ipopt::EJournalLevel level, const char* pformat,
                  va_list) override {
    Count(category, level, pformat);
  }
  void FlushBufferImpl() override {}

  int factorizations_ = 0;
  int backsolves_ = 0;
};

// TNLP view of SrbdProblem. Every array it touches was sized in MpcSolver::Init; the callbacks only copy and evaluate.
class SrbdTnlp final : public Ipopt::TNLP {
 public:
  SrbdTnlp(const P* prob, const Iterate* init, Iterate* sol) : prob_(prob), init_(init), sol_(sol) {}

  // Budgets of one run: a wall-clock deadline, a process CPU-time limit (<= 0: none) and the fault injection that
  // stops after the first iteration.
  void BeginRun(bool use_deadline, Clock::time_point deadline, double cpu_limit_s, bool forced_stop) {
    use_deadline_ = use_deadline;
    deadline_ = deadline;
    cpu_limit_s_ = cpu_limit_s;
    cpu_start_ = cpu_limit_s > 0.0 ? std::clock() : 0;
    forced_stop_ = forced_stop;
    eval_ms_ = 0.0;
    iterations_ = 0;
    regularized_ = 0;
    function_evals_ = derivative_evals_ = 0;
    finalized_ = false;
    constraint_violation_ = 0.0;
    free_vars_ = 0;
  }
  double eval_ms() const { return eval_ms_; }
  int iterations() const { return iterations_; }
  int regularized() const { return regularized_; }
  int function_evals() const { return function_evals_; }
  int derivative_evals() const { return derivative_evals_; }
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
    ++function_evals_;
    obj_value = prob_->Objective(x);
    return std::isfinite(obj_value);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    EvalTimer t(&eval_ms_);
    ++derivative_evals_;
    prob_->Gradient(x, grad_f);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    EvalTimer t(&eval_ms_);
    ++function_evals_;
    prob_->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol, Number* values) override {
    EvalTimer t(&eval_ms_);
    if (values == nullptr) {
      prob_->JacobianStructure(iRow, jCol);
    } else {
      ++derivative_evals_;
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
      ++derivative_evals_;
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
    // The budgets, checked once per iteration (Ipopt 3.11 has no wall-clock limit, and its CPU-time reader is the
    // steady clock here: see Ipopt::CpuTime above).
    if (forced_stop_ && iter >= 1) return false;
    if (use_deadline_ && Clock::now() > deadline_) return false;
    return !(cpu_limit_s_ > 0.0 && static_cast<double>(std::clock() - cpu_start_) > cpu_limit_s_ * CLOCKS_PER_SEC);
  }

 private:
  const P* prob_;
  const Iterate* init_;
  Iterate* sol_;
  bool use_deadline_ = false;
  Clock::time_point deadline_{};
  double cpu_limit_s_ = 0.0;
  std::clock_t cpu_start_ = 0;
  bool forced_stop_ = false;
  double eval_ms_ = 0.0;
  int iterations_ = 0;
  int regularized_ = 0;
  int function_evals_ = 0;
  int derivative_evals_ = 0;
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
  Ipopt::SmartPtr<WorkJournal> journal;
  Ipopt::SmartPtr<SrbdTnlp> tnlp;
  bool initialised = false;

  // Previous solution's footholds and the contacts they belonged to (warm start of the slots). A contact is known by
  // its foot and touchdown time: the plan's seq and indices change whenever a foot lands (the landed foothold is
  // committed) or the footstep planner replans, the contact itself does not.
  struct SlotMemory {
    bool used = false;
    int foot = 0;
    double t_touchdown = 0.0;
    Vec3 value = Vec3::Zero();
  };
  std::array<SlotMemory, P::kSlots> prev_slot{};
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

  // Free footholds start where the previous solution put the same contact (same foot and touchdown time), else at
  // the plan's contact.
  void WarmSlots(const core::ContactPlan& plan) {
    P::Params& pr = prob.params();
    for (int s = 0; s < P::kSlots; ++s) {
      P::SlotParams& sp = pr.slot[static_cast<std::size_t>(s)];
      if (!sp.used || sp.fixed) continue;
      const double t_td = plan.contact[static_cast<std::size_t>(sp.contact)].t_touchdown;
      for (const SlotMemory& m : prev_slot) {
        if (m.used && m.foot == sp.foot && std::abs(m.t_touchdown - t_td) <= kSameTouchdownS) sp.value = m.value;
      }
      for (int a = 0; a < 3; ++a) init.x[static_cast<std::size_t>(P::F(s) + a)] = sp.value[a];
    }
  }

  void KeepSlots(const core::ContactPlan& plan) {
    const P::Params& pr = prob.params();
    for (int s = 0; s < P::kSlots; ++s) {
      const P::SlotParams& sp = pr.slot[static_cast<std::size_t>(s)];
      SlotMemory& m = prev_slot[static_cast<std::size_t>(s)];
      m.used = sp.used;
      if (!sp.used) continue;
      m.foot = sp.foot;
      m.t_touchdown = plan.contact[static_cast<std::size_t>(sp.contact)].t_touchdown;
      m.value = Vec3(sol.x[static_cast<std::size_t>(P::F(s))], sol.x[static_cast<std::size_t>(P::F(s) + 1)],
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
    out->outcome = stats.last_outcome;
    out->iterations = stats.last_iterations;
    out->work = stats.last_work;
    out->solve_ms = solve_ms;
    out->contact_plan_seq = in.plan.seq;
    out->t_solution = s.t;
    out->consecutive_failures = 0;
    // Footholds per contact: the plan's p_WS, the measured sole for the contacts the feet stand on, the solution's.
    for (int c = 0; c < in.plan.count; ++c)
      foothold[static_cast<std::size_t>(c)] = in.plan.contact[static_cast<std::size_t>(c)].p_WS;
    for (int i = 0; i < core::kNumFeet; ++i) {
      const int c = core::StandingContact(in.plan, i, s.t);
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

  void ApplyOptions(Ipopt::OptionsList& o) const {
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
    // The problem is scaled by construction (SI units, weights of FORMULATION.md): Ipopt's gradient-based scaling
    // changed no iterate here, and it costs a gradient and a Jacobian evaluation per solve.
    SetOption(o, "nlp_scaling_method", std::string("none"));
    SetOption(o, "tol", s.tol);
    SetOption(o, "compl_inf_tol", s.compl_inf_tol);
    SetOption(o, "acceptable_tol", s.acceptable_tol);
    SetOption(o, "acceptable_dual_inf_tol", s.acceptable_dual_inf_tol);
    SetOption(o, "acceptable_iter", s.acceptable_iter);
    SetOption(o, "constr_viol_tol", s.constr_viol_tol);
    SetOption(o, "acceptable_constr_viol_tol", s.acceptable_constr_viol_tol);
    SetOption(o, "print_timing_statistics", std::string(s.print_timing_statistics ? "yes" : "no"));
    SetOption(o, "fast_step_computation", std::string(s.fast_step_computation ? "yes" : "no"));
    SetOption(o, "max_cpu_time", 1e6);  // the budgets are the intermediate callback's (SrbdTnlp::BeginRun)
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
  void ApplyRunOptions(Ipopt::OptionsList& o, bool warm) const {
    const MpcSolverOptions& s = cfg.solver;
    o.SetStringValue("warm_start_init_point", warm ? "yes" : "no");
    o.SetNumericValue("mu_init", warm ? s.mu_init_warm : 0.1);
    o.SetIntegerValue("max_iter", warm ? s.max_iter_warm : s.max_iter_cold);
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
  m.ApplyOptions(*m.app->Options());
  // Options come from the config only: an empty stream instead of a stray ipopt.opt in the working directory.
  std::istringstream no_option_file;
  if (m.app->Initialize(no_option_file) != Ipopt::Solve_Succeeded) return Status::kSolverFailure;
  m.journal = new WorkJournal();
  m.app->Jnlst()->AddJournal(Ipopt::GetRawPtr(m.journal));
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
  params.open_floor = in.open_floor;
  m.FillX0(in.state);
  m.prob.Prepare();

  const MpcSolverOptions& so = m.cfg.solver;
  const double shift_s = t0 - m.t_prev;
  const bool warm = m.have_prev && st.consecutive_failures < static_cast<std::uint32_t>(so.cold_start_after_failures) &&
                    shift_s >= 0.0 && shift_s <= so.max_warm_shift_s;
  if (warm) {
    ShiftIterate(m.prev, shift_s / m.cfg.dt, m.cfg.dt, &m.init);
    m.WarmSlots(in.plan);
  } else {
    ColdIterate(params, m.cfg, &m.init);
    ++st.cold_starts;
  }
  AdaptIterate(m.cfg, warm ? so.mu_init_warm : 0.1, &params, &m.init);

  Ipopt::ApplicationReturnStatus rs = Ipopt::Internal_Error;
  const Clock::time_point start = Clock::now();
  const double budget = warm ? so.time_budget_s : so.time_budget_cold_s;
  const bool forced = m.forced_timeouts > 0;
  if (forced) --m.forced_timeouts;
  try {
    m.ApplyRunOptions(*m.app->Options(), warm);
    m.tnlp->BeginRun(budget > 0.0,
                     start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(std::max(budget, 0.0))),
                     warm ? so.max_cpu_time_s : so.max_cpu_time_cold_s, forced);
    m.journal->Reset();
    ++st.solver_calls;
    rs = m.app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(m.tnlp)));
  } catch (...) {
    rs = Ipopt::NonIpopt_Exception_Thrown;
  }
  const double wall_ms = MsSince(start);

  st.last_warm = warm;
  st.last_ipopt_status = static_cast<int>(rs);
  st.last_iterations = m.tnlp->iterations();
  st.last_constraint_violation = m.tnlp->constraint_violation();
  st.last_free_variables = m.tnlp->free_vars();
  st.last_kkt_dimension = st.last_free_variables + P::kNumRows;
  core::MpcSolveWork& work = st.last_work;
  work.iterations = st.last_iterations;
  work.factorizations = m.journal->factorizations();
  work.backsolves = m.journal->backsolves();
  work.function_evals = m.tnlp->function_evals();
  work.derivative_evals = m.tnlp->derivative_evals();
  work.free_variables = st.last_free_variables;
  work.kkt_dimension = st.last_kkt_dimension;
  MpcSolveTiming& tm = st.last_timing;
  tm.total_ms = wall_ms;
  tm.eval_ms = m.tnlp->eval_ms();
  tm.regularized_iterations = m.tnlp->regularized();
  const Ipopt::SmartPtr<Ipopt::IpoptData> data = m.app->IpoptDataObject();
  if (Ipopt::IsValid(data)) {
    Ipopt::TimingStatistics& ts = data->TimingStats();
    tm.symbolic_ms = 1e3 * ts.LinearSystemSymbolicFactorization().TotalWallclockTime();
    tm.backsolve_ms = 1e3 * ts.LinearSystemBackSolve().TotalWallclockTime();
    tm.linear_total_ms = 1e3 * ts.StdAugSystemSolverMultiSolve().TotalWallclockTime();
    tm.factor_ms = std::max(0.0, tm.linear_total_ms - tm.symbolic_ms - tm.backsolve_ms -
                                     1e3 * ts.LinearSystemStructureConverter().TotalWallclockTime());
  } else {
    tm.symbolic_ms = tm.factor_ms = tm.backsolve_ms = tm.linear_total_ms = 0.0;
  }

  // An iteration cap, the wall budget or the CPU limit stop Ipopt between iterations: an iterate that satisfies the
  // dynamics to acceptable_constr_viol_tol (the bounds, i.e. the friction cones, hold at every iterate) is a usable
  // plan, published as kIterationLimit; otherwise the run failed.
  const bool usable = st.last_constraint_violation <= so.acceptable_constr_viol_tol;
  Status status = Status::kSolverFailure;
  MpcOutcome outcome = MpcOutcome::kFailed;
  switch (rs) {
    case Ipopt::Solve_Succeeded:
      status = Status::kOk;
      outcome = MpcOutcome::kOptimal;
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      status = Status::kOk;
      outcome = MpcOutcome::kAcceptable;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      status = usable ? Status::kIterationLimit : Status::kSolverFailure;
      break;
    case Ipopt::User_Requested_Stop:  // a budget ran out (intermediate callback)
      status = usable ? Status::kIterationLimit : Status::kTimeout;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      status = Status::kInfeasible;
      break;
    default:
      status = Status::kSolverFailure;
      break;
  }
  if (status == Status::kIterationLimit) outcome = MpcOutcome::kCapped;
  if (forced) status = Status::kTimeout;  // fault injection: a timeout whatever the stopped iterate is
  if (!m.tnlp->finalized() && (status == Status::kOk || status == Status::kIterationLimit)) {
    status = Status::kSolverFailure;
  }
  if ((status == Status::kOk || status == Status::kIterationLimit) && warm && so.late_after_s > 0.0 &&
      wall_ms > 1e3 * so.late_after_s) {
    status = Status::kTimeout;
    ++st.late;
  }
  if (status != Status::kOk && status != Status::kIterationLimit) outcome = MpcOutcome::kFailed;
  st.last_status = status;
  st.last_outcome = outcome;
  switch (outcome) {
    case MpcOutcome::kOptimal: ++st.optimal; break;
    case MpcOutcome::kAcceptable: ++st.acceptable; break;
    case MpcOutcome::kCapped: ++st.capped; break;
    default: break;
  }

  if (status == Status::kOk || status == Status::kIterationLimit) {
    ++st.successes;
    st.consecutive_failures = 0;
    m.BuildPlan(m.sol.x.data(), in, status, wall_ms, out);
    m.KeepSlots(in.plan);
    m.sol.stance = m.init.stance;  // the schedule it was solved on
    std::swap(m.prev, m.sol);      // the accepted solution becomes the next warm start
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
  out->outcome = outcome;
  out->iterations = st.last_iterations;
  out->work = st.last_work;
  out->solve_ms = wall_ms;
  return status;
}

}  // namespace strider::mpc
