// SPDX-License-Identifier: MIT
// Shifted warm starts and cold guesses of the SRBD NLP.
#include "control/mpc/warm_start.hpp"

#include <algorithm>
#include <cmath>

namespace strider::mpc {

namespace {

using P = SrbdProblem;
constexpr int kN = P::kN;
constexpr int kFeet = core::kNumFeet;

// Node state at fractional node position tau of `x`; past the last node the CoM moves on with its last velocity
// and everything else holds.
void NodeAt(const std::vector<double>& x, double tau, double dt, double* out) {
  if (tau >= kN) {
    const double* xn = x.data() + P::X(kN);
    std::copy(xn, xn + P::kNx, out);
    for (int a = 0; a < 3; ++a) out[P::kR + a] += (tau - kN) * dt * xn[P::kV + a];
    return;
  }
  const int j = std::clamp(static_cast<int>(std::floor(tau)), 0, kN - 1);
  const double f = tau - j;
  const double* a = x.data() + P::X(j);
  const double* b = x.data() + P::X(j + 1);
  for (int c = 0; c < P::kNx; ++c) out[c] = (1.0 - f) * a[c] + f * b[c];
  // Quaternion: normalised lerp on the shorter arc.
  double dot = 0.0;
  for (int c = 0; c < 4; ++c) dot += a[P::kQ + c] * b[P::kQ + c];
  const double sb = dot < 0.0 ? -1.0 : 1.0;
  double n2 = 0.0;
  for (int c = 0; c < 4; ++c) {
    out[P::kQ + c] = (1.0 - f) * a[P::kQ + c] + f * sb * b[P::kQ + c];
    n2 += out[P::kQ + c] * out[P::kQ + c];
  }
  const double inv = n2 > 0.0 ? 1.0 / std::sqrt(n2) : 1.0;
  for (int c = 0; c < 4; ++c) out[P::kQ + c] *= inv;
}

}  // namespace

void Iterate::Resize() {
  x.assign(P::kNumVars, 0.0);
  z_l.assign(P::kNumVars, 0.0);
  z_u.assign(P::kNumVars, 0.0);
  lam.assign(P::kNumRows, 0.0);
}

void ShiftIterate(const Iterate& prev, double shift_nodes, double dt, Iterate* out) noexcept {
  const double s = std::max(0.0, shift_nodes);
  for (int k = 0; k <= kN; ++k) {
    NodeAt(prev.x, k + s, dt, out->x.data() + P::X(k));
    for (int c = 0; c < P::kNx; ++c) {
      out->z_l[static_cast<std::size_t>(P::X(k) + c)] = 0.0;  // node variables have no inequality bounds
      out->z_u[static_cast<std::size_t>(P::X(k) + c)] = 0.0;
    }
    if (k == kN) break;
    // New interval k = (1 - f) of old interval j + f of old interval j + 1: the time-weighted mean of the inputs
    // (and multipliers). With the nodes interpolated by the same weights, the linear rows (CoM position and velocity,
    // rdd affine in lambda) of a feasible previous solution stay exactly satisfied.
    const double tau = k + s;
    const int j = std::min(static_cast<int>(std::floor(tau)), kN - 1);
    const int j1 = std::min(j + 1, kN - 1);
    const double f = j1 > j ? tau - j : 0.0;
    out->stance[static_cast<std::size_t>(k)] =
        prev.stance[static_cast<std::size_t>(std::min(static_cast<int>(std::floor(tau + 0.5)), kN - 1))];
    for (int c = 0; c < P::kNu; ++c) {
      const auto d = static_cast<std::size_t>(P::U(k) + c);
      const auto a = static_cast<std::size_t>(P::U(j) + c);
      const auto b = static_cast<std::size_t>(P::U(j1) + c);
      out->x[d] = (1.0 - f) * prev.x[a] + f * prev.x[b];
      out->z_l[d] = (1.0 - f) * prev.z_l[a] + f * prev.z_l[b];
      out->z_u[d] = (1.0 - f) * prev.z_u[a] + f * prev.z_u[b];
    }
    for (int r = 0; r < P::kNx; ++r) {
      const auto d = static_cast<std::size_t>(P::kNx * k + r);
      out->lam[d] = (1.0 - f) * prev.lam[static_cast<std::size_t>(P::kNx * j + r)] +
                    f * prev.lam[static_cast<std::size_t>(P::kNx * j1 + r)];
    }
  }
}

void ColdIterate(const P::Params& params, const MpcConfig& config, Iterate* it) noexcept {
  std::fill(it->x.begin(), it->x.end(), 0.0);
  std::fill(it->z_l.begin(), it->z_l.end(), 0.0);
  std::fill(it->z_u.begin(), it->z_u.end(), 0.0);
  std::fill(it->lam.begin(), it->lam.end(), 0.0);
  for (auto& st : it->stance) st.fill(false);
  const auto& x0 = params.x0;
  const core::Vec3 r0(x0[P::kR], x0[P::kR + 1], x0[P::kR + 2]);
  const P::NodeParams& n0 = params.node[0];
  const core::Vec3 ref0(n0.com_xy_ref.x(), n0.com_xy_ref.y(), n0.com_z_ref);
  for (int k = 0; k <= kN; ++k) {
    double* xk = it->x.data() + P::X(k);
    const P::NodeParams& np = params.node[static_cast<std::size_t>(k)];
    const core::Vec3 ref(np.com_xy_ref.x(), np.com_xy_ref.y(), np.com_z_ref);
    const double blend = std::max(0.0, 1.0 - k / 4.0);
    const core::Vec3 r = ref + blend * (r0 - ref0);
    for (int a = 0; a < 3; ++a) xk[P::kR + a] = r[a];
    for (int c = 0; c < 4; ++c) xk[P::kQ + c] = x0[static_cast<std::size_t>(P::kQ + c)];
    if (k == kN) break;
    double* uk = it->x.data() + P::U(k);
    const P::IntervalParams& ip = params.interval[static_cast<std::size_t>(k)];
    const int n_stance = static_cast<int>(ip.stance[0]) + static_cast<int>(ip.stance[1]);
    const double share = n_stance > 0 ? config.mass * config.gravity / (n_stance * P::kLamPerFoot) : 0.0;
    for (int i = 0; i < kFeet; ++i)
      for (int l = 0; l < P::kLamPerFoot; ++l)
        uk[P::kLamPerFoot * i + l] = ip.stance[static_cast<std::size_t>(i)] ? share : 0.0;
  }
  for (int sl = 0; sl < P::kSlots; ++sl)
    for (int a = 0; a < 3; ++a)
      it->x[static_cast<std::size_t>(P::F(sl) + a)] = params.slot[static_cast<std::size_t>(sl)].value[a];
}

void AdaptIterate(const MpcConfig& config, double mu, P::Params* params, Iterate* it) noexcept {
  // Same rotation, same hemisphere as the iterate (the trajectory is continuous from node 0).
  double dot = 0.0;
  for (int c = 0; c < 4; ++c)
    dot += params->x0[static_cast<std::size_t>(P::kQ + c)] * it->x[static_cast<std::size_t>(P::kQ + c)];
  if (dot < 0.0)
    for (int c = 0; c < 4; ++c) params->x0[static_cast<std::size_t>(P::kQ + c)] *= -1.0;
  for (int c = 0; c < P::kNx; ++c) it->x[static_cast<std::size_t>(c)] = params->x0[static_cast<std::size_t>(c)];

  for (int k = 0; k < kN; ++k) {
    const P::IntervalParams& ip = params->interval[static_cast<std::size_t>(k)];
    std::array<bool, kFeet>& was = it->stance[static_cast<std::size_t>(k)];
    double* uk = it->x.data() + P::U(k);
    double* zl = it->z_l.data() + P::U(k);
    double* zu = it->z_u.data() + P::U(k);
    const int n_stance = static_cast<int>(ip.stance[0]) + static_cast<int>(ip.stance[1]);
    const double share = n_stance > 0 ? config.mass * config.gravity / (n_stance * P::kLamPerFoot) : 0.0;
    // Every ray has a unit normal component: the sum of the weights is the interval's normal force.
    double normal_before = 0.0;
    for (int l = 0; l < P::kNu; ++l) normal_before += uk[l];
    bool changed = false;
    for (int i = 0; i < kFeet; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int l0 = P::kLamPerFoot * i;
      changed = changed || ip.stance[ui] != was[ui];
      if (!ip.stance[ui]) {
        for (int l = 0; l < P::kLamPerFoot; ++l) uk[l0 + l] = zl[l0 + l] = zu[l0 + l] = 0.0;
        continue;
      }
      const bool seed = !was[ui];
      for (int l = 0; l < P::kLamPerFoot; ++l) {
        if (seed) uk[l0 + l] = share;
        uk[l0 + l] = std::max(uk[l0 + l], 1e-6 * share);
        if (seed || zl[l0 + l] <= 0.0) zl[l0 + l] = mu / uk[l0 + l];
        zu[l0 + l] = 0.0;
      }
    }
    was = ip.stance;
    // A contact that left or entered the schedule at this interval: the stance feet take over the interval's
    // normal force (keeps the vertical rows consistent instead of dropping or adding a foot's share).
    double normal_after = 0.0;
    for (int l = 0; l < P::kNu; ++l) normal_after += uk[l];
    if (changed && normal_before > 0.0 && normal_after > 0.0) {
      const double scale = std::clamp(normal_before / normal_after, 0.25, 4.0);
      for (int l = 0; l < P::kNu; ++l) {
        uk[l] *= scale;
        if (uk[l] > 0.0) zl[l] /= scale;  // keep lambda z_l (the complementarity) unchanged
      }
    }
  }
  for (int sl = 0; sl < P::kSlots; ++sl) {
    const P::SlotParams& sp = params->slot[static_cast<std::size_t>(sl)];
    double* f = it->x.data() + P::F(sl);
    if (!sp.used || sp.fixed)
      for (int a = 0; a < 3; ++a) f[a] = sp.used ? sp.value[a] : 0.0;
    for (int a = 0; a < 3; ++a) {
      it->z_l[static_cast<std::size_t>(P::F(sl) + a)] = 0.0;
      it->z_u[static_cast<std::size_t>(P::F(sl) + a)] = 0.0;
    }
  }
  for (int k = 0; k <= kN; ++k) {
    Eigen::Vector4d& qr = params->node[static_cast<std::size_t>(k)].quat_ref;
    double d = 0.0;
    for (int c = 0; c < 4; ++c) d += qr[c] * it->x[static_cast<std::size_t>(P::X(k) + P::kQ + c)];
    if (d < 0.0) qr = -qr;
  }
}

}  // namespace strider::mpc
