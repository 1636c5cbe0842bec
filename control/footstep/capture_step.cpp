// SPDX-License-Identifier: MIT
// Capture-point step adjustment (capture_step.hpp). Linear inverted pendulum on the stance foot: a DCM error e at
// time t is e * exp(omega * tau) at t + tau. Footstep j touching down at t_j takes a_j = clamp(e_j) of the error
// e_j it meets there; the error left, e_j - a_j, grows over the next step (duration T_j = t_{j+1} - t_j) while the
// footholds after j already moved by a_j: e_{j+1} = a_j + (e_j - a_j) * exp(omega * T_j).
#include "control/footstep/capture_step.hpp"

#include <cmath>

namespace strider::footstep {

CaptureResult AdjustForCapture(const CaptureParams& p, double t, const Eigen::Vector2d& dxi,
                               core::ContactPlan* plan) noexcept {
  CaptureResult out;
  if (plan == nullptr || !dxi.allFinite() || !std::isfinite(t) || !(p.omega > 0.0)) return out;
  const double n = dxi.norm();
  if (!(n > p.deadband_m)) return out;
  const Eigen::Vector2d e0 = dxi * ((n - p.deadband_m) / n) * p.gain;
  // First contact that touches down after t; the adjustable ones start min_lead_s later.
  int j0 = -1;
  for (int j = 0; j < plan->count; ++j)
    if (plan->contact[static_cast<std::size_t>(j)].t_touchdown > t) {
      j0 = j;
      break;
    }
  if (j0 < 1) return out;
  Eigen::Vector2d e = e0 * std::exp(p.omega * (plan->contact[static_cast<std::size_t>(j0)].t_touchdown - t));
  Eigen::Vector2d moved = Eigen::Vector2d::Zero();  // shift of the footholds after the last adjusted one
  int j = j0;
  if (plan->contact[static_cast<std::size_t>(j0)].t_touchdown - t < p.min_lead_s) {
    // The swing under way lands as planned; its error grows over the next step.
    if (j0 + 1 >= plan->count) return out;
    const double T = plan->contact[static_cast<std::size_t>(j0 + 1)].t_touchdown -
                     plan->contact[static_cast<std::size_t>(j0)].t_touchdown;
    e *= std::exp(p.omega * T);
    j = j0 + 1;
  }
  for (int k = 0; k < p.max_steps && j < plan->count; ++k, ++j) {
    core::Contact& c = plan->contact[static_cast<std::size_t>(j)];
    const core::Contact& prev = plan->contact[static_cast<std::size_t>(j - 1)];
    const Eigen::Vector2d before = c.p_WS.head<2>();
    c.p_WS.head<2>() = before + e;
    const double yaw = c.yaw;
    (void)ClampToReach(p.reach, prev, &c);
    c.yaw = yaw;  // only the position moves (a clamp of the heading alone changes nothing the pendulum sees)
    const Eigen::Vector2d a = c.p_WS.head<2>() - before;
    if (out.adjusted == 0) out.first_shift = a;
    ++out.adjusted;
    moved = a;
    out.residual = e - a;
    if (j + 1 < plan->count) {
      const double T = plan->contact[static_cast<std::size_t>(j + 1)].t_touchdown - c.t_touchdown;
      e = a + (e - a) * std::exp(p.omega * T);
    }
  }
  for (; j < plan->count; ++j) plan->contact[static_cast<std::size_t>(j)].p_WS.head<2>() += moved;
  if (out.adjusted > 0) ++plan->seq;
  return out;
}

}  // namespace strider::footstep
