// SPDX-License-Identifier: MIT
// ContactPlan -> gait schedule, swing references and friction-pyramid rays of the SRBD problem.
#include "control/mpc/contact_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::mpc {

using core::Contact;
using core::ContactPlan;
using core::Status;
using core::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

bool Finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

Status ValidateContactPlan(const ContactPlan& plan) noexcept {
  if (plan.count < 2 || plan.count > core::kMaxContacts) return Status::kInvalidInput;
  if (!std::isfinite(plan.swing_height) || plan.swing_height < 0.0) return Status::kInvalidInput;
  double last_td = -std::numeric_limits<double>::infinity();
  std::array<double, core::kNumFeet> last_lo{-std::numeric_limits<double>::infinity(),
                                             -std::numeric_limits<double>::infinity()};
  std::array<bool, core::kNumFeet> seen{};
  for (int c = 0; c < plan.count; ++c) {
    const Contact& ct = plan.contact[static_cast<std::size_t>(c)];
    if (ct.foot >= core::kNumFeet) return Status::kInvalidInput;
    if (!Finite(ct.p_WS) || !std::isfinite(ct.yaw)) return Status::kInvalidInput;
    if (std::isnan(ct.t_touchdown) || std::isnan(ct.t_liftoff)) return Status::kInvalidInput;
    if (!(ct.t_touchdown < ct.t_liftoff)) return Status::kInvalidInput;
    if (ct.t_touchdown < last_td) return Status::kInvalidInput;  // unsorted
    last_td = ct.t_touchdown;
    const std::size_t f = ct.foot;
    if (seen[f] && ct.t_touchdown < last_lo[f]) return Status::kInvalidInput;  // overlaps its predecessor
    seen[f] = true;
    last_lo[f] = ct.t_liftoff;
  }
  if (!seen[0] || !seen[1]) return Status::kInvalidInput;
  return Status::kOk;
}

FootReference EvalFootReference(const ContactPlan& plan, int foot, double t) noexcept {
  const Contact* prev = nullptr;
  const Contact* next = nullptr;
  FootReference ref;
  for (int c = 0; c < plan.count; ++c) {
    const Contact& ct = plan.contact[static_cast<std::size_t>(c)];
    if (ct.foot != foot) continue;
    if (ct.t_touchdown <= t && t < ct.t_liftoff) {
      ref.stance = true;
      ref.p = ct.p_WS;
      ref.ground_z = ct.p_WS.z();
      ref.yaw = ct.yaw;
      return ref;
    }
    if (ct.t_liftoff <= t) prev = &ct;
    if (ct.t_touchdown > t && next == nullptr) next = &ct;
  }
  if (prev != nullptr && next != nullptr) {
    const double span = next->t_touchdown - prev->t_liftoff;
    const double s = span > 0.0 ? std::clamp((t - prev->t_liftoff) / span, 0.0, 1.0) : 1.0;
    ref.p = (1.0 - s) * prev->p_WS + s * next->p_WS;
    ref.ground_z = ref.p.z();
    ref.p.z() += plan.swing_height * std::sin(kPi * s);
    ref.yaw = next->yaw;
  } else {
    const Contact* only = next != nullptr ? next : prev;
    if (only != nullptr) {  // validated plans have at least one contact per foot
      ref.p = only->p_WS;
      ref.ground_z = only->p_WS.z();
      ref.yaw = only->yaw;
    }
  }
  return ref;
}

Status BuildSchedule(const ContactPlan& plan, double t0, const MpcConfig& config,
                     SrbdProblem::Params* params) noexcept {
  constexpr int kN = SrbdProblem::kN;
  const double dt = config.dt;
  const double mu = config.mu;
  SrbdProblem::Rays rays_S;
  rays_S << mu, mu, -mu, -mu,  //
      mu, -mu, mu, -mu,        //
      1, 1, 1, 1;
  bool any_stance = false;
  for (int k = 0; k <= kN; ++k) {
    const double tm = t0 + (k + 0.5) * dt;
    for (int i = 0; i < core::kNumFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const FootReference ref = EvalFootReference(plan, i, tm);
      params->stance_at[static_cast<std::size_t>(k)][ui] = ref.stance;
      if (k == kN) continue;
      SrbdProblem::IntervalParams& ip = params->interval[static_cast<std::size_t>(k)];
      ip.stance[ui] = ref.stance;
      any_stance = any_stance || ref.stance;
      const Eigen::Matrix3d Rz = Eigen::AngleAxisd(ref.yaw, Vec3::UnitZ()).toRotationMatrix();
      ip.ray_W[ui] = Rz * rays_S;
      for (int j = 0; j < core::kMpcPointsPerFoot; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        ip.offset_W[ui][uj] = Rz * config.point_offset_S[ui][uj];
      }
    }
  }
  if (!any_stance) return Status::kInfeasible;

  for (int k = 0; k <= kN; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    SrbdProblem::NodeParams& np = params->node[uk];
    const double t = t0 + k * dt;
    double ground = 0.0, s = 0.0, c = 0.0;
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    for (int i = 0; i < core::kNumFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const FootReference ref = EvalFootReference(plan, i, t);
      np.p_ref[ui] = ref.p;
      ground += ref.ground_z / core::kNumFeet;
      mid += ref.p.head<2>() / core::kNumFeet;
      s += std::sin(ref.yaw);
      c += std::cos(ref.yaw);
      const bool before = k > 0 && params->stance_at[uk - 1][ui];
      np.foot_fixed[ui] = k > 0 && (before || params->stance_at[uk][ui]);
    }
    np.com_z_ref = ground + config.com_height;
    np.com_xy_ref = mid;
    const double yaw = std::atan2(s, c);
    np.quat_ref = Eigen::Vector4d(0, 0, std::sin(0.5 * yaw), std::cos(0.5 * yaw));
  }
  return Status::kOk;
}

}  // namespace strider::mpc
