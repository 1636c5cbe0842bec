// SPDX-License-Identifier: MIT
#include "control/locomotion/swing_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "control/core/status.hpp"
#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/plan_interpolation.hpp"

namespace strider::locomotion {

Eigen::Vector2d SwingTracker::ReachableFoothold(const core::ContactPlan& planned, int next,
                                                const Eigen::Vector2d& xy) noexcept {
  if (next < 1) return xy;
  // The other foot's contact before it (the plan alternates feet; a repeated foot has no such contact to check).
  const core::Contact& prev = planned.contact[static_cast<std::size_t>(next - 1)];
  core::Contact c = planned.contact[static_cast<std::size_t>(next)];
  if (prev.foot == c.foot) return xy;
  c.p_WS.head<2>() = xy;
  (void)footstep::ClampToReach(cfg_.reach, prev, &c);  // x-y only is used: the yaw is the plan's
  const double moved = (c.p_WS.head<2>() - xy).norm();
  if (moved > 0.0) {
    ++stats_.mpc_footholds_clamped;
    stats_.clamp_max_m = std::max(stats_.clamp_max_m, moved);
  }
  return cfg_.clamp_to_reach ? Eigen::Vector2d(c.p_WS.head<2>()) : xy;
}

FootTarget SwingTracker::Update(int foot, double t, const core::ContactPlan& planned, const core::MpcPlan* mpc_plan,
                                const core::Vec3& p_now) noexcept {
  const auto i = static_cast<std::size_t>(foot);
  Foot& ft = feet_[i];
  const mpc::FootReference fr = mpc::EvalFootReference(planned, foot, t);
  FootTarget out;
  out.stance = fr.stance;
  out.yaw = fr.yaw;
  if (ft.prev_stance && !fr.stance) {
    ft.liftoff = p_now;
    ft.started = false;
  }
  out.touched_down = !ft.prev_stance && fr.stance;
  ft.prev_stance = fr.stance;
  if (fr.stance) {
    out.p = p_now;
    return out;
  }
  // Swing: from the liftoff position to the touchdown target between the bracketing contacts.
  double t0 = t, t1 = t + 0.1;
  core::Vec3 target = fr.p;
  int next = -1;  // the contact the swing lands on
  for (int k = 0; k < planned.count; ++k) {
    const core::Contact& c = planned.contact[static_cast<std::size_t>(k)];
    if (c.foot != foot) continue;
    if (c.t_liftoff <= t) t0 = c.t_liftoff;
    if (c.t_touchdown > t) {
      t1 = c.t_touchdown;
      target = c.p_WS;
      next = k;
      break;
    }
  }
  if (mpc_plan != nullptr && t1 <= mpc_plan->t0 + core::kMpcIntervals * mpc_plan->dt) {
    mpc::PlanSample at_touchdown;
    if (mpc::InterpolatePlan(*mpc_plan, t1, mpc::ForceInterpolation::kZeroOrderHold, &at_touchdown) ==
        core::Status::kOk) {
      const Eigen::Vector2d mpc_xy = at_touchdown.p_foot[i].head<2>();
      if (cfg_.mpc_foothold_tolerance_m <= 0.0 ||
          (mpc_xy - target.head<2>()).norm() <= cfg_.mpc_foothold_tolerance_m)
        target.head<2>() = ReachableFoothold(planned, next, mpc_xy);
      else
        ++stats_.mpc_footholds_ignored;
    }
  }
  const double s = (t - t0) / (t1 - t0 > 1e-3 ? t1 - t0 : 1e-3);
  if (!ft.started) {
    ft.target = target;
    ft.requested = target.head<2>();
    ft.xy.Start(ft.liftoff.head<2>(), target.head<2>(), t0, t1);
    ft.started = true;
  } else if (s < cfg_.freeze_fraction && ((target.head<2>() - ft.requested).norm() > 1e-4 ||
                                          std::fabs(t1 - ft.xy.touchdown_time()) > 1e-6)) {
    // The planner or the MPC moved the touchdown: re-plan x-y from the current reference (no jump), moving the end
    // point by no more than the acceleration bound allows in the time left.
    Eigen::Vector2d goal = target.head<2>();
    ft.requested = goal;
    ++stats_.retargets;
    if (cfg_.retarget_accel_mps2 > 0.0) {
      const double left = std::max(t1 - t, 0.0);
      const double reach = cfg_.retarget_accel_mps2 * left * left * (std::sqrt(3.0) / 10.0);
      const Eigen::Vector2d d = goal - ft.xy.target();
      const double n = d.norm();
      if (n > reach) {
        goal = ft.xy.target() + d * (reach / n);
        ++stats_.retargets_cut;
        stats_.cut_max_m = std::max(stats_.cut_max_m, n - reach);
      }
    }
    ft.target.head<2>() = goal;
    ft.target.z() = target.z();
    ft.xy.Retarget(goal, t, t1);
  }
  const wbc::SwingPoint sp = wbc::EvalSwing(ft.liftoff, ft.target, t0, t1, cfg_.height_m, cfg_.sink_m, t);
  Eigen::Vector2d pxy, vxy, axy;
  ft.xy.Eval(t, &pxy, &vxy, &axy);
  out.p << pxy, sp.p.z();
  out.v << vxy, sp.v.z();
  out.a << axy, sp.a.z();
  return out;
}

}  // namespace strider::locomotion
