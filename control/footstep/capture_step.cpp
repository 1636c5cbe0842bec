// SPDX-License-Identifier: MIT
// Capture-point step adjustment (capture_step.hpp). Linear inverted pendulum on the stance foot: a DCM error e at
// time t is e * exp(omega * tau) at t + tau. Footstep j touching down at t_j takes a_j = clamp(e_j) of the error
// e_j it meets there; the error left, e_j - a_j, grows over the next step (duration T_j = t_{j+1} - t_j) while the
// footholds after j already moved by a_j: e_{j+1} = a_j + (e_j - a_j) * exp(omega * T_j).
#include "control/footstep/capture_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::footstep {

namespace {

constexpr double kEps = 1e-9;

// The first contact touching down after t (-1: none).
int NextTouchdown(double t, const core::ContactPlan& plan) noexcept {
  for (int j = 0; j < plan.count; ++j)
    if (plan.contact[static_cast<std::size_t>(j)].t_touchdown > t) return j;
  return -1;
}

// The foothold adjustment for the error e0 at t on `plan` as timed; plan->seq untouched.
CaptureResult Footholds(const CaptureParams& p, double t, const Eigen::Vector2d& e0, core::ContactPlan* plan) noexcept {
  CaptureResult out;
  const int j0 = NextTouchdown(t, *plan);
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
  return out;
}

// Every contact event (touchdown, liftoff) later than `after` comes `advance` earlier; false (plan then unusable)
// when that breaks a bound: an event at or before t, a swing shorter than min_swing_s, a swing under way past
// max_swing_phase, a double stance shorter than min_double_stance_s, or no foot on the ground.
bool Advance(const CaptureParams& p, double t, double after, double advance, core::ContactPlan* plan) noexcept {
  const int n = plan->count;
  for (int k = 0; k < n; ++k) {
    core::Contact& c = plan->contact[static_cast<std::size_t>(k)];
    for (double* e : {&c.t_touchdown, &c.t_liftoff}) {
      if (!std::isfinite(*e) || *e <= after + kEps) continue;
      *e -= advance;
      if (*e <= t + kEps) return false;
    }
  }
  for (int k = 0; k < n; ++k) {
    const core::Contact& c = plan->contact[static_cast<std::size_t>(k)];
    if (c.t_touchdown > t + kEps) {
      // The swing into contact k: from the same foot's previous contact.
      for (int j = k - 1; j >= 0; --j) {
        const core::Contact& q = plan->contact[static_cast<std::size_t>(j)];
        if (q.foot != c.foot) continue;
        const double swing = c.t_touchdown - q.t_liftoff;
        if (swing < p.min_swing_s - kEps) return false;
        if (q.t_liftoff <= t && (t - q.t_liftoff) / swing > p.max_swing_phase) return false;
        break;
      }
    }
    if (std::isfinite(c.t_liftoff) && c.t_liftoff > t + kEps) {
      // The other foot holds the robot from before the liftoff (a double stance) until after it.
      bool held = false;
      for (int j = 0; j < n && !held; ++j) {
        const core::Contact& o = plan->contact[static_cast<std::size_t>(j)];
        if (o.foot == c.foot || o.t_touchdown > c.t_liftoff || o.t_liftoff <= c.t_liftoff) continue;
        held = c.t_liftoff - o.t_touchdown >= p.min_double_stance_s - kEps;
      }
      if (!held) return false;
    }
  }
  return true;
}

}  // namespace

CaptureResult AdjustForCapture(const CaptureParams& p, double t, const Eigen::Vector2d& dxi,
                               core::ContactPlan* plan) noexcept {
  CaptureResult out;
  if (plan == nullptr || !dxi.allFinite() || !std::isfinite(t) || !(p.omega > 0.0)) return out;
  const double n = dxi.norm();
  if (!(n > p.deadband_m)) return out;
  const Eigen::Vector2d e0 = dxi * ((n - p.deadband_m) / n) * p.gain;
  core::ContactPlan best = *plan;
  out = Footholds(p, t, e0, &best);
  if (out.adjusted == 0) return out;
  const int j0 = NextTouchdown(t, *plan);
  if (p.max_advance_nodes > 0 && p.node_s > 0.0 && out.residual.norm() > p.min_gain_m) {
    // Events at or before `after` stay: a touchdown inside min_lead_s lands as planned.
    const double t0 = plan->contact[static_cast<std::size_t>(j0)].t_touchdown;
    const double after = t0 - t < p.min_lead_s ? t0 : t;
    core::ContactPlan timed{};
    core::ContactPlan cand{};
    CaptureResult timed_out;
    for (int k = 1; k <= p.max_advance_nodes; ++k) {
      cand = *plan;
      if (!Advance(p, t, after, k * p.node_s, &cand)) break;  // every bound only tightens with the advance
      CaptureResult r = Footholds(p, t, e0, &cand);
      if (r.adjusted == 0) continue;
      if (timed_out.adjusted == 0 || r.residual.norm() < timed_out.residual.norm()) {
        r.advance_s = k * p.node_s;
        timed_out = r;
        timed = cand;
      }
    }
    if (timed_out.adjusted > 0 && timed_out.residual.norm() <= out.residual.norm() - p.min_gain_m) {
      out = timed_out;
      best = timed;
    }
  }
  const std::uint32_t seq = plan->seq;
  *plan = best;
  plan->seq = seq + 1;
  return out;
}

namespace {

// Sole frame of contact c: x along its heading, y away from the other foot (outward).
Eigen::Matrix2d SoleAxes(const core::Contact& c) noexcept {
  const double cy = std::cos(c.yaw), sy = std::sin(c.yaw), side = c.foot == core::kLeft ? 1.0 : -1.0;
  Eigen::Matrix2d R;
  R << cy, -side * sy, sy, side * cy;  // columns: forward, outward
  return R;
}

// The pendulum's growth over tau seconds, exp(omega max(tau, 0)).
double Growth(const CaptureParams& p, double tau) noexcept { return std::exp(p.omega * std::max(tau, 0.0)); }

// The pendulum on a support centred at `ps` with axes R over a span of growth g (Growth), the centre of pressure
// within the cop range of that centre chosen (per axis) so that the DCM ends nearest `target` (a point of W).
Eigen::Vector2d BestDcm(const CaptureParams& p, const Eigen::Vector2d& ps, const Eigen::Matrix2d& R,
                        const Eigen::Vector2d& xi, double g, const Eigen::Vector2d& target) noexcept {
  const Eigen::Vector2d passive = R.transpose() * ((xi - ps) * g);  // CoP at the centre
  const Eigen::Vector2d want = R.transpose() * (target - ps);
  // The CoP at u moves the end DCM by -u (g - 1): reachable end points passive - u (g - 1), |u_i| <= cop_i.
  const Eigen::Vector2d span = Eigen::Vector2d(p.cop_x_m, p.cop_y_m) * (g - 1.0);
  Eigen::Vector2d best;
  for (int i = 0; i < 2; ++i) best[i] = std::clamp(want[i], passive[i] - span[i], passive[i] + span[i]);
  return ps + R * best;
}

// Double stance on soles a and b until the liftoff of a: the centre of pressure anywhere on the segment between the
// soles (sampled) within the cop range; the DCM ends nearest `target`.
Eigen::Vector2d BestDcmDouble(const CaptureParams& p, const core::Contact& a, const core::Contact& b,
                              const Eigen::Vector2d& xi, double tau, const Eigen::Vector2d& target) noexcept {
  constexpr int kSamples = 8;
  const Eigen::Matrix2d R = SoleAxes(b);
  const double g = Growth(p, tau);  // the same span for every sample
  Eigen::Vector2d best = xi;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    const Eigen::Vector2d c = (1.0 - s) * a.p_WS.head<2>() + s * b.p_WS.head<2>();
    const Eigen::Vector2d e = BestDcm(p, c, R, xi, g, target);
    const double d = (e - target).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = e;
    }
  }
  return best;
}

}  // namespace

namespace {

// The DCM viability check of contact `contact` (the plan's next touchdown), as AdjustForViability describes it: the
// foothold shift that puts the predicted DCM on the box edge (clamped into reach), and how far outside the box the
// DCM stays with the shifted foothold on the sole's outer side (away from the other foot) [m]. contact -1: nothing to
// check (no next touchdown, too close to it, no stance sole).
struct ViabilityCheck {
  int contact = -1;
  Eigen::Vector2d foothold = Eigen::Vector2d::Zero();  // the moved foothold
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();     // foothold - its former position
  double residual_outward = 0.0;  // how far beyond the box's outer side the DCM stays [m]
};

ViabilityCheck CheckViability(const CaptureParams& p, double t, const Eigen::Vector2d& xi,
                              const core::ContactPlan& plan) noexcept {
  ViabilityCheck out;
  const int j = NextTouchdown(t, plan);
  if (j < 1) return out;
  // The sole carrying the robot until contact j lands: the other foot's standing contact.
  const std::uint8_t swing_foot = plan.contact[static_cast<std::size_t>(j)].foot;
  const int s0 = core::StandingContact(plan, swing_foot == core::kLeft ? core::kRight : core::kLeft, t, kEps);
  if (s0 < 0) return out;
  const core::Contact* stance = &plan.contact[static_cast<std::size_t>(s0)];
  core::Contact c = plan.contact[static_cast<std::size_t>(j)];
  // A swing this close to touchdown lands as planned; the pendulum's prediction through it and the double stance
  // after it is too weak to act on (it lies outside the box in the undisturbed walk).
  if (c.t_touchdown - t < p.min_lead_s) return out;
  double t_from = t;
  Eigen::Vector2d dcm = xi;
  const int f0 = core::StandingContact(plan, swing_foot, t, kEps);
  if (f0 >= 0) {
    // Double stance: until the swing foot lifts off, the centre of pressure may lie anywhere between the soles.
    const core::Contact& a = plan.contact[static_cast<std::size_t>(f0)];
    if (!std::isfinite(a.t_liftoff)) return out;
    dcm = BestDcmDouble(p, a, *stance, dcm, a.t_liftoff - t, stance->p_WS.head<2>());
    t_from = a.t_liftoff;
  }
  if (c.t_touchdown <= t_from) return out;
  out.contact = j;
  const Eigen::Vector2d pc = c.p_WS.head<2>();
  const Eigen::Vector2d at =
      BestDcm(p, stance->p_WS.head<2>(), SoleAxes(*stance), dcm, Growth(p, c.t_touchdown - t_from), pc);
  const Eigen::Matrix2d R = SoleAxes(c);
  const Eigen::Vector2d d = R.transpose() * (at - pc);  // forward, outward
  const Eigen::Vector2d lo(-p.viability_back_m, -p.viability_inside_m), hi(p.viability_front_m, p.viability_outside_m);
  const Eigen::Vector2d inside = d.cwiseMax(lo).cwiseMin(hi);
  if ((inside - d).squaredNorm() <= 0.0) return out;
  // The sole moves so that `at` is on the box edge: pc + R (d - inside).
  c.p_WS.head<2>() = pc + R * (d - inside);
  const double yaw = c.yaw;
  (void)ClampToReach(p.reach, plan.contact[static_cast<std::size_t>(j - 1)], &c);
  c.yaw = yaw;
  out.foothold = c.p_WS.head<2>();
  out.shift = out.foothold - pc;
  const Eigen::Vector2d d_moved = R.transpose() * (at - c.p_WS.head<2>());
  out.residual_outward = std::max(d_moved.y() - hi.y(), 0.0);
  return out;
}

// Puts the checked contact on its moved foothold and moves every contact after it by the same shift.
void Apply(const ViabilityCheck& v, core::ContactPlan* plan) noexcept {
  plan->contact[static_cast<std::size_t>(v.contact)].p_WS.head<2>() = v.foothold;
  for (int k = v.contact + 1; k < plan->count; ++k) plan->contact[static_cast<std::size_t>(k)].p_WS.head<2>() += v.shift;
}

}  // namespace

ViabilityResult AdjustForViability(const CaptureParams& p, double t, const Eigen::Vector2d& xi,
                                   core::ContactPlan* plan) noexcept {
  ViabilityResult out;
  if (plan == nullptr || !p.viability || !xi.allFinite() || !std::isfinite(t) || !(p.omega > 0.0)) return out;
  const ViabilityCheck v = CheckViability(p, t, xi, *plan);
  if (v.contact < 0 || v.shift.squaredNorm() <= 0.0) return out;
  out.contact = v.contact;
  out.shift = v.shift;
  Apply(v, plan);
  ++plan->seq;
  return out;
}

ViabilityResult AdjustTimingForViability(const CaptureParams& params, double t, const Eigen::Vector2d& xi,
                                         core::ContactPlan* plan) noexcept {
  CaptureParams p = params;  // the timing check's box and centre-of-pressure range
  p.viability_outside_m = params.timing_outside_m;
  p.cop_y_m = params.timing_cop_y_m;
  ViabilityResult out;
  if (plan == nullptr || !xi.allFinite() || !std::isfinite(t) || !(p.omega > 0.0) || p.max_advance_nodes < 1 ||
      !(p.node_s > 0.0))
    return out;
  const ViabilityCheck v0 = CheckViability(p, t, xi, *plan);
  if (v0.contact < 0 || !(v0.residual_outward > p.min_gain_m)) return out;
  core::ContactPlan cand{};
  core::ContactPlan best{};
  ViabilityCheck vb;
  int best_k = 0;
  for (int k = 1; k <= p.max_advance_nodes; ++k) {
    cand = *plan;
    if (!Advance(p, t, t, k * p.node_s, &cand)) break;  // every bound only tightens with the advance
    const ViabilityCheck v = CheckViability(p, t, xi, cand);
    if (v.contact != v0.contact) break;  // the touchdown came inside min_lead_s
    if (best_k == 0 || v.residual_outward < vb.residual_outward) {
      best_k = k;
      vb = v;
      best = cand;
    }
  }
  if (best_k == 0 || !(vb.residual_outward <= v0.residual_outward - p.min_gain_m)) return out;
  const std::uint32_t seq = plan->seq;
  *plan = best;  // the advanced timing
  if (vb.shift.squaredNorm() > 0.0) Apply(vb, plan);
  plan->seq = seq + 1;
  out.contact = vb.contact;
  out.shift = vb.shift;
  out.advance_s = best_k * p.node_s;
  return out;
}

Eigen::Vector2d AdjustForLateralMargin(const CaptureParams& p, const PredictedDcm* pred, int n,
                                       core::ContactPlan* plan) noexcept {
  const Eigen::Vector2d none = Eigen::Vector2d::Zero();
  if (plan == nullptr || pred == nullptr || !p.lateral_margin) return none;
  for (int k = 0; k < n; ++k) {
    const PredictedDcm& d = pred[k];
    if (d.contact < 1 || d.contact >= plan->count || !d.xi.allFinite()) continue;
    core::Contact& c = plan->contact[static_cast<std::size_t>(d.contact)];
    if (std::fabs(c.t_touchdown - d.t_touchdown) > kEps) continue;
    const Eigen::Vector2d outward = SoleAxes(c).col(1);  // away from the other foot
    const double out = outward.dot(d.xi - c.p_WS.head<2>());  // > 0: the DCM outside the foot
    if (!(out > p.lateral_trigger_m)) continue;
    const Eigen::Vector2d before = c.p_WS.head<2>();
    c.p_WS.head<2>() = before + (out + p.lateral_margin_m) * outward;
    const double yaw = c.yaw;
    (void)ClampToReach(p.reach, plan->contact[static_cast<std::size_t>(d.contact - 1)], &c);
    c.yaw = yaw;
    const Eigen::Vector2d a = c.p_WS.head<2>() - before;
    for (int j = d.contact + 1; j < plan->count; ++j) plan->contact[static_cast<std::size_t>(j)].p_WS.head<2>() += a;
    if (a.squaredNorm() > 0.0) ++plan->seq;
    return a;
  }
  return none;
}

}  // namespace strider::footstep
