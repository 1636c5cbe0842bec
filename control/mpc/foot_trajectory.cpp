// SPDX-License-Identifier: MIT
// Analytic sole trajectories between the MPC's footholds.
#include "control/mpc/foot_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace strider::mpc {

using core::Contact;
using core::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Minimum-jerk blend and its derivatives in s.
void MinJerk(double s, double* m, double* dm, double* ddm) {
  const double s2 = s * s, s3 = s2 * s;
  *m = s3 * (10.0 - 15.0 * s + 6.0 * s2);
  *dm = 30.0 * s2 * (1.0 - s) * (1.0 - s);
  *ddm = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
}

// Nominal swing from A (t_a) to F (t_b) at t; derivatives in time.
FootState Nominal(const Vec3& a, const Vec3& f, double t_a, double t_b, double h, double t) {
  const double T = std::max(t_b - t_a, 1e-6);
  const double s = std::clamp((t - t_a) / T, 0.0, 1.0);
  double m, dm, ddm;
  MinJerk(s, &m, &dm, &ddm);
  FootState out;
  out.p = a + m * (f - a);
  out.pd = (dm / T) * (f - a);
  out.pdd = (ddm / (T * T)) * (f - a);
  out.p.z() += h * std::sin(kPi * s);
  out.pd.z() += h * kPi / T * std::cos(kPi * s);
  out.pdd.z() += -h * kPi * kPi / (T * T) * std::sin(kPi * s);
  return out;
}

}  // namespace

void FootTrajectory::Setup(const core::ContactPlan* plan, const SrbdState& measured,
                           const std::array<Vec3, core::kMaxContacts>& foothold) noexcept {
  plan_ = plan;
  s0_ = measured;
  foothold_ = foothold;
}

FootState FootTrajectory::Eval(int foot, double t) const noexcept {
  const auto uf = static_cast<std::size_t>(foot);
  int prev = -1, next = -1;
  for (int c = 0; c < plan_->count; ++c) {
    const Contact& ct = plan_->contact[static_cast<std::size_t>(c)];
    if (ct.foot != foot) continue;
    if (ct.t_touchdown <= t && t < ct.t_liftoff) {
      FootState st;
      st.p = foothold_[static_cast<std::size_t>(c)];
      st.stance = true;
      return st;
    }
    if (ct.t_liftoff <= t) prev = c;
    if (ct.t_touchdown > t && next < 0) next = c;
  }
  FootState st;
  if (next < 0) {  // after the foot's last contact: hold
    st.p = prev >= 0 ? foothold_[static_cast<std::size_t>(prev)] : s0_.p_foot[uf];
    return st;
  }
  const Contact& nx = plan_->contact[static_cast<std::size_t>(next)];
  const Vec3& f = foothold_[static_cast<std::size_t>(next)];
  const double t0 = s0_.t;
  Vec3 a = s0_.p_foot[uf];
  double t_a = std::min(t0, nx.t_touchdown);
  if (prev >= 0) {
    a = foothold_[static_cast<std::size_t>(prev)];
    t_a = plan_->contact[static_cast<std::size_t>(prev)].t_liftoff;
  }
  const double t_b = nx.t_touchdown;
  st = Nominal(a, f, t_a, t_b, plan_->swing_height, t);
  if (t_a < t0 && t >= t0 && t_b > t0) {
    // Swing under way: start from the measured state. H0 = 1 - m, H1 = s - 6s^3 + 8s^4 - 3s^5 (quintic Hermite).
    const FootState n0 = Nominal(a, f, t_a, t_b, plan_->swing_height, t0);
    const Vec3 e0 = s0_.p_foot[uf] - n0.p;
    const Vec3 e1 = s0_.pd_foot[uf] - n0.pd;
    const double T = t_b - t0;
    const double s = std::clamp((t - t0) / T, 0.0, 1.0);
    double m, dm, ddm;
    MinJerk(s, &m, &dm, &ddm);
    const double s2 = s * s, s3 = s2 * s;
    const double h1 = s - 6 * s3 + 8 * s3 * s - 3 * s3 * s2;
    const double dh1 = 1 - 18 * s2 + 32 * s3 - 15 * s2 * s2;
    const double ddh1 = -36 * s + 96 * s2 - 60 * s3;
    st.p += (1.0 - m) * e0 + T * h1 * e1;
    st.pd += (-dm / T) * e0 + dh1 * e1;
    st.pdd += (-ddm / (T * T)) * e0 + (ddh1 / T) * e1;
  }
  return st;
}

}  // namespace strider::mpc
