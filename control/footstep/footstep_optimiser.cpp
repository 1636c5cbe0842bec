// SPDX-License-Identifier: MIT
// The footstep optimiser: its formulation, config validation, the solver, and its explicit instantiations.
// ---------------------------------------------------------------------------------------------------------------
// Problem (paper eq. 1-3: f(C) = sum_k e_k^T Omega_k e_k, C* = argmin f; here cost = 1/2 sum |e_k|^2 with the
// weights folded into the residuals, Ceres' convention).
//
// Variables. Only the horizontal positions (x, y) of the free contacts: contact j is free when j >= 2 and
// t_touchdown > t_now + freeze_margin_s (0.25 s: a foot that lands within 0.25 s, or is on the ground, is not moved).
// The plan is sorted by touchdown, so the free contacts are a suffix. Count, feet, yaw and timing are fixed (C* has
// the size of C; the paper does not adapt timing). 2 unknowns per free contact.
//
// Contact height (eq. 7) by construction: every contact keeps the z of its input (its support plane; frame S has z
// along the surface normal), so the height residual is exactly 0. The issue measured that a squared height term
// loses against the collision term (feet 2-15 cm under the ground); optimising only the in-plane coordinates makes
// that impossible. FootstepResult::max_height_error_m reports it (always 0; tested on a raised plane).
//
// Relative distance (eq. 4-5). d = R_i^T (c_{i+1} - c_i) for each consecutive pair, in the frame of the earlier
// contact i (positions on the support plane, so x and y). Eq. 4 as printed, e = exp(-S(d - d_min)) +
// exp(S(d - d_max)), is non-zero with zero slope in the middle of the interval: LM stalls on it (issue: Ceres stopped
// at cost 9.26 against 6.72), and the fix, exp(S(d - d_max)) - exp(-S(d - d_min)) (same cost up to a
// constant), still pulls every pair toward the middle of its interval, so without obstacles the nominal plan would
// move. We read eq. 4 as what it describes, a two-sided exponential barrier, and make it a dead zone:
//     e_a = phi(d_a - hi_a)   if d_a > hi_a,     e_a = -phi(lo_a - d_a)   if d_a < lo_a,     0 otherwise,
//     phi(v) = (exp(S v) - 1) / (S sigma_rd)    (continued linearly beyond v = 2 m so it never overflows),
// with [lo, hi] the bounds shrunk by rd_margin_m. phi grows like exp(S * violation) (the paper's shape), starts with
// slope 1/sigma_rd at the bound and is exactly 0 inside, so a plan inside its bounds is not pulled anywhere. y is
// mirrored for left/right: after a right foot the (left) foot is at y in [y_min, y_max], after a left foot at
// y in [-y_max, -y_min].
//
// Collision (eq. 6) with exponent n = 1: e = (d_act - d) / sigma_c when d < d_act = d_th + collision_margin_m, else
// 0. n = 1 is a hinge whose squared cost is quadratic in the penetration, so the step model below is exact for it
// in the distance and has a non-zero slope right at the threshold; with n = 2 (muvt) the slope vanishes there and LM
// converges only linearly onto the boundary. d is the whole-body distance below; one residual per (free contact,
// obstacle, robot primitive), so every part of the footprint pushes at once.
//
// Prior (not in the paper), toward the input positions in each contact's frame: e = (t.(c - c_ref) / sigma_along,
// n.(c - c_ref) / sigma_across). Without it the cost is flat wherever no barrier is active (degenerate normal
// equations away from obstacles); with the dead zones, "no obstacle -> nominal unchanged" holds exactly (cost 0 at
// the input, checked first). Anisotropic because side-stepping should be preferred over changing the step length
// (the gait's progress, which the MPC timing assumes): with an isotropic prior the optimum around a sphere placed a
// right foot 0.15 m behind the left one, and the flat, curved valley along the obstacle cost 12-30 iterations;
// with these values it takes 4-12 and the loose and tight optima coincide.
//
// Constants (FootstepConfig defaults) and why:
//   S = 10 /m (paper). sigma_rd = 1 mm: stiffness 1e6 /m^2, 100x the collision's, so the kinematic bounds win a
//   conflict (the plan is then reported unsafe rather than kinematically impossible). rd_margin_m = 1 cm.
//   Bounds from DRACO3's reach (FACTS.md §3, §6): hip pitch axes 0.19 m apart and 0.683 m above the soles at the
//   nominal stance, leg (hip to sole) 0.772 m, used to 95 % = 0.733 m.
//     y_min = 0.12 m: the foot is 0.10 m wide, plus 2 cm so the soles never touch (the hip adducts 15 deg, so the leg
//       does not prevent crossing: the inner bound is self-collision).
//     y_max = 0.45 m: 0.19 m between the hips + 0.13 m abduction offset per leg with the pelvis in the middle:
//       atan(0.13 / 0.683) = 10.8 deg (hip_aa allows 45 deg outward), leg length sqrt(0.683^2 + 0.13^2) = 0.695 m.
//       That is reach. The walking controller (firmware DefaultParams) narrows it to 0.35 m for balance: with
//       0.15 s of double stance and line-contact feet the CoM cannot follow a 0.4 m-wide step, the MPC runs into
//       its iteration cap and the robot falls in the single stance after it. Measured on the obstacle campaign
//       (firmware/campaigns/obstacles.yaml, runs 0-49, strider-sim --campaign ... --config with
//       planner.rd_y_max_m): 0.30 -> 34/50 successes, 0.35 -> 36, 0.40 -> 31, 0.45 -> 28; on 50 held-out runs
//       (campaign seed 2) 0.45 -> 20/50, 0.35 -> 37/50.
//     x_max = 0.40 m, x_min = -0.25 m: at the corner (0.40, 0.45) each leg reaches (0.20, 0.13) from its hip, length
//       sqrt(0.683^2 + 0.20^2 + 0.13^2) = 0.723 m < 0.733 m; backward steps are shorter because hip_fe extends only
//       30 deg. Lateral drift per pair of steps is y_max - y_min: 0.33 m here, 0.23 m in the walking controller (muvt's
//       [0.15, 0.25] allowed 0.05 m per step, DESIGN §8); the 0.5-0.8 m whole-body detour around a 0.3 m sphere
//       takes 2-3 pairs of steps here, 3-4 pairs (4.5-6 s, within the 16-contact horizon) in the controller;
//       forward steps may shorten, down to -0.25 m.
//   d_th = 0.2 m (paper). collision_margin_m = 1 cm, sigma_c = 1 cm (muvt's S = 0.01 m): stiffness 1e4 /m^2 against
//   the prior's 44 /m^2 (along) and 4 /m^2 (across), so the equilibrium penetration of the margin is below 1 mm and
//   d >= d_th holds at the optimum.
//   sigma_along = 0.15 m, sigma_across = 0.5 m: shortening a step by 0.1 m costs as much as a 0.33 m side-step.
//
// Beyond the paper (each on by default, each switchable for the tests that show it matters):
//   * Moving obstacles (predict_motion): for contact j the obstacle's centre is predicted with constant velocity
//     over the step's interval [t_a, t_b] = [swing start of j (liftoff of j-2), liftoff of j], clamped to
//     [t_now, t_now + prediction_horizon_s]; its horizontal core is swept along that segment (a sphere or cylinder
//     centre becomes a segment, a box a hexagon), so d is the distance at closest approach over the interval (the
//     robot's footprint taken as present for the whole interval: conservative, exact and differentiable).
//   * Whole-body clearance (whole_body): d is the distance from the obstacle to the step's footprint, four vertical
//     columns over capsules (BodyModel): the landing foot and its leg, the swing path from the foot's previous
//     contact, the legs and pelvis on the segment between the stance foot and the new contact, and the torso and
//     arms as a disk over the midpoint of the feet. Without it d is the distance from the contact point (the paper).
//   * Shapes: sphere, vertical cylinder and box (axes of W), up to MaxObstacles at once, exact signed distances.
//   * Side choice (side_choice): a local solver started from a plan through an obstacle splits the feet around it
//     (tested: unsafe). For obstacles that block the initial guess and have no side yet, an initial guess is built
//     for each side (blocked contacts shifted clear of the obstacle, lateral offsets propagated along the chain
//     within the bounds); the guess with the lower cost is solved (ties go left), the other one only if that plan
//     is unsafe. The side is remembered per obstacle id while the obstacle persists (it does not flip when the
//     obstacle drifts) and re-evaluated only if the remembered side gives an unsafe plan.
//   * Warm start (warm_start): a solve of the same nominal plan (same seq and count) starts from the previous
//     solution, and contacts that became fixed since keep the position the previous solution sent them to.
//
// Solver: Levenberg-Marquardt with Ceres' trust-region rules (damping lambda = 1/radius on diag(H) clamped to
// [1e-6, 1e32], step quality rho = actual / predicted decrease, accept rho > 1e-3, Nielsen's radius update),
// analytic Jacobians. What differs from textbook LM is the step model. Plain Gauss-Newton linearises every residual,
// so a dead zone that is inactive at x is invisible to the model: the step runs into it and is rejected, and LM
// creeps along the boundary of the active set (measured here: 30-60 iterations, most rejected, on the paper's
// scene; Ceres' LM on the same residuals stalls the same way, see the Ceres test). Our model keeps the dead zones:
//     m(s) = 1/2 |prior(x+s)|^2 + lambda/2 s^T D s + 1/2 sum_k max(0, r_k + J_k s)^2,
// where each barrier and collision residual within lookahead_m of its bound is a one-sided row r_k + J_k s
// (Gauss-Newton of the barrier where it is active, its tangent at the bound where it is not, the linearised
// distance for collisions). m is convex and piecewise quadratic; a few semismooth Newton steps with an exact line
// search over its breakpoints minimise it, with no distance evaluation inside. Each residual couples contacts
// j-2..j, so the Hessian is block-pentadiagonal in 2 x 2 blocks (block-tridiagonal in pairs of contacts) and is
// factored by a block Cholesky in O(number of contacts).
// Stopping rule (Ceres' rule; the Ceres reference gets the same values): max |J^T e| <= gradient_tolerance (1e-8),
// |step| <= parameter_tolerance (|x| + tol) (1e-8), relative cost decrease of a step <= function_tolerance (3e-4),
// or max_iterations (30) steps, accepted and rejected. With 3e-4 every contact ends within 5 mm of the optimum
// reached with 1e-12 (measured over the test scenes); at most 30 x (1 distance evaluation + 6 semismooth steps).
// ---------------------------------------------------------------------------------------------------------------
#include "control/footstep/footstep_optimiser.hpp"

#include <cmath>

namespace strider::footstep {
namespace {

bool Pos(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNeg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

bool ValidateConfig(const FootstepConfig& c) noexcept {
  if (!std::isfinite(c.rd_x_min_m) || !std::isfinite(c.rd_x_max_m)) return false;
  if (!NonNeg(c.rd_y_min_m) || !Pos(c.rd_y_max_m)) return false;
  if (!NonNeg(c.rd_margin_m)) return false;
  // The margin-shrunk intervals must stay non-empty.
  if (!(c.rd_x_max_m - c.rd_x_min_m > 2.0 * c.rd_margin_m)) return false;
  if (!(c.rd_y_max_m - c.rd_y_min_m > 2.0 * c.rd_margin_m)) return false;
  if (!Pos(c.rd_sharpness_per_m) || c.rd_sharpness_per_m > 1000.0 || !Pos(c.rd_sigma_m)) return false;
  if (!NonNeg(c.d_th_m) || !NonNeg(c.collision_margin_m) || !Pos(c.collision_sigma_m)) return false;
  if (!Pos(c.prior_sigma_along_m) || !Pos(c.prior_sigma_across_m)) return false;
  const BodyModel& b = c.body;
  if (!NonNeg(b.foot_half_length_m) || !NonNeg(b.foot_radius_m) || !NonNeg(b.swing_radius_m) ||
      !NonNeg(b.leg_height_m) || !NonNeg(b.body_radius_m) || !NonNeg(b.upper_radius_m) ||
      !NonNeg(b.upper_z_lo_m) || !(b.upper_z_hi_m >= b.upper_z_lo_m) || !std::isfinite(b.upper_z_hi_m))
    return false;
  if (!NonNeg(c.prediction_horizon_s) || !NonNeg(c.freeze_margin_s)) return false;
  if (c.max_iterations < 1 || c.max_iterations > 1000) return false;
  if (!NonNeg(c.function_tolerance) || !NonNeg(c.gradient_tolerance) || !NonNeg(c.parameter_tolerance)) return false;
  if (!Pos(c.initial_trust_radius)) return false;
  if (!NonNeg(c.lookahead_m)) return false;
  if (c.max_inner_iterations < 1 || c.max_inner_iterations > 100) return false;
  return true;
}

template <int MC, int MO>
core::Status FootstepOptimiser<MC, MO>::Init(const FootstepConfig& config) noexcept {
  initialised_ = false;
  if (!ValidateConfig(config)) return core::Status::kInvalidInput;
  cfg_ = config;
  Reset();
  initialised_ = true;
  return core::Status::kOk;
}

template <int MC, int MO>
void FootstepOptimiser<MC, MO>::Reset() noexcept {
  warm_valid_ = false;
  warm_count_ = 0;
  for (auto& s : sides_) s = SideMemory{};
}

template <int MC, int MO>
int FootstepOptimiser<MC, MO>::remembered_side(std::uint8_t id) const noexcept {
  for (const auto& s : sides_)
    if (s.used && s.id == id) return s.side;
  return 0;
}

template <int MC, int MO>
bool FootstepOptimiser<MC, MO>::Expired(const TimeBudget* budget) const noexcept {
  if (budget == nullptr || budget->now_s == nullptr) return false;
  return budget->now_s(budget->context) > budget->deadline_s;
}

// ---- problem set-up: validation, variables, predicted obstacle footprints -------------------------------------
template <int MC, int MO>
core::Status FootstepOptimiser<MC, MO>::Setup(const core::ContactPlan& plan, double t_now,
                                               const core::ObstacleSet& obstacles) noexcept {
  using core::Status;
  if (!std::isfinite(t_now)) return Status::kInvalidInput;
  if (plan.count < 2 || plan.count > core::kMaxContacts) return Status::kInvalidInput;
  if (plan.count > MC) return Status::kCapacityExceeded;
  if (obstacles.count < 0) return Status::kInvalidInput;
  if (obstacles.count > MO) return Status::kCapacityExceeded;
  if (!std::isfinite(obstacles.t)) return Status::kInvalidInput;
  for (int j = 0; j < plan.count; ++j) {
    const core::Contact& c = plan.contact[Idx(j)];
    if (c.foot != core::kLeft && c.foot != core::kRight) return Status::kInvalidInput;
    if (!c.p_WS.allFinite() || !std::isfinite(c.yaw)) return Status::kInvalidInput;
    if (std::isnan(c.t_touchdown) || std::isnan(c.t_liftoff) || c.t_liftoff < c.t_touchdown)
      return Status::kInvalidInput;
    if (j > 0) {
      const core::Contact& p = plan.contact[Idx(j - 1)];
      if (c.t_touchdown < p.t_touchdown) return Status::kInvalidInput;  // unsorted
      if (c.foot == p.foot) return Status::kInvalidInput;               // feet must alternate
    }
  }
  for (int o = 0; o < obstacles.count; ++o) {
    const core::ObstacleState& ob = obstacles.obstacle[Idx(o)];
    if (!ob.p_WO.allFinite() || !ob.v_WO.allFinite() || !ob.size.allFinite()) return Status::kInvalidInput;
    switch (ob.shape) {
      case core::ShapeType::kSphere:
        if (!(ob.size.x() > 0.0)) return Status::kInvalidInput;
        break;
      case core::ShapeType::kCylinder:
        if (!(ob.size.x() > 0.0) || !(ob.size.y() > 0.0)) return Status::kInvalidInput;
        break;
      case core::ShapeType::kBox:
        if (!(ob.size.minCoeff() > 0.0)) return Status::kInvalidInput;
        break;
      default:
        return Status::kInvalidInput;
    }
  }

  count_ = plan.count;
  nobs_ = obstacles.count;
  const bool warm = cfg_.warm_start && warm_valid_ && warm_seq_ == plan.seq && warm_count_ == plan.count;
  first_free_ = count_;
  const double t_hi = t_now + cfg_.prediction_horizon_s;
  auto clamp_t = [&](double t) { return t < t_now ? t_now : (t > t_hi ? t_hi : t); };
  for (int j = 0; j < count_; ++j) {
    const core::Contact& c = plan.contact[Idx(j)];
    ContactGeom& g = geom_[Idx(j)];
    g.foot = c.foot;
    g.z = c.p_WS.z();
    if (!(c.yaw == yaw_cache_[Idx(j)])) {  // sin/cos only when the yaw changed
      yaw_cache_[Idx(j)] = c.yaw;
      g.cos_yaw = std::cos(c.yaw);
      g.sin_yaw = std::sin(c.yaw);
    }
    // Touchdowns are sorted, so the free contacts are a suffix.
    g.free = j >= 2 && (first_free_ < count_ || c.t_touchdown > t_now + cfg_.freeze_margin_s);
    if (g.free && first_free_ == count_) first_free_ = j;
    g.p_ref = Vec2(c.p_WS.x(), c.p_WS.y());
    // A fixed contact keeps where the previous solution of this plan sent it.
    if (!g.free && warm && warm_foot_[Idx(j)] == c.foot) g.p_ref = warm_pos_[Idx(j)];
    // The step occupies its footprint from its swing start (liftoff of the same foot's previous contact) to its
    // own liftoff.
    const double t_swing = j >= 2 ? plan.contact[Idx(j - 2)].t_liftoff : -std::numeric_limits<double>::infinity();
    g.t_a = clamp_t(t_swing);
    g.t_b = clamp_t(c.t_liftoff);
  }
  nvar_ = 2 * (count_ - first_free_);

  for (int o = 0; o < nobs_; ++o) {
    const core::ObstacleState& ob = obstacles.obstacle[Idx(o)];
    obs_id_[Idx(o)] = ob.id;
    for (int j = first_free_; j < count_; ++j) {
      const ContactGeom& g = geom_[Idx(j)];
      ObstacleFootprint& f = fp_[Idx(j)][Idx(o)];
      f.id = ob.id;
      core::Vec3 pa = ob.p_WO, pb = ob.p_WO;
      if (cfg_.predict_motion) {
        const double ta = g.t_a - obstacles.t, tb = g.t_b - obstacles.t;
        pa += ob.v_WO * (ta > 0.0 ? ta : 0.0);
        pb += ob.v_WO * (tb > 0.0 ? tb : 0.0);
      }
      const double zmin = geom::Min(pa.z(), pb.z()), zmax = geom::Max(pa.z(), pb.z());
      Vec2 pts[8];
      int npts = 0;
      if (ob.shape == core::ShapeType::kBox) {
        const double hx = ob.size.x(), hy = ob.size.y();
        for (const core::Vec3* p : {&pa, &pb}) {
          pts[npts++] = Vec2(p->x() - hx, p->y() - hy);
          pts[npts++] = Vec2(p->x() + hx, p->y() - hy);
          pts[npts++] = Vec2(p->x() + hx, p->y() + hy);
          pts[npts++] = Vec2(p->x() - hx, p->y() + hy);
        }
        f.radius = 0.0;
        f.sphere = false;
        f.z_lo = zmin - ob.size.z();
        f.z_hi = zmax + ob.size.z();
      } else {
        pts[npts++] = Vec2(pa.x(), pa.y());
        pts[npts++] = Vec2(pb.x(), pb.y());
        f.radius = ob.size.x();
        f.sphere = ob.shape == core::ShapeType::kSphere;
        const double hh = f.sphere ? 0.0 : 0.5 * ob.size.y();
        f.z_lo = zmin - hh;
        f.z_hi = zmax + hh;
      }
      f.poly = geom::ConvexHull(pts, npts);
      Vec2 c = Vec2::Zero();
      for (int k = 0; k < f.poly.n; ++k) c += f.poly.v[Idx(k)];
      c /= static_cast<double>(f.poly.n);
      double r = 0.0;
      for (int k = 0; k < f.poly.n; ++k) r = geom::Max(r, (f.poly.v[Idx(k)] - c).norm());
      f.bound_c = c;
      f.bound_r = r + f.radius;
    }
  }

  for (int j = first_free_; j < count_; ++j) {
    const ContactGeom& g = geom_[Idx(j)];
    Mat2 Jp;
    (void)PriorResidual(cfg_, g, g.p_ref, &Jp);
    prior_P_[Idx(j - first_free_)] = Jp.transpose() * Jp;
    x_nom_.template segment<2>(2 * (j - first_free_)) = g.p_ref;
    const bool use_warm = warm && warm_foot_[Idx(j)] == g.foot && warm_pos_[Idx(j)].allFinite();
    x_base_.template segment<2>(2 * (j - first_free_)) = use_warm ? warm_pos_[Idx(j)] : g.p_ref;
  }
  return Status::kOk;
}

// ---- true cost and the linearised collision rows ------------------------------------------------------------------
template <int MC, int MO>
double FootstepOptimiser<MC, MO>::Evaluate(const VarVector& x, RowSet* rows, TermCosts* terms) const noexcept {
  double c_prior = 0.0, c_rd = 0.0, c_col = 0.0;
  if (rows != nullptr) {
    rows->n = 0;
    rows->min_d = std::numeric_limits<double>::infinity();
  }
  const double S = cfg_.rd_sharpness_per_m, sig = cfg_.rd_sigma_m, mg = cfg_.rd_margin_m;
  for (int j = first_free_; j < count_; ++j) {
    c_prior += 0.5 * PriorResidual(cfg_, geom_[Idx(j)], Pos(x, j)).squaredNorm();
    // Relative distance (eq. 4-5) of the pair (j-1, j): one row per bound side within the lookahead.
    const ContactGeom& gi = geom_[Idx(j - 1)];
    const Vec2 dp = Pos(x, j) - Pos(x, j - 1);
    const Vec2 ax[2] = {Vec2(gi.cos_yaw, gi.sin_yaw), Vec2(-gi.sin_yaw, gi.cos_yaw)};
    const bool left = gi.foot == core::kLeft;
    const double lo[2] = {cfg_.rd_x_min_m + mg, left ? -cfg_.rd_y_max_m + mg : cfg_.rd_y_min_m + mg};
    const double hi[2] = {cfg_.rd_x_max_m - mg, left ? -cfg_.rd_y_min_m - mg : cfg_.rd_y_max_m - mg};
    for (int a = 0; a < 2; ++a) {
      const double d = ax[a].dot(dp);
      for (int side = 0; side < 2; ++side) {
        const double u = side == 0 ? d - hi[a] : lo[a] - d;  // violation of this side (> 0 outside)
        const double sgn = side == 0 ? 1.0 : -1.0;            // du/d(dp) = sgn * ax[a]
        double r, slope;
        if (u > 0.0) {
          r = Barrier(u, S, sig, &slope);
          c_rd += 0.5 * r * r;
        } else {
          if (rows == nullptr || u <= -cfg_.lookahead_m) continue;
          r = u / sig;
          slope = 1.0 / sig;
        }
        if (rows == nullptr) continue;
        Row& row = rows->row[Idx(rows->n++)];
        row.r = r;
        row.v0 = Var(j);
        row.v1 = Var(j - 1) >= 0 ? Var(j - 1) : kMaxVars;
        const Vec2 g = sgn * slope * ax[a];
        row.jv = {g.x(), g.y(), -g.x(), -g.y()};
      }
    }
  }
  const int nprim = NumPrimitives(cfg_);
  const double d_act = cfg_.d_th_m + cfg_.collision_margin_m;
  const double d_keep = rows != nullptr ? d_act + cfg_.lookahead_m : d_act;
  const double inv_sigma = 1.0 / cfg_.collision_sigma_m;
  for (int j = first_free_; j < count_; ++j) {
    const Vec2 pj = Pos(x, j), pj1 = Pos(x, j - 1), pj2 = Pos(x, j - 2);
    const ContactGeom &gj = geom_[Idx(j)], &gj1 = geom_[Idx(j - 1)], &gj2 = geom_[Idx(j - 2)];
    for (int o = 0; o < nobs_; ++o) {
      const ObstacleFootprint& f = fp_[Idx(j)][Idx(o)];
      for (int k = 0; k < nprim; ++k) {
        const Primitive pk = static_cast<Primitive>(k);
        // Two-level cull: bounding circles, then (not for a point core, where it costs as much as the distance
        // itself) the core segment against the obstacle's bounding circle with the vertical gap.
        if (PrimitiveCircleBound(pk, cfg_, gj, pj, pj1, pj2, f) >= d_keep) continue;
        if (f.poly.n > 1 && PrimitiveDistanceLowerBound(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f) >= d_keep) continue;
        Vec2 g0, g1, g2;
        const double d = PrimitiveDistance(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f, &g0, &g1, &g2);
        if (!(d < d_keep)) continue;
        const double r = (d_act - d) * inv_sigma;
        if (r > 0.0) c_col += 0.5 * r * r;
        if (rows == nullptr) continue;
        rows->min_d = geom::Min(rows->min_d, d);
        Row& row = rows->row[Idx(rows->n++)];
        row.r = r;
        row.v0 = Var(j);
        const Vec2& go = pk == Primitive::kSwing ? g2 : g1;
        const int vo = pk == Primitive::kFoot ? -1 : Var(pk == Primitive::kSwing ? j - 2 : j - 1);
        row.v1 = vo >= 0 ? vo : kMaxVars;
        row.jv = {-g0.x() * inv_sigma, -g0.y() * inv_sigma, -go.x() * inv_sigma, -go.y() * inv_sigma};
      }
    }
  }
  const TermCosts tc{c_prior, c_rd, c_col, 0.0};
  if (terms != nullptr) *terms = tc;
  if (rows != nullptr) rows->terms = tc;
  return c_prior + c_rd + c_col;
}

// ---- step model: m(s) = 1/2 |prior(x+s)|^2 + lambda/2 s^T D s + 1/2 sum_k max(0, r_k + J_k s)^2 --------------
template <int MC, int MO>
int FootstepOptimiser<MC, MO>::AssembleModel(const VarVector& x, const RowSet& rows, const VarVector& s,
                                             double lambda, VarVector* grad, Band* H) const noexcept {
  const int n = nvar_;
  const int nb = n / 2;
  for (int b = 0; b < nb; ++b) {
    const Mat2& P = prior_P_[Idx(b)];
    const Vec2 d = x.template segment<2>(2 * b) + s.template segment<2>(2 * b) - x_nom_.template segment<2>(2 * b);
    grad->template segment<2>(2 * b) =
        P * d + lambda * Vec2(diag_[2 * b] * s[2 * b], diag_[2 * b + 1] * s[2 * b + 1]);
    BlockRow& br = (*H)[Idx(b)];
    br.D = P;
    br.D(0, 0) += lambda * diag_[2 * b];
    br.D(1, 1) += lambda * diag_[2 * b + 1];
    br.E.setZero();
    br.F.setZero();
  }
  int active = 0;
  for (int k = 0; k < rows.n; ++k) {
    const Row& row = rows.row[Idx(k)];
    const int v0 = row.v0, v1 = row.v1;
    const double r = row.r + row.jv[0] * s[v0] + row.jv[1] * s[v0 + 1] + row.jv[2] * s[v1] + row.jv[3] * s[v1 + 1];
    if (!(r > 0.0)) continue;
    ++active;
    const Vec2 J0(row.jv[0], row.jv[1]);
    grad->template segment<2>(v0) += r * J0;
    BlockRow& br = (*H)[Idx(v0 / 2)];
    br.D += J0 * J0.transpose();
    if (v1 == kMaxVars) continue;
    const Vec2 J1(row.jv[2], row.jv[3]);
    grad->template segment<2>(v1) += r * J1;
    (*H)[Idx(v1 / 2)].D += J1 * J1.transpose();
    // The other contact is earlier: block (v0, v1) is E (one contact back) or F (two back).
    if (v0 - v1 == 2) br.E += J0 * J1.transpose();
    else br.F += J0 * J1.transpose();
  }
  return active;
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::ModelValue(const VarVector& x, const RowSet& rows, const VarVector& s,
                                             double lambda) const noexcept {
  const int n = nvar_;
  double m = 0.0;
  for (int b = 0; b < n / 2; ++b) {
    const Vec2 d = x.template segment<2>(2 * b) + s.template segment<2>(2 * b) - x_nom_.template segment<2>(2 * b);
    m += 0.5 * d.dot(prior_P_[Idx(b)] * d);
  }
  for (int i = 0; i < n; ++i) m += 0.5 * lambda * diag_[i] * s[i] * s[i];
  for (int k = 0; k < rows.n; ++k) {
    const Row& row = rows.row[Idx(k)];
    const int v0 = row.v0, v1 = row.v1;
    const double r = row.r + row.jv[0] * s[v0] + row.jv[1] * s[v0 + 1] + row.jv[2] * s[v1] + row.jv[3] * s[v1 + 1];
    if (r > 0.0) m += 0.5 * r * r;
  }
  return m;
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::LineSearch(const VarVector& x, const RowSet& rows, const VarVector& s,
                                             const VarVector& ds, double lambda) noexcept {
  // m(t) is convex and piecewise quadratic: m'(t) = A0 + A1 t on each interval between the breakpoints where a
  // row changes sign. Walk the breakpoints in increasing t until m' changes sign.
  const int n = nvar_;
  double A0 = 0.0, A1 = 0.0;
  for (int b = 0; b < n / 2; ++b) {
    const int i = 2 * b;
    const Mat2& P = prior_P_[Idx(b)];
    const double d0 = x[i] + s[i] - x_nom_[i], d1 = x[i + 1] + s[i + 1] - x_nom_[i + 1];
    const double q0 = P(0, 0) * ds[i] + P(0, 1) * ds[i + 1], q1 = P(1, 0) * ds[i] + P(1, 1) * ds[i + 1];
    const double w0 = lambda * diag_[i], w1 = lambda * diag_[i + 1];
    A0 += d0 * q0 + d1 * q1 + w0 * s[i] * ds[i] + w1 * s[i + 1] * ds[i + 1];
    A1 += ds[i] * q0 + ds[i + 1] * q1 + w0 * ds[i] * ds[i] + w1 * ds[i + 1] * ds[i + 1];
  }
  int nb = 0;
  for (int k = 0; k < rows.n; ++k) {
    const Row& row = rows.row[Idx(k)];
    const int v0 = row.v0, v1 = row.v1;
    const double a = row.r + row.jv[0] * s[v0] + row.jv[1] * s[v0 + 1] + row.jv[2] * s[v1] + row.jv[3] * s[v1 + 1];
    const double b = row.jv[0] * ds[v0] + row.jv[1] * ds[v0 + 1] + row.jv[2] * ds[v1] + row.jv[3] * ds[v1 + 1];
    const bool on = a > 0.0 || (a == 0.0 && b > 0.0);
    if (on) {
      A0 += a * b;
      A1 += b * b;
    }
    if (b == 0.0) continue;
    const double tb = -a / b;
    if (!(tb > 0.0 && tb < 1.0)) continue;
    // Crossing at tb: the row turns on (b > 0) or off (b < 0); keep a and b to update the slope.
    std::size_t p = Idx(nb++);
    // insertion sort by tb
    while (p > 0 && bp_t_[p - 1] > tb) {
      bp_t_[p] = bp_t_[p - 1];
      bp_b_[p] = bp_b_[p - 1];
      --p;
    }
    bp_t_[p] = tb;
    bp_b_[p] = b;
  }
  ls_crossings_ = nb;
  double t0 = 0.0;
  for (int q = 0; q <= nb; ++q) {
    const double t1 = q < nb ? bp_t_[Idx(q)] : 1.0;
    if (A0 + A1 * t1 >= 0.0) {
      const double t = A1 > 0.0 ? -A0 / A1 : t0;
      return t < t0 ? t0 : (t > t1 ? t1 : t);
    }
    if (q == nb) break;
    // Row crossing at t1 with slope b: a + b t = 0 -> a = -b t1. On: + b (a + b t) = b^2 (t - t1).
    const double bb = bp_b_[Idx(q)];
    if (bb > 0.0) {
      A0 += -bb * bb * t1;
      A1 += bb * bb;
    } else {
      A0 -= -bb * bb * t1;
      A1 -= bb * bb;
    }
    t0 = t1;
  }
  return 1.0;
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::Clearance(const VarVector& x, int o) const noexcept {
  double best = std::numeric_limits<double>::infinity();
  const int nprim = NumPrimitives(cfg_);
  for (int j = first_free_; j < count_; ++j) {
    const Vec2 pj = Pos(x, j), pj1 = Pos(x, j - 1), pj2 = Pos(x, j - 2);
    const ContactGeom &gj = geom_[Idx(j)], &gj1 = geom_[Idx(j - 1)], &gj2 = geom_[Idx(j - 2)];
    for (int oo = (o < 0 ? 0 : o); oo < (o < 0 ? nobs_ : o + 1); ++oo) {
      const ObstacleFootprint& f = fp_[Idx(j)][Idx(oo)];
      for (int k = 0; k < nprim; ++k) {
        const Primitive pk = static_cast<Primitive>(k);
        // The lower bound is a bound only where it is positive.
        const double lb = PrimitiveDistanceLowerBound(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f);
        if (lb > 0.0 && lb >= best) continue;
        Vec2 J0, J1, J2;
        best = geom::Min(best, PrimitiveDistance(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f, &J0, &J1, &J2));
      }
    }
  }
  return best;
}

template <int MC, int MO>
bool FootstepOptimiser<MC, MO>::Blocks(const VarVector& x, int o) const noexcept {
  const int nprim = NumPrimitives(cfg_);
  const double d_act = cfg_.d_th_m + cfg_.collision_margin_m;
  for (int j = first_free_; j < count_; ++j) {
    const Vec2 pj = Pos(x, j), pj1 = Pos(x, j - 1), pj2 = Pos(x, j - 2);
    const ContactGeom &gj = geom_[Idx(j)], &gj1 = geom_[Idx(j - 1)], &gj2 = geom_[Idx(j - 2)];
    const ObstacleFootprint& f = fp_[Idx(j)][Idx(o)];
    for (int k = 0; k < nprim; ++k) {
      const Primitive pk = static_cast<Primitive>(k);
      if (PrimitiveCircleBound(pk, cfg_, gj, pj, pj1, pj2, f) >= d_act) continue;
      if (PrimitiveDistanceLowerBound(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f) >= d_act) continue;
      Vec2 J0, J1, J2;
      if (PrimitiveDistance(pk, cfg_, gj, gj1, gj2, pj, pj1, pj2, f, &J0, &J1, &J2) < d_act) return true;
    }
  }
  return false;
}

template <int MC, int MO>
bool FootstepOptimiser<MC, MO>::AnyActive(const VarVector& x) const noexcept {
  for (int j = first_free_; j < count_; ++j) {
    if ((Pos(x, j) - geom_[Idx(j)].p_ref).squaredNorm() > 0.0) return true;  // prior
    // Relative-distance dead zone (the margin-shrunk bounds).
    if (RelativeDistanceViolation(cfg_, geom_[Idx(j - 1)], Pos(x, j - 1), Pos(x, j), cfg_.rd_margin_m) > 0.0)
      return true;
  }
  for (int o = 0; o < nobs_; ++o)
    if (Blocks(x, o)) return true;
  return false;
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::BoundViolation(const VarVector& x) const noexcept {
  double v = 0.0;
  for (int j = first_free_; j < count_; ++j)
    v = geom::Max(v, RelativeDistanceViolation(cfg_, geom_[Idx(j - 1)], Pos(x, j - 1), Pos(x, j)));
  return v;
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::CostAt(const std::array<Vec2, MC>& p, TermCosts* terms) const noexcept {
  VarVector x = VarVector::Zero();
  for (int j = first_free_; j < count_; ++j) x.template segment<2>(2 * (j - first_free_)) = p[Idx(j)];
  return Evaluate(x, nullptr, terms);
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::ClearanceAt(const std::array<Vec2, MC>& p, int o) const noexcept {
  VarVector x = VarVector::Zero();
  for (int j = first_free_; j < count_; ++j) x.template segment<2>(2 * (j - first_free_)) = p[Idx(j)];
  return Clearance(x, o);
}

template <int MC, int MO>
double FootstepOptimiser<MC, MO>::CostAndGradientAt(const std::array<Vec2, MC>& p,
                                                    std::array<Vec2, MC>* grad) noexcept {
  x_.setZero();
  for (int j = first_free_; j < count_; ++j) x_.template segment<2>(2 * (j - first_free_)) = p[Idx(j)];
  const double F = Evaluate(x_, &rows_[0], nullptr);
  s_.setZero();
  diag_.setZero();
  AssembleModel(x_, rows_[0], s_, 0.0, &grad_, &H_);
  for (int j = 0; j < count_; ++j)
    (*grad)[Idx(j)] = geom_[Idx(j)].free ? Vec2(grad_.template segment<2>(2 * (j - first_free_))) : Vec2::Zero();
  return F;
}

// ---- side choice: initial guess shifted to one side of obstacle o ---------------------------------------------
template <int MC, int MO>
void FootstepOptimiser<MC, MO>::ShiftToSide(VarVector* x, int o, int side, bool cold) const noexcept {
  // Lateral requirement of each free contact, from two primitives: its foot column (horizontal radius foot_radius,
  // up to leg_height) and the upper-body disk over the midpoint of the feet (upper_radius, between upper_z_lo and
  // upper_z_hi; the midpoint is half the stance width inside the foot on the outer side, outside it on the inner).
  // Each must clear the obstacle's core (sampled at the vertices and edge midpoints) by the activation distance,
  // with the vertical gap taken into account. Then the lateral shifts are propagated along the chain so every
  // consecutive lateral distance stays within its bounds (left: shifts only grow, right: only shrink).
  // Warm (not cold): only contacts on the wrong side of the obstacle are moved.
  std::array<double, MC> shift{};
  const double d_act = cfg_.d_th_m + cfg_.collision_margin_m;
  const bool wb = cfg_.whole_body;
  const BodyModel& bm = cfg_.body;
  const double along = wb ? bm.foot_half_length_m : 0.0;
  const double half_width = 0.5 * (cfg_.rd_y_min_m + cfg_.rd_margin_m + 0.01);
  for (int j = first_free_; j < count_; ++j) {
    const ContactGeom& g = geom_[Idx(j)];
    const ObstacleFootprint& f = fp_[Idx(j)][Idx(o)];
    const Vec2 t(g.cos_yaw, g.sin_yaw), nn(-g.sin_yaw, g.cos_yaw);
    const Vec2 p = Pos(*x, j);
    const double pn = p.dot(nn);
    // Horizontal clearance radius needed around a core at vertical gap `gap` from the obstacle (sphere: gap of
    // its centre); <= 0: no requirement.
    auto radius_for = [&](double core_radius, double z_lo, double z_hi) {
      if (f.sphere) {
        const double gc = geom::Max(0.0, geom::IntervalGap(z_lo, z_hi, f.z_lo, f.z_hi));
        const double rr = (d_act + f.radius) * (d_act + f.radius) - gc * gc;
        return rr > 0.0 ? core_radius + std::sqrt(rr) : 0.0;
      }
      const double gv = geom::Max(0.0, geom::IntervalGap(z_lo, z_hi, f.z_lo, f.z_hi));
      const double rr = d_act * d_act - gv * gv;
      return rr > 0.0 ? core_radius + f.radius + std::sqrt(rr) : 0.0;
    };
    const double R_foot = radius_for(wb ? bm.foot_radius_m : 0.0, g.z, g.z + (wb ? bm.leg_height_m : 0.0));
    const double R_up = wb ? radius_for(bm.upper_radius_m, g.z + bm.upper_z_lo_m, g.z + bm.upper_z_hi_m) : 0.0;
    // The upper disk's centre is half a stance inside (outer foot) or outside (inner foot) of this contact; for a
    // left pass the left foot is the outer one.
    const bool outer = (side > 0) == (g.foot == core::kLeft);
    const double up_offset = (outer ? -1.0 : 1.0) * static_cast<double>(side) * half_width;
    double req_l = -std::numeric_limits<double>::infinity();
    double req_r = std::numeric_limits<double>::infinity();
    double cn = 0.0;
    int ns = 0;
    const int n = f.poly.n;
    for (int k = 0; k < (n >= 2 ? 2 * n : 1); ++k) {
      const Vec2 q = (k % 2 == 0) ? f.poly.v[Idx(k / 2)]
                                  : Vec2(0.5 * (f.poly.v[Idx(k / 2)] + f.poly.v[Idx((k / 2 + 1) % n)]));
      const double qn = q.dot(nn);
      cn += qn;
      ++ns;
      const double dq = std::abs((p - q).dot(t));
      const double dt = geom::Max(0.0, dq - along);
      if (dt < R_foot) {
        const double h = std::sqrt(R_foot * R_foot - dt * dt);
        req_l = geom::Max(req_l, qn + h);
        req_r = geom::Min(req_r, qn - h);
      }
      if (dq < R_up) {  // requirement on the midpoint, moved to this contact
        const double h = std::sqrt(R_up * R_up - dq * dq);
        req_l = geom::Max(req_l, qn + h - up_offset);
        req_r = geom::Min(req_r, qn - h - up_offset);
      }
    }
    cn /= static_cast<double>(ns);
    if (!(req_r < pn && pn < req_l)) continue;                             // not blocked
    if (!cold && static_cast<double>(side) * (pn - cn) >= 0.0) continue;  // warm: already on that side
    shift[Idx(j)] = (side > 0 ? req_l : req_r) - pn;
  }
  // s_{i+1} - s_i must stay in [A_i, B_i] = [lo_i - D_i, hi_i - D_i], D_i the current lateral distance of the
  // pair in the frame of i, [lo_i, hi_i] the lateral bounds shrunk by the barrier margin + 1 cm.
  bool any = false;
  for (int j = first_free_; j < count_; ++j) any = any || shift[Idx(j)] != 0.0;
  if (!any) return;
  const double mg = cfg_.rd_margin_m + 0.01;
  auto bounds = [&](int i, double* A, double* B) {
    const ContactGeom& gi = geom_[Idx(i)];
    const Vec2 nn(-gi.sin_yaw, gi.cos_yaw);
    const double D = (Pos(*x, i + 1) - Pos(*x, i)).dot(nn);
    const bool left = gi.foot == core::kLeft;
    const double lo = left ? -cfg_.rd_y_max_m + mg : cfg_.rd_y_min_m + mg;
    const double hi = left ? -cfg_.rd_y_min_m - mg : cfg_.rd_y_max_m - mg;
    // A pair already outside [lo, hi] is not repaired here (the barrier does that): A <= 0 <= B.
    *A = geom::Min(lo - D, 0.0);
    *B = geom::Max(hi - D, 0.0);
  };
  for (int i = count_ - 2; i >= first_free_; --i) {  // backward: ramp in before the obstacle
    double A, B;
    bounds(i, &A, &B);
    const double s1 = shift[Idx(i + 1)];
    shift[Idx(i)] = side > 0 ? geom::Max(shift[Idx(i)], s1 - B) : geom::Min(shift[Idx(i)], s1 - A);
  }
  for (int i = first_free_ - 1; i + 1 < count_; ++i) {  // forward: ramp out after it
    double A, B;
    bounds(i, &A, &B);
    const double s0 = i >= first_free_ ? shift[Idx(i)] : 0.0;
    shift[Idx(i + 1)] = side > 0 ? geom::Max(shift[Idx(i + 1)], s0 + A) : geom::Min(shift[Idx(i + 1)], s0 + B);
  }
  for (int j = first_free_; j < count_; ++j) {
    const ContactGeom& g = geom_[Idx(j)];
    x->template segment<2>(2 * (j - first_free_)) += shift[Idx(j)] * Vec2(-g.sin_yaw, g.cos_yaw);
  }
}

// ---- Levenberg-Marquardt ------------------------------------------------------------------------------------------
template <int MC, int MO>
bool FootstepOptimiser<MC, MO>::SolveBand(const Band& A, const VarVector& rhs, VarVector* sol) noexcept {
  // Block Cholesky L L^T = A of the block-pentadiagonal matrix (block-tridiagonal in pairs of contacts):
  //   L(i,i-2) = A(i,i-2) L(i-2,i-2)^-T,  L(i,i-1) = (A(i,i-1) - L(i,i-2) L(i-1,i-2)^T) L(i-1,i-1)^-T,
  //   L(i,i) = chol(A(i,i) - L(i,i-1) L(i,i-1)^T - L(i,i-2) L(i,i-2)^T).
  // Written out on the 2 x 2 entries. L_[i].D holds the inverse of the lower-triangular block [p 0; q r]; the
  // product M Dinv^T of a block M with it is [m00 p, m00 q + m01 r; m10 p, m10 q + m11 r].
  const int nb = nvar_ / 2;
  for (int i = 0; i < nb; ++i) {
    const BlockRow& a = A[Idx(i)];
    BlockRow& l = L_[Idx(i)];
    double s00 = a.D(0, 0), s10 = a.D(1, 0), s11 = a.D(1, 1);
    double f00 = 0.0, f01 = 0.0, f10 = 0.0, f11 = 0.0;
    if (i >= 2) {
      const Mat2& di = L_[Idx(i - 2)].D;
      const double p = di(0, 0), q = di(1, 0), r = di(1, 1);
      f00 = a.F(0, 0) * p;
      f01 = a.F(0, 0) * q + a.F(0, 1) * r;
      f10 = a.F(1, 0) * p;
      f11 = a.F(1, 0) * q + a.F(1, 1) * r;
      l.F << f00, f01, f10, f11;
      s00 -= f00 * f00 + f01 * f01;
      s10 -= f10 * f00 + f11 * f01;
      s11 -= f10 * f10 + f11 * f11;
    }
    if (i >= 1) {
      double e00 = a.E(0, 0), e01 = a.E(0, 1), e10 = a.E(1, 0), e11 = a.E(1, 1);
      if (i >= 2) {
        const Mat2& g = L_[Idx(i - 1)].E;  // L(i-1, i-2)
        e00 -= f00 * g(0, 0) + f01 * g(0, 1);
        e01 -= f00 * g(1, 0) + f01 * g(1, 1);
        e10 -= f10 * g(0, 0) + f11 * g(0, 1);
        e11 -= f10 * g(1, 0) + f11 * g(1, 1);
      }
      const Mat2& di = L_[Idx(i - 1)].D;
      const double p = di(0, 0), q = di(1, 0), r = di(1, 1);
      const double l00 = e00 * p, l01 = e00 * q + e01 * r, l10 = e10 * p, l11 = e10 * q + e11 * r;
      l.E << l00, l01, l10, l11;
      s00 -= l00 * l00 + l01 * l01;
      s10 -= l10 * l00 + l11 * l01;
      s11 -= l10 * l10 + l11 * l11;
    }
    if (!(s00 > 0.0)) return false;
    const double c00 = std::sqrt(s00);
    const double c10 = s10 / c00;
    const double d11 = s11 - c10 * c10;
    if (!(d11 > 0.0)) return false;
    const double c11 = std::sqrt(d11);
    const double ip = 1.0 / c00, ir = 1.0 / c11;
    l.D << ip, 0.0, -c10 * ip * ir, ir;
  }
  double* x = sol->data();
  const double* b = rhs.data();
  for (int i = 0; i < nb; ++i) {  // L y = rhs
    double y0 = b[2 * i], y1 = b[2 * i + 1];
    if (i >= 1) {
      const Mat2& e = L_[Idx(i)].E;
      y0 -= e(0, 0) * x[2 * i - 2] + e(0, 1) * x[2 * i - 1];
      y1 -= e(1, 0) * x[2 * i - 2] + e(1, 1) * x[2 * i - 1];
    }
    if (i >= 2) {
      const Mat2& f = L_[Idx(i)].F;
      y0 -= f(0, 0) * x[2 * i - 4] + f(0, 1) * x[2 * i - 3];
      y1 -= f(1, 0) * x[2 * i - 4] + f(1, 1) * x[2 * i - 3];
    }
    const Mat2& di = L_[Idx(i)].D;
    x[2 * i] = di(0, 0) * y0;
    x[2 * i + 1] = di(1, 0) * y0 + di(1, 1) * y1;
  }
  for (int i = nb - 1; i >= 0; --i) {  // L^T sol = y
    double y0 = x[2 * i], y1 = x[2 * i + 1];
    if (i + 1 < nb) {
      const Mat2& e = L_[Idx(i + 1)].E;
      y0 -= e(0, 0) * x[2 * i + 2] + e(1, 0) * x[2 * i + 3];
      y1 -= e(0, 1) * x[2 * i + 2] + e(1, 1) * x[2 * i + 3];
    }
    if (i + 2 < nb) {
      const Mat2& f = L_[Idx(i + 2)].F;
      y0 -= f(0, 0) * x[2 * i + 4] + f(1, 0) * x[2 * i + 5];
      y1 -= f(0, 1) * x[2 * i + 4] + f(1, 1) * x[2 * i + 5];
    }
    const Mat2& di = L_[Idx(i)].D;  // Dinv^T = [p q; 0 r]
    x[2 * i] = di(0, 0) * y0 + di(1, 0) * y1;
    x[2 * i + 1] = di(1, 1) * y1;
  }
  return true;
}

template <int MC, int MO>
core::Status FootstepOptimiser<MC, MO>::RunLm(VarVector* x, const TimeBudget* budget, int* iterations, int* inner,
                                              double* cost, double* initial_cost) noexcept {
  const int n = nvar_;
  int cur = 0;
  double F = Evaluate(*x, &rows_[0], nullptr);
  *initial_cost = F;
  double lambda = 1.0 / cfg_.initial_trust_radius;
  double nu = 2.0;
  core::Status status = core::Status::kIterationLimit;
  int it = 0;
  for (; it < cfg_.max_iterations; ++it) {
    const RowSet& rows = rows_[Idx(cur)];
    // Gradient and Hessian of the model at s = 0 (= those of the cost).
    s_.head(n).setZero();
    diag_.head(n).setZero();
    AssembleModel(*x, rows, s_, 0.0, &grad_, &H_);
    if (grad_.head(n).cwiseAbs().maxCoeff() <= cfg_.gradient_tolerance) {
      status = core::Status::kOk;
      break;
    }
    if (Expired(budget)) {
      status = core::Status::kTimeout;
      break;
    }
    // Damping lambda * D, D = clamped diag(H); at s = 0 it adds to the Hessian only.
    for (int i = 0; i < n; ++i) {
      const double d = HessDiag(H_, i);
      diag_[i] = d < 1e-6 ? 1e-6 : (d > 1e32 ? 1e32 : d);
      H_[Idx(i / 2)].D(i % 2, i % 2) += lambda * diag_[i];
    }
    // Minimise the damped model (convex, piecewise quadratic) by semismooth Newton steps with an exact line
    // search; a full step that keeps the active set is the exact minimiser.
    bool ok = true;
    for (int k = 0; k < cfg_.max_inner_iterations; ++k) {
      ++*inner;
      ok = SolveBand(H_, -grad_, &ds_);
      if (!ok) break;
      const double t = LineSearch(*x, rows, s_, ds_, lambda);
      s_.head(n) += t * ds_.head(n);
      // A full step within one quadratic piece is the model's exact minimiser.
      if (t == 1.0 && ls_crossings_ == 0) break;
      if (t * ds_.head(n).cwiseAbs().maxCoeff() <= 1e-13) break;
      if (k + 1 == cfg_.max_inner_iterations) break;
      AssembleModel(*x, rows, s_, lambda, &grad_, &H_);
      if (grad_.head(n).cwiseAbs().maxCoeff() <= 1e-12) break;
    }
    if (!ok) {
      lambda *= nu;
      nu *= 2.0;
      continue;
    }
    const double step_norm = s_.head(n).norm();
    if (step_norm <= cfg_.parameter_tolerance * (x->head(n).norm() + cfg_.parameter_tolerance)) {
      status = core::Status::kOk;
      break;
    }
    // Decrease predicted by the undamped model.
    const double model = F - ModelValue(*x, rows, s_, 0.0);
    x_try_.head(n) = x->head(n) + s_.head(n);
    const int nxt = 1 - cur;
    const double F_try = Evaluate(x_try_, &rows_[Idx(nxt)], nullptr);
    const double rho = model > 0.0 ? (F - F_try) / model : -1.0;
    if (std::isfinite(F_try) && rho > 1e-3) {
      x->head(n) = x_try_.head(n);
      const double rel = (F - F_try) / (F > 0.0 ? F : 1.0);
      F = F_try;
      cur = nxt;
      const double r = 2.0 * rho - 1.0;
      const double f = 1.0 - r * r * r;
      lambda *= f > 1.0 / 3.0 ? f : 1.0 / 3.0;
      nu = 2.0;
      if (rel <= cfg_.function_tolerance) {
        ++it;
        status = core::Status::kOk;
        break;
      }
    } else {
      lambda *= nu;
      nu *= 2.0;
    }
  }
  *iterations += it;
  *cost = F;
  last_rows_ = cur;
  return status;
}

// ---- Solve ----------------------------------------------------------------------------------------------------
template <int MC, int MO>
FootstepResult FootstepOptimiser<MC, MO>::Solve(const core::ContactPlan& nominal, double t_now,
                                               const core::ObstacleSet& obstacles, core::ContactPlan* out,
                                               const TimeBudget* budget) noexcept {
  FootstepResult res;
  if (!initialised_) {
    res.status = core::Status::kNotInitialised;
    return res;
  }
  if (out == nullptr) {
    res.status = core::Status::kInvalidInput;
    return res;
  }
  res.status = Setup(nominal, t_now, obstacles);
  if (res.status != core::Status::kOk) return res;
  const bool warm = cfg_.warm_start && warm_valid_ && warm_seq_ == nominal.seq && warm_count_ == nominal.count;
  res.num_free = count_ - first_free_;
  const int n = nvar_;
  const double d_th = cfg_.d_th_m;

  double best_clear = 0.0, best_viol = 0.0, best_F = 0.0;  // of the kept plan
  TermCosts best_terms{};

  core::Status lm_status = core::Status::kOk;
  std::array<std::int8_t, MO> chosen{};  // side decided in this solve per obstacle (0: none)

  // 1. The input plan itself: cost 0 means no bound and no obstacle is active, which is the global minimum.
  if (!AnyActive(x_nom_)) {
    best_x_.head(n) = x_nom_.head(n);
    best_x0_.head(n) = x_nom_.head(n);
    res.initial_cost = 0.0;
    best_clear = Clearance(best_x_, -1);
    best_viol = BoundViolation(best_x_);
    best_F = Evaluate(best_x_, nullptr, &best_terms);
  } else {
    // 2. Candidates from the base guess (warm solution or input): one per side for obstacles that block it and
    // have no side yet, else one.
    std::array<bool, MO> block{};
    std::array<std::int8_t, MO> side{};
    bool unknown_any = false, known_any = false;
    if (cfg_.side_choice) {
      for (int o = 0; o < nobs_; ++o) {
        block[Idx(o)] = Blocks(x_base_, o);
        if (!block[Idx(o)]) continue;
        side[Idx(o)] = static_cast<std::int8_t>(remembered_side(obs_id_[Idx(o)]));
        (side[Idx(o)] == 0 ? unknown_any : known_any) = true;
      }
    }
    bool have_best = false, best_safe = false;
    double best_cost = 0.0;
    // Initial guess for a side assignment (warm: only contacts on the wrong side move).
    // An obstacle whose side is chosen now shifts every blocked contact (cold); one with a remembered side, on a
    // warm start, moves only the contacts on its wrong side.
    auto make_guess = [&](const std::array<std::int8_t, MO>& sides, bool cold, VarVector* x0, bool cost) {
      x0->head(n) = x_base_.head(n);
      for (int o = 0; o < nobs_; ++o)
        if (block[Idx(o)] && sides[Idx(o)] != 0)
          ShiftToSide(x0, o, sides[Idx(o)], cold || side[Idx(o)] == 0);
      return cost ? Evaluate(*x0, nullptr, nullptr) : 0.0;
    };
    auto run_candidate = [&](const std::array<std::int8_t, MO>& sides, const VarVector& x0, double) {
      x_.head(n) = x0.head(n);
      double F = 0.0, F0 = 0.0;
      const core::Status st = RunLm(&x_, budget, &res.iterations, &res.inner_iterations, &F, &F0);
      ++res.candidates;
      const RowSet& fin = rows_[Idx(last_rows_)];
      // The rows hold every primitive closer than d_act + lookahead, so their minimum is the clearance.
      const double clear = fin.min_d < std::numeric_limits<double>::infinity() ? fin.min_d : Clearance(x_, -1);
      const double viol = BoundViolation(x_);
      const bool safe = clear >= d_th && viol <= 1e-9;
      // Keep: safe beats unsafe, then lower cost (a relative tie of 1e-9 keeps the earlier candidate).
      const bool better =
          !have_best || (safe && !best_safe) || (safe == best_safe && F < best_cost * (1.0 - 1e-9) - 1e-15);
      if (better) {
        have_best = true;
        best_safe = safe;
        best_cost = F;
        best_F = F;
        lm_status = st;
        best_clear = clear;
        best_viol = viol;
        best_terms = fin.terms;
        res.initial_cost = F0;
        best_x_.head(n) = x_.head(n);
        best_x0_.head(n) = x0.head(n);
        for (int o = 0; o < nobs_; ++o) chosen[Idx(o)] = block[Idx(o)] ? sides[Idx(o)] : std::int8_t{0};
      }
      return st;
    };
    // Both sides for the obstacles without a side: the initial guess with the lower cost is solved (ties go
    // left); the other only if that plan is unsafe.
    auto both_sides = [&](const std::array<std::int8_t, MO>& fixed_sides, bool cold) {
      std::array<std::int8_t, MO> sl = fixed_sides, sr = fixed_sides;
      for (int o = 0; o < nobs_ && o < MO; ++o) {
        if (!block[Idx(o)] || fixed_sides[Idx(o)] != 0) continue;
        sl[Idx(o)] = 1;
        sr[Idx(o)] = -1;
      }
      const double Fl = make_guess(sl, cold, &cand_x0_, true);
      const double Fr = make_guess(sr, cold, &x_try_, true);
      const bool left_first = !(Fr < Fl * (1.0 - 1e-9));
      const std::array<std::int8_t, MO>& s1 = left_first ? sl : sr;
      const std::array<std::int8_t, MO>& s2 = left_first ? sr : sl;
      if (!left_first) cand_x0_.head(n).swap(x_try_.head(n));
      x_base_alt_.head(n) = x_try_.head(n);  // the second guess (RunLm reuses x_try_)
      const core::Status st = run_candidate(s1, cand_x0_, left_first ? Fl : Fr);
      if (!best_safe && st != core::Status::kTimeout) run_candidate(s2, x_base_alt_, left_first ? Fr : Fl);
    };
    if (unknown_any) {
      both_sides(side, !warm);
    } else {
      make_guess(side, !warm, &cand_x0_, false);
      const core::Status st = run_candidate(side, cand_x0_, 0.0);
      // A remembered side that no longer gives a safe plan is re-evaluated from scratch.
      if (known_any && !best_safe && st != core::Status::kTimeout) both_sides(std::array<std::int8_t, MO>{}, true);
    }
  }

  // 3. Report.
  res.final_cost = best_F;
  res.cost = best_terms;
  res.min_clearance_m = best_clear;
  res.max_bound_violation_m = best_viol;
  res.max_height_error_m = 0.0;  // z is never changed (eq. 7 by construction)
  res.warm_started = warm;
  res.safe = res.min_clearance_m >= d_th && res.max_bound_violation_m <= 1e-9;
  res.status = lm_status;
  if (lm_status == core::Status::kOk && !res.safe) res.status = core::Status::kInfeasible;

  // 4. Memory: sides of present obstacles (new decisions added, absent ids forgotten), warm start.
  std::array<SideMemory, MO> keep{};
  int nk = 0;
  for (int o = 0; o < nobs_ && nk < MO; ++o) {
    int sd = chosen[Idx(o)];
    const int before = remembered_side(obs_id_[Idx(o)]);
    if (sd != 0 && before != 0 && sd != before) ++side_switches_;
    if (sd == 0) sd = before;
    if (sd != 0) keep[Idx(nk++)] = SideMemory{obs_id_[Idx(o)], static_cast<std::int8_t>(sd), true};
  }
  sides_ = keep;
  res.side_switches = side_switches_;

  // 5. Output (out may alias nominal).
  const std::uint32_t seq = nominal.seq;
  if (out != &nominal) *out = nominal;
  for (int j = 0; j < count_; ++j) {
    const Vec2 p = Pos(best_x_, j);
    out->contact[Idx(j)].p_WS.x() = p.x();
    out->contact[Idx(j)].p_WS.y() = p.y();
    warm_pos_[Idx(j)] = p;
    warm_foot_[Idx(j)] = geom_[Idx(j)].foot;
  }
  out->seq = seq;
  warm_valid_ = true;
  warm_seq_ = seq;
  warm_count_ = count_;
  return res;
}

extern template class FootstepOptimiser<16, 8>;
extern template class FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

// The capacities in use: the controller's (kMaxContacts, kMaxObstacles) and the benchmarks' and tests' <16, 8>.
template class FootstepOptimiser<16, 8>;
template class FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

}  // namespace strider::footstep
