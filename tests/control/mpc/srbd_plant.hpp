// SPDX-License-Identifier: MIT
// SRBD plant for the MPC's closed-loop tests: integrates the single rigid body at 1 kHz with the MPC's forces held
// between solves, feet following the MPC's swing trajectory, contacts active per the ContactPlan schedule; and the
// lockstep loop (solve at fixed sim instants, plan applied after a modelled latency).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <deque>
#include <vector>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/mpc_plan.hpp"
#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/mpc_config.hpp"
#include "control/mpc/mpc_input.hpp"
#include "control/mpc/mpc_solver.hpp"
#include "control/mpc/plan_interpolation.hpp"

namespace strider::mpc::test {

/// Where a foot touched down in the plant.
struct Touchdown {
  int contact = -1;  ///< index into ContactPlan::contact
  int foot = 0;
  core::Vec3 p = core::Vec3::Zero();  ///< actual foothold [m]
  double t = 0.0;
};

class SrbdPlant {
 public:
  SrbdPlant(const MpcConfig& cfg, const core::ContactPlan& plan, const SrbdState& s0) : cfg_(cfg), plan_(plan) {
    t_ = s0.t;
    r_ = s0.r;
    v_ = s0.rd;
    q_ = Eigen::Quaterniond(s0.quat_WB[3], s0.quat_WB[0], s0.quat_WB[1], s0.quat_WB[2]).normalized();
    w_B_ = q_.toRotationMatrix().transpose() * s0.w_W;
    for (int i = 0; i < core::kNumFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      p_[ui] = s0.p_foot[ui];
      pd_[ui] = s0.pd_foot[ui];
      stance_[ui] = EvalFootReference(plan_, i, t_).stance;
    }
  }

  /// One step of length dt [s]: contact transitions at t, forces from `sample` (nullptr: none) on the feet in
  /// contact, `push` [N] on the CoM (world), then the SRBD integrated over dt.
  void Step(const PlanSample* sample, const core::Vec3& push, double dt) {
    core::Vec3 f_tot = push + cfg_.mass * core::Vec3(0, 0, -cfg_.gravity);
    core::Vec3 tau = core::Vec3::Zero();
    for (int i = 0; i < core::kNumFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const FootReference ref = EvalFootReference(plan_, i, t_);
      if (ref.stance && !stance_[ui]) {  // touchdown where the swing trajectory brought the foot, on the ground
        p_[ui].z() = ref.ground_z;
        touchdowns_.push_back({ContactIndex(i, t_), i, p_[ui], t_});
      }
      stance_[ui] = ref.stance;
      if (ref.stance) {
        pd_[ui].setZero();
        if (sample == nullptr) continue;
        const Eigen::Matrix3d Rz = Eigen::AngleAxisd(ref.yaw, core::Vec3::UnitZ()).toRotationMatrix();
        for (int j = 0; j < core::kMpcPointsPerFoot; ++j) {
          const auto uj = static_cast<std::size_t>(j);
          core::Vec3 f_S = Rz.transpose() * sample->force[ui][uj];  // contact frame: the plant cannot pull or slip
          f_S.z() = std::max(0.0, f_S.z());
          f_S.x() = std::clamp(f_S.x(), -cfg_.mu * f_S.z(), cfg_.mu * f_S.z());
          f_S.y() = std::clamp(f_S.y(), -cfg_.mu * f_S.z(), cfg_.mu * f_S.z());
          const core::Vec3 f = Rz * f_S;
          const core::Vec3 c = p_[ui] + Rz * cfg_.point_offset_S[ui][uj];
          f_tot += f;
          tau += (c - r_).cross(f);
        }
      } else if (sample != nullptr) {  // swing: follow the MPC's foot trajectory
        p_[ui] = sample->p_foot[ui];
        pd_[ui] = sample->pd_foot[ui];
      }
    }
    const core::Vec3 a = f_tot / cfg_.mass;
    r_ += v_ * dt + 0.5 * a * dt * dt;
    v_ += a * dt;
    const core::Mat3& I = cfg_.inertia_B;
    const core::Vec3 wd = I.inverse() * (q_.toRotationMatrix().transpose() * tau - w_B_.cross(I * w_B_));
    const core::Vec3 w_mid = w_B_ + 0.5 * dt * wd;
    w_B_ += dt * wd;
    const double ang = w_mid.norm() * dt;
    if (ang > 0.0) q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(ang, w_mid.normalized()))).normalized();
    t_ += dt;
  }

  SrbdState State() const {
    SrbdState s;
    s.t = t_;
    s.r = r_;
    s.rd = v_;
    s.quat_WB = Eigen::Vector4d(q_.x(), q_.y(), q_.z(), q_.w());
    s.w_W = q_.toRotationMatrix() * w_B_;
    for (std::size_t i = 0; i < static_cast<std::size_t>(core::kNumFeet); ++i) {
      s.p_foot[i] = p_[i];
      s.pd_foot[i] = pd_[i];
    }
    return s;
  }
  /// Tilt of the body z axis from vertical [rad].
  double Tilt() const { return std::acos(std::clamp((q_ * core::Vec3::UnitZ()).z(), -1.0, 1.0)); }
  bool Fell() const { return r_.z() < 0.45 || Tilt() > 0.785; }
  double t() const { return t_; }
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }

 private:
  int ContactIndex(int foot, double t) const {
    for (int c = 0; c < plan_.count; ++c) {
      const core::Contact& ct = plan_.contact[static_cast<std::size_t>(c)];
      if (ct.foot == foot && ct.t_touchdown <= t && t < ct.t_liftoff) return c;
    }
    return -1;
  }

  MpcConfig cfg_;
  core::ContactPlan plan_;
  double t_ = 0.0;
  core::Vec3 r_, v_, w_B_;
  Eigen::Quaterniond q_;
  std::array<core::Vec3, core::kNumFeet> p_{}, pd_{};
  std::array<bool, core::kNumFeet> stance_{};
  std::vector<Touchdown> touchdowns_;
};

/// The SRBD plant has no legs: a foot lands wherever the MPC puts it at touchdown, however late it was moved, so the
/// swing-reach limit of the foothold box (a whole-body constraint) does not apply to it; the box itself does.
inline void UsePlantReach(MpcConfig* cfg) { cfg->foothold_reach_mps = 9.0; }  // full box from 15 ms before touchdown

/// A push on the CoM triggered when the CoM first passes x_trigger (paper Fig. 3).
struct Push {
  double x_trigger = 0.0;                     ///< [m]
  core::Vec3 force = core::Vec3(97.5, 0, 0);  ///< [N], world
  double duration = 0.1;                      ///< [s]
  double t_applied = -1.0;                    ///< filled in: when it started
};

/// Pushes forward and backward along the 10-step walk of MakeWalkPlan: the paper's forward pushes (97.5 N for 0.1 s
/// at CoM x 0.25 m and 0.85 m) and a backward one (60 N) after each, at 0.55 m and 1.15 m. (Lateral pushes of 25 N
/// already topple the SRBD plant a few steps later: its line contacts leave the roll about them to the orientation
/// term, FORMULATION.md §5.)
inline std::vector<Push> PushSet() {
  return {Push{0.25}, Push{0.55, core::Vec3(-60.0, 0, 0)}, Push{0.85}, Push{1.15, core::Vec3(-60.0, 0, 0)}};
}

struct ClosedLoopOptions {
  double duration = 10.0;       ///< [s]
  double plant_dt = 0.001;      ///< 1 kHz
  double replan_period = 0.05;  ///< a solve every ... [s] (sim time)
  double latency = 0.05;        ///< a plan is applied this long after its state was taken (one solve budget) [s]
  ForceInterpolation force_mode = ForceInterpolation::kZeroOrderHold;
  std::vector<Push> pushes;
  int fail_at_solve = -1;  ///< fault injection: starting at this solve index ...
  int fail_count = 0;      ///< ... this many Ipopt runs time out
};

struct ClosedLoopResult {
  bool fell = false;
  double t_end = 0.0;
  double min_com_z = 1e9, max_com_z = -1e9, max_tilt = 0.0;
  SrbdState final_state;
  std::vector<Touchdown> touchdowns;
  std::vector<Push> pushes;
  // Per solve (excluding the start-up cold solve).
  std::vector<double> solve_ms;
  std::vector<double> cpu_ms;  ///< CPU time of the solving thread (the machine is shared: wall time includes waits)
  std::vector<int> iterations;
  std::vector<core::Status> status;
  std::vector<core::MpcOutcome> outcome;
  std::vector<core::MpcSolveWork> work;
  std::vector<bool> warm;
  std::vector<MpcSolveTiming> timing;
  std::vector<int> kkt_dimension;
  std::vector<double> com_x;         ///< CoM x at each solve
  std::vector<core::MpcPlan> plans;  ///< kept only when record_plans
  std::vector<MpcInput> inputs;      ///< kept only when record_inputs (benchmark replay)
};

/// Lockstep closed loop: the solve at t_s uses the plant state at t_s, its plan is applied from t_s + latency; the
/// start-up plan (a cold solve at t = 0 from the standing state) is applied at once.
inline ClosedLoopResult RunClosedLoop(MpcSolver& solver, const core::ContactPlan& plan, const SrbdState& s0,
                                      ClosedLoopOptions opt, bool record_plans = false, bool record_inputs = false) {
  ClosedLoopResult res;
  SrbdPlant plant(solver.config(), plan, s0);
  core::MpcPlan active;
  std::deque<std::pair<double, core::MpcPlan>> pending;
  MpcInput in;
  in.plan = plan;
  in.state = plant.State();
  if (solver.Solve(in, &active) != core::Status::kOk) {
    res.fell = true;
    return res;
  }
  double next_solve = opt.replan_period;
  int solve_index = 0;
  const int steps = static_cast<int>(std::lround(opt.duration / opt.plant_dt));
  for (int n = 0; n < steps; ++n) {
    const double t = plant.t();
    if (t >= next_solve - 1e-9) {
      next_solve += opt.replan_period;
      in.state = plant.State();
      if (record_inputs) res.inputs.push_back(in);
      if (solve_index == opt.fail_at_solve) solver.ForceTimeouts(opt.fail_count);
      core::MpcPlan p;
      timespec c0{}, c1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      const core::Status st = solver.Solve(in, &p);
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      res.cpu_ms.push_back(1e3 * static_cast<double>(c1.tv_sec - c0.tv_sec) +
                           1e-6 * static_cast<double>(c1.tv_nsec - c0.tv_nsec));
      const MpcSolverStats& ss = solver.stats();
      res.solve_ms.push_back(ss.last_timing.total_ms);
      res.iterations.push_back(ss.last_iterations);
      res.status.push_back(st);
      res.outcome.push_back(ss.last_outcome);
      res.work.push_back(ss.last_work);
      res.warm.push_back(ss.last_warm);
      res.timing.push_back(ss.last_timing);
      res.kkt_dimension.push_back(ss.last_kkt_dimension);
      res.com_x.push_back(in.state.r.x());
      if (p.seq != 0) pending.emplace_back(t + opt.latency, p);
      if (record_plans && p.seq != 0) res.plans.push_back(p);
      ++solve_index;
    }
    while (!pending.empty() && pending.front().first <= t + 1e-9) {
      active = pending.front().second;
      pending.pop_front();
    }
    core::Vec3 push = core::Vec3::Zero();
    const double x = plant.State().r.x();
    for (Push& pu : opt.pushes) {
      if (pu.t_applied < 0.0 && x >= pu.x_trigger) pu.t_applied = t;
      if (pu.t_applied >= 0.0 && t >= pu.t_applied && t < pu.t_applied + pu.duration) push += pu.force;
    }
    PlanSample sample;
    const bool have = InterpolatePlan(active, t, opt.force_mode, &sample) == core::Status::kOk;
    plant.Step(have ? &sample : nullptr, push, opt.plant_dt);
    const SrbdState s = plant.State();
    res.min_com_z = std::min(res.min_com_z, s.r.z());
    res.max_com_z = std::max(res.max_com_z, s.r.z());
    res.max_tilt = std::max(res.max_tilt, plant.Tilt());
    if (plant.Fell()) {
      res.fell = true;
      break;
    }
  }
  res.t_end = plant.t();
  res.final_state = plant.State();
  res.touchdowns = plant.touchdowns();
  res.pushes = opt.pushes;
  return res;
}

/// p-th percentile (0..100) of v (nearest rank).
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto idx = static_cast<std::size_t>(
      std::clamp(std::ceil(p / 100.0 * static_cast<double>(v.size())) - 1.0, 0.0, static_cast<double>(v.size() - 1)));
  return v[idx];
}

}  // namespace strider::mpc::test
