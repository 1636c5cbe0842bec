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

Status BuildSchedule(const ContactPlan& plan, const SrbdState& state, const MpcConfig& config,
                     SrbdProblem::Params* params) noexcept {
  using P = SrbdProblem;
  constexpr int kN = P::kN;
  const double t0 = state.t;
  const double dt = config.dt;
  const double mu = config.mu;
  P::Rays rays_S;
  rays_S << mu, mu, -mu, -mu,  //
      mu, -mu, mu, -mu,        //
      1, 1, 1, 1;
  for (auto& sl : params->slot) sl = P::SlotParams{};
  std::array<int, core::kNumFeet> used{};
  bool any_stance = false;
  for (int k = 0; k < kN; ++k) {
    const double tm = t0 + (k + 0.5) * dt;
    P::IntervalParams& ip = params->interval[static_cast<std::size_t>(k)];
    double s = 0.0, c = 0.0;
    for (int i = 0; i < core::kNumFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const FootReference ref = EvalFootReference(plan, i, tm);
      ip.stance[ui] = ref.stance;
      ip.slot[ui] = -1;
      s += std::sin(ref.yaw);
      c += std::cos(ref.yaw);
      const Eigen::Matrix3d Rz = Eigen::AngleAxisd(ref.yaw, Vec3::UnitZ()).toRotationMatrix();
      ip.ray_W[ui] = Rz * rays_S;
      for (int j = 0; j < core::kMpcPointsPerFoot; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        ip.offset_W[ui][uj] = Rz * config.point_offset_S[ui][uj];
      }
      if (!ref.stance) continue;
      any_stance = true;
      const int contact = core::StandingContact(plan, i, tm);
      // Slot of this contact: the foot's last slot if it is the same contact, else a new one.
      const int base = i * P::kSlotsPerFoot;
      if (used[ui] > 0 && params->slot[static_cast<std::size_t>(base + used[ui] - 1)].contact == contact) {
        ip.slot[ui] = base + used[ui] - 1;
        continue;
      }
      if (used[ui] == P::kSlotsPerFoot) return Status::kCapacityExceeded;
      const int sl = base + used[ui]++;
      P::SlotParams& sp = params->slot[static_cast<std::size_t>(sl)];
      const Contact& ct = plan.contact[static_cast<std::size_t>(contact)];
      sp.used = true;
      sp.contact = contact;
      sp.foot = i;
      sp.ref = ct.p_WS;
      sp.value = ct.p_WS;
      int nodes = 0;
      for (int n = 1; n <= kN; ++n) {
        const double tn = t0 + n * dt;
        nodes += (ct.t_touchdown <= tn && tn < ct.t_liftoff) ? 1 : 0;
      }
      sp.nodes = std::max(1, nodes);
      // The foothold may move less the sooner it is used: a swing foot cannot be redirected far late in its swing.
      const double to_touchdown = std::max(0.0, ct.t_touchdown - t0);
      sp.box = config.foothold_box_m > 0.0
                   ? std::min(config.foothold_box_m, config.foothold_box_min_m + config.foothold_reach_mps * to_touchdown)
                   : 0.0;
      if (ct.t_touchdown <= t0) {
        sp.fixed = true;
        sp.value = state.p_foot[ui];
      } else if (ct.t_touchdown < t0 + 0.5 * dt) {
        sp.fixed = true;
        sp.value = state.p_foot[ui] + (ct.t_touchdown - t0) * state.pd_foot[ui];
        sp.value.z() = ct.p_WS.z();
      }
      ip.slot[ui] = sl;
    }
    const double yaw = std::atan2(s, c);
    const Eigen::Matrix3d Rh = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
    ip.inertia_W = Rh * config.inertia_B * Rh.transpose();
    ip.inertia_W_inv = ip.inertia_W.inverse();
  }
  if (!any_stance) return Status::kInfeasible;

  for (int k = 0; k <= kN; ++k) {
    P::NodeParams& np = params->node[static_cast<std::size_t>(k)];
    const double t = t0 + k * dt;
    double ground = 0.0, s = 0.0, c = 0.0;
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    for (int i = 0; i < core::kNumFeet; ++i) {
      const FootReference ref = EvalFootReference(plan, i, t);
      ground += ref.ground_z / core::kNumFeet;
      mid += ref.p.head<2>() / core::kNumFeet;
      s += std::sin(ref.yaw);
      c += std::cos(ref.yaw);
    }
    np.com_z_ref = ground + config.com_height;
    np.com_xy_ref = mid;
    const double yaw = std::atan2(s, c);
    np.quat_ref = Eigen::Vector4d(0, 0, std::sin(0.5 * yaw), std::cos(0.5 * yaw));
  }
  return Status::kOk;
}

}  // namespace strider::mpc
