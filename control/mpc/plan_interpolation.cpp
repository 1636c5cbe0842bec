// SPDX-License-Identifier: MIT
// Control-rate evaluation and time shifting of MpcPlan node trajectories.
#include "control/mpc/plan_interpolation.hpp"

#include <algorithm>
#include <cmath>

namespace strider::mpc {

using core::MpcNode;
using core::MpcPlan;
using core::Status;
using core::Vec3;

namespace {

// Normalised slerp between unit quaternions (x y z w), shortest arc.
Eigen::Vector4d Slerp(const Eigen::Vector4d& a, const Eigen::Vector4d& b, double s) {
  const Eigen::Quaterniond qa(a[3], a[0], a[1], a[2]);
  const Eigen::Quaterniond qb(b[3], b[0], b[1], b[2]);
  const Eigen::Quaterniond q = qa.normalized().slerp(s, qb.normalized());
  return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
}

}  // namespace

Status InterpolatePlan(const MpcPlan& plan, double t, ForceInterpolation force_mode, PlanSample* out) noexcept {
  if (!std::isfinite(t) || plan.seq == 0 || !(plan.dt > 0.0)) return Status::kInvalidInput;
  constexpr int kN = core::kMpcIntervals;
  const double dt = plan.dt;
  const double rel = std::clamp(t - plan.t0, 0.0, kN * dt);
  // A time on a node belongs to the interval it starts (t0 + k dt - t0 may round just below k dt).
  const int k = std::min(static_cast<int>(rel / dt + 1e-9), kN - 1);
  const double tau = std::clamp(rel - k * dt, 0.0, dt);
  const double s = tau / dt;
  const MpcNode& a = plan.node[static_cast<std::size_t>(k)];
  const MpcNode& b = plan.node[static_cast<std::size_t>(k + 1)];
  out->t = t;
  out->rdd = a.rdd;
  out->rd = a.rd + a.rdd * tau;
  out->r = a.r + a.rd * tau + 0.5 * a.rdd * tau * tau;
  out->quat_WB = Slerp(a.quat, b.quat, s);
  out->w_W = (1.0 - s) * a.w + s * b.w;
  // Cubic Hermite basis on [0, 1] and its derivatives (feet: C1 through the node positions and velocities).
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  const double e00 = 12 * s - 6, e10 = 6 * s - 4, e01 = -12 * s + 6, e11 = 6 * s - 2;
  for (std::size_t i = 0; i < static_cast<std::size_t>(core::kNumFeet); ++i) {
    const Vec3& p0 = a.p_foot[i];
    const Vec3& p1 = b.p_foot[i];
    const Vec3 m0 = a.pd_foot[i] * dt;
    const Vec3 m1 = b.pd_foot[i] * dt;
    out->p_foot[i] = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
    out->pd_foot[i] = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / dt;
    out->pdd_foot[i] = (e00 * p0 + e10 * m0 + e01 * p1 + e11 * m1) / (dt * dt);
    out->stance[i] = a.stance[i];
    for (std::size_t j = 0; j < static_cast<std::size_t>(core::kMpcPointsPerFoot); ++j) {
      out->force[i][j] = force_mode == ForceInterpolation::kLinear ? Vec3((1.0 - s) * a.force[i][j] + s * b.force[i][j])
                                                                   : a.force[i][j];
    }
  }
  return Status::kOk;
}

void ShiftPlan(const MpcPlan& plan, double t0_new, MpcPlan* out) noexcept {
  constexpr int kN = core::kMpcIntervals;
  // Work on a copy: out may alias plan.
  const MpcPlan src = plan;
  *out = src;
  out->t0 = t0_new;
  for (int k = 0; k <= kN; ++k) {
    PlanSample at, mid;
    const double t = t0_new + k * src.dt;
    if (InterpolatePlan(src, t, ForceInterpolation::kZeroOrderHold, &at) != Status::kOk) return;
    // Interval quantities from the mid-time of the new interval (the last node repeats the last interval).
    const double tm = k < kN ? t + 0.5 * src.dt : t - 0.5 * src.dt;
    (void)InterpolatePlan(src, tm, ForceInterpolation::kZeroOrderHold, &mid);
    MpcNode& n = out->node[static_cast<std::size_t>(k)];
    n.r = at.r;
    n.rd = at.rd;
    n.quat = at.quat_WB;
    n.w = at.w_W;
    n.rdd = mid.rdd;
    for (std::size_t i = 0; i < static_cast<std::size_t>(core::kNumFeet); ++i) {
      n.p_foot[i] = at.p_foot[i];
      n.pd_foot[i] = at.pd_foot[i];
      n.pdd_foot[i] = mid.pdd_foot[i];
      n.stance[i] = mid.stance[i];
      n.force[i] = mid.force[i];
    }
  }
}

}  // namespace strider::mpc
