// SPDX-License-Identifier: MIT
#include "firmware/loaders/params.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "firmware/loaders/yaml_fields.hpp"

namespace strider::firmware {
namespace {

// Joint groups by URDF name without the side prefix; both sides share a value. Knee = knee_fe_jd coordinate.
constexpr std::array<const char*, 13> kGroups = {"hip_ie",      "hip_aa",      "hip_fe",      "knee_fe_jd", "ankle_fe",
                                                 "ankle_ie",    "shoulder_fe", "shoulder_aa", "shoulder_ie", "elbow_fe",
                                                 "wrist_ps",    "wrist_pitch", "neck_pitch"};

std::string GroupOf(int actuated) {
  std::string name(core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(actuated)])]);
  if (name.rfind("l_", 0) == 0 || name.rfind("r_", 0) == 0) name = name.substr(2);
  return name;
}

// Reads `key: {hip_ie: x, ...}` (a per-group table) into v; groups not given keep their value.
void ReadGroups(config::YamlMap& m, const std::string& key, double min, double max, const char* unit,
                core::ActuatedVector* v) {
  auto sub = m.OptionalMap(key);
  if (!sub) return;
  for (const char* g : kGroups) {
    if (!sub->Has(g)) {
      sub->Double(g, min, max, unit, 0.0);  // marks the key as known
      continue;
    }
    const double x = sub->Double(g, min, max, unit);
    for (int a = 0; a < core::kNumActuated; ++a)
      if (GroupOf(a) == g) (*v)(a) = x;
  }
  sub->Finish();
}

void SetGroup(core::ActuatedVector* v, const std::string& group, double x) {
  for (int a = 0; a < core::kNumActuated; ++a)
    if (GroupOf(a) == group) (*v)(a) = x;
}

}  // namespace

core::ActuatedVector NominalPosture() {
  core::ActuatedVector q = core::ActuatedVector::Zero();
  for (int a = 0; a < core::kNumActuated; ++a) {
    const std::string full(core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])]);
    const std::string g = GroupOf(a);
    const double side = full[0] == 'l' ? 1.0 : -1.0;
    if (g == "hip_fe" || g == "ankle_fe") q(a) = -0.565;
    if (g == "knee_fe_jd") q(a) = 0.565;
    if (g == "shoulder_aa") q(a) = side * 0.523;
    if (g == "elbow_fe") q(a) = -1.57;
  }
  return q;
}

ControllerParams DefaultParams(const core::RobotDescription& desc) {
  ControllerParams p;
  p.posture = NominalPosture();
  for (int a = 0; a < core::kNumActuated; ++a) {
    const double effort = desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])].effort;
    p.stand.tau_limit(a) = effort;
    p.wbc.tau_limit(a) = effort;
    p.wbc.qd_limit(a) = desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])].velocity;
  }
  // Standing impedance (knee in jd units: 4x the total-knee-angle gain of the hardware table).
  const std::array<std::pair<const char*, std::pair<double, double>>, 13> stand_gains = {{
      {"hip_ie", {200, 3}}, {"hip_aa", {400, 5}}, {"hip_fe", {500, 5}}, {"knee_fe_jd", {800, 8}},
      {"ankle_fe", {300, 4}}, {"ankle_ie", {150, 2}}, {"shoulder_fe", {100, 2}}, {"shoulder_aa", {100, 2}},
      {"shoulder_ie", {60, 1.5}}, {"elbow_fe", {60, 1.2}}, {"wrist_ps", {15, 0.5}}, {"wrist_pitch", {10, 0.3}},
      {"neck_pitch", {15, 0.5}},
  }};
  for (const auto& [g, kpkd] : stand_gains) {
    SetGroup(&p.stand.kp, g, kpkd.first);
    SetGroup(&p.stand.kd, g, kpkd.second);
  }
  // Walking impedance around the WBC's integrated joint trajectory: softer (the feed-forward does the work).
  p.wbc.kp_stance = 0.3 * p.stand.kp;
  p.wbc.kd_stance = p.stand.kd;
  p.wbc.kp_swing = 0.3 * p.stand.kp;
  p.wbc.kd_swing = p.stand.kd;
  p.damping_kd = p.stand.kd;

  // Planner: steps at most 0.35 m wide (the optimiser's default, 0.45 m, is DRACO3's reach). Wider steps are
  // reachable but not balanceable with 0.15 s of double stance; the campaign figures behind 0.35 m are in
  // control/footstep/footstep_optimiser.cpp ("Constants").
  p.planner.rd_y_max_m = 0.35;
  // ... and forward steps at most 0.30 m, backward 0.20 m (reach allows 0.40 / 0.25): a 0.40 + 0.40 m sequence is a
  // 0.8 m swing in 0.6 s, after which the MPC cannot catch the CoM (measured: control/footstep/footstep_optimiser.cpp,
  // "Constants").
  p.planner.rd_x_max_m = 0.30;
  p.planner.rd_x_min_m = -0.20;
  // ... and steps at least 0.16 m wide (the optimiser's 0.12 m only keeps the 0.10 m soles apart). Evasive plans
  // at the inner bound put the feet 0.12-0.14 m apart, often staggered by a backward step, and over such a stance
  // the MPC ran into its iteration cap (e.g. run 71 of the obstacle campaign's seed 1: a fall with no obstacle
  // touched). 0.16 m turned all 6 failed runs of seed 1 into successes; the whole campaign went 94 -> 97 of 100
  // (firmware/campaigns/obstacles.yaml, the tuning seed), the held-out ones seed 2 97 -> 95 and wide 90 -> 90, with
  // falls 11 -> 8 and failed MPC solves 110 -> 49 over the three (README, obstacle campaign).
  p.planner.rd_y_min_m = 0.16;

  // MPC: mass and the locked inertia of the nominal stance, from the model (a temporary one: the parameters are
  // derived before the controller builds the program's model from the same description).
  model::RobotModel model;
  if (model.Init(desc) != core::Status::kOk)
    throw core::ConfigError("robot model: " + std::string(model.init_error()));
  model::RobotData m(model);
  model::ReducedConfigVector qr = model::ReducedConfigVector::Zero();
  qr(6) = 1.0;
  qr.tail<core::kNumActuated>() = p.posture;
  if (m.Update(model::ExpandConfiguration(qr)) != core::Status::kOk)
    throw core::ConfigError("robot model: cannot evaluate the nominal stance");
  p.mpc.mass = model.total_mass();
  p.mpc.inertia_B = m.ComputeLockedInertiaBase();
  return p;
}

void ApplyParamsYaml(const std::string& yaml, const std::string& origin, ControllerParams* p) {
  auto top = config::YamlMap::LoadString(yaml, origin);
  if (auto c = top.OptionalMap("control")) {
    p->rate_hz = c->Double("rate_hz", 100.0, 4000.0, "Hz", p->rate_hz);
    c->Finish();
  }
  if (auto s = top.OptionalMap("stand")) {
    p->stand_ramp_s = s->Double("ramp_s", 0.0, 30.0, "s", p->stand_ramp_s);
    ReadGroups(*s, "kp", 0.0, 5000.0, "N m/rad", &p->stand.kp);
    ReadGroups(*s, "kd", 0.01, 200.0, "N m s/rad", &p->stand.kd);
    s->Finish();
  }
  if (auto d = top.OptionalMap("damping")) {
    ReadGroups(*d, "kd", 0.01, 200.0, "N m s/rad", &p->damping_kd);
    d->Finish();
  }
  if (auto e = top.OptionalMap("estimator")) {  // stance-foot trust from its commanded normal force
    auto& c = p->estimator;
    c.load_trust = e->Bool("load_trust", c.load_trust);
    c.trust_load_lo_n = e->Double("trust_load_lo_n", 0.0, 1000.0, "N", c.trust_load_lo_n);
    c.trust_load_hi_n = e->Double("trust_load_hi_n", 1.0, 2000.0, "N", c.trust_load_hi_n);
    if (!(c.trust_load_hi_n > c.trust_load_lo_n)) {
      char what[96];
      std::snprintf(what, sizeof what, "= %g must be above trust_load_lo_n (%g N)", c.trust_load_hi_n,
                    c.trust_load_lo_n);
      e->Fail("trust_load_hi_n", what);
    }
    e->Finish();
  }
  if (auto w = top.OptionalMap("wbc")) {
    auto& c = p->wbc;
    c.mu = w->Double("mu", 0.05, 2.0, "", c.mu);
    c.fz_min = w->Double("fz_min_n", 0.0, 100.0, "N", c.fz_min);
    c.fz_max = w->Double("fz_max_n", 10.0, 5000.0, "N", c.fz_max);
    c.w_com = w->Double("w_com", 0.0, 1e6, "", c.w_com);
    c.w_base_ori = w->Double("w_base_ori", 0.0, 1e6, "", c.w_base_ori);
    c.w_swing_pos = w->Double("w_swing_pos", 0.0, 1e6, "", c.w_swing_pos);
    c.w_swing_ori = w->Double("w_swing_ori", 0.0, 1e6, "", c.w_swing_ori);
    c.w_force = w->Double("w_force", 0.0, 1e3, "", c.w_force);
    c.w_moment = w->Double("w_moment", 0.0, 1e3, "", c.w_moment);
    c.w_posture = w->Double("w_posture", 0.0, 1e6, "", c.w_posture);
    c.w_arm_posture = w->Double("w_arm_posture", 0.0, 1e6, "", c.w_arm_posture);
    c.w_angular_momentum = w->Double("w_angular_momentum", 0.0, 1e6, "", c.w_angular_momentum);
    c.com.kp = w->Vector3("com_kp", 0.0, 1e4, "1/s^2", c.com.kp);
    c.com.kd = w->Vector3("com_kd", 0.0, 1e3, "1/s", c.com.kd);
    c.base_ori.kp = w->Vector3("base_ori_kp", 0.0, 1e4, "1/s^2", c.base_ori.kp);
    c.base_ori.kd = w->Vector3("base_ori_kd", 0.0, 1e3, "1/s", c.base_ori.kd);
    c.swing_pos.kp = w->Vector3("swing_kp", 0.0, 1e5, "1/s^2", c.swing_pos.kp);
    c.swing_pos.kd = w->Vector3("swing_kd", 0.0, 1e4, "1/s", c.swing_pos.kd);
    c.stance_damping = w->Double("stance_damping", 0.0, 1e3, "1/s", c.stance_damping);
    ReadGroups(*w, "kp_stance", 0.0, 5000.0, "N m/rad", &c.kp_stance);
    ReadGroups(*w, "kd_stance", 0.01, 200.0, "N m s/rad", &c.kd_stance);
    ReadGroups(*w, "kp_swing", 0.0, 5000.0, "N m/rad", &c.kp_swing);
    ReadGroups(*w, "kd_swing", 0.01, 200.0, "N m s/rad", &c.kd_swing);
    w->Finish();
  }
  if (auto m = top.OptionalMap("mpc")) {
    p->mpc.com_height = m->Double("com_height_m", 0.4, 1.0, "m", p->mpc.com_height);
    p->mpc.mu = m->Double("mu", 0.05, 2.0, "", p->mpc.mu);
    if (m->Has("latency_s"))
      throw core::ConfigError(
          "mpc.latency_s: no longer a fixed latency; lockstep models it from each solve's work: set "
          "mpc.latency_fixed_ms, mpc.latency_per_iteration_ms, mpc.latency_per_factorization_ms");
    p->mpc_latency.fixed_ms = m->Double("latency_fixed_ms", 0.0, 75.0, "ms", p->mpc_latency.fixed_ms);
    p->mpc_latency.per_iteration_ms = m->Double("latency_per_iteration_ms", 0.0, 20.0, "ms", p->mpc_latency.per_iteration_ms);
    p->mpc_latency.per_factorization_ms =
        m->Double("latency_per_factorization_ms", 0.0, 20.0, "ms", p->mpc_latency.per_factorization_ms);
    p->mpc_stale_s = m->Double("stale_s", 0.08, 2.0, "s", p->mpc_stale_s);
    p->mpc.weights.foot_xy = m->Double("w_foot_xy", 0.0, 1e6, "", p->mpc.weights.foot_xy);
    p->mpc.weights.foot_z = m->Double("w_foot_z", 0.0, 1e6, "", p->mpc.weights.foot_z);
    p->mpc.weights.com_height = m->Double("w_com_height", 0.0, 1e7, "", p->mpc.weights.com_height);
    p->mpc.weights.orientation = m->Double("w_orientation", 0.0, 1e7, "", p->mpc.weights.orientation);
    p->mpc.weights.tilt = m->Double("w_tilt", 0.0, 1e7, "", p->mpc.weights.tilt);
    p->mpc.weights.tilt_open_floor = m->Double("w_tilt_open_floor", 0.0, 1e7, "", p->mpc.weights.tilt_open_floor);
    p->mpc.weights.ang_vel = m->Double("w_ang_vel", 0.0, 1e7, "", p->mpc.weights.ang_vel);
    p->mpc.solver.max_iter_warm = m->Int("max_iter_warm", 1, 100, p->mpc.solver.max_iter_warm);
    p->mpc.solver.cold_start_after_failures =
        m->Int("cold_start_after_failures", 1, 100, p->mpc.solver.cold_start_after_failures);
    p->mpc.foothold_box_m = m->Double("foothold_box_m", -1.0, 2.0, "m", p->mpc.foothold_box_m);
    p->mpc.foothold_box_min_m = m->Double("foothold_box_min_m", 0.0, 2.0, "m", p->mpc.foothold_box_min_m);
    p->mpc.foothold_reach_mps = m->Double("foothold_reach_mps", 0.0, 10.0, "m/s", p->mpc.foothold_reach_mps);
    m->Finish();
  }
  if (auto f = top.OptionalMap("planner")) {
    p->planner_period_ticks = f->Int("period_ticks", 1, 1000, p->planner_period_ticks);
    p->planner_latency.fixed_us = f->Double("latency_fixed_us", 0.0, 1e5, "us", p->planner_latency.fixed_us);
    p->planner_latency.per_iteration_us =
        f->Double("latency_per_iteration_us", 0.0, 1e4, "us", p->planner_latency.per_iteration_us);
    p->planner_latency.per_inner_us = f->Double("latency_per_inner_us", 0.0, 1e4, "us", p->planner_latency.per_inner_us);
    p->planner.d_th_m = f->Double("d_th_m", 0.0, 1.0, "m", p->planner.d_th_m);
    p->planner.whole_body = f->Bool("whole_body", p->planner.whole_body);
    p->planner.predict_motion = f->Bool("predict_motion", p->planner.predict_motion);
    p->planner.side_choice = f->Bool("side_choice", p->planner.side_choice);
    p->planner.max_iterations = f->Int("max_iterations", 1, 1000, p->planner.max_iterations);
    // Relative-distance bounds (eq. 4-5), in the frame of the previous contact; |y| for the mirrored side.
    p->planner.rd_x_min_m = f->Double("rd_x_min_m", -0.5, 0.0, "m", p->planner.rd_x_min_m);
    p->planner.rd_x_max_m = f->Double("rd_x_max_m", 0.05, 0.6, "m", p->planner.rd_x_max_m);
    p->planner.rd_y_min_m = f->Double("rd_y_min_m", 0.05, 0.3, "m", p->planner.rd_y_min_m);
    p->planner.rd_y_max_m = f->Double("rd_y_max_m", 0.15, 0.6, "m", p->planner.rd_y_max_m);
    if (p->planner.rd_y_max_m < p->planner.rd_y_min_m + 0.05) {
      char what[96];
      std::snprintf(what, sizeof what, "= %g must be at least rd_y_min_m + 0.05 m (%g m)", p->planner.rd_y_max_m,
                    p->planner.rd_y_min_m + 0.05);
      f->Fail("rd_y_max_m", what);
    }
    f->Finish();
  }
  if (auto c = top.OptionalMap("capture")) {  // push recovery: capture-point step adjustment
    p->capture_enabled = c->Bool("enabled", p->capture_enabled);
    p->capture.gain = c->Double("gain", 0.0, 2.0, "", p->capture.gain);
    p->capture.deadband_m = c->Double("deadband_m", 0.0, 0.5, "m", p->capture.deadband_m);
    p->capture.max_steps = c->Int("max_steps", 1, 8, p->capture.max_steps);
    p->capture.max_advance_nodes = c->Int("max_advance_nodes", 0, 6, p->capture.max_advance_nodes);
    p->capture.min_swing_s = c->Double("min_swing_s", 0.15, 1.0, "s", p->capture.min_swing_s);
    p->capture.lateral_margin = c->Bool("lateral_margin", p->capture.lateral_margin);
    p->capture.lateral_trigger_m = c->Double("lateral_trigger_m", -0.1, 0.3, "m", p->capture.lateral_trigger_m);
    p->capture.lateral_margin_m = c->Double("lateral_margin_m", -0.1, 0.3, "m", p->capture.lateral_margin_m);
    p->capture.lateral_horizon_s = c->Double("lateral_horizon_s", 0.1, 1.5, "s", p->capture.lateral_horizon_s);
    p->capture.viability = c->Bool("viability", p->capture.viability);
    p->capture.viability_open_floor = c->Bool("viability_open_floor", p->capture.viability_open_floor);
    p->capture.viability_timing = c->Bool("viability_timing", p->capture.viability_timing);
    p->capture.timing_outside_m = c->Double("timing_outside_m", 0.0, 0.5, "m", p->capture.timing_outside_m);
    p->capture.timing_cop_y_m = c->Double("timing_cop_y_m", 0.0, 0.1, "m", p->capture.timing_cop_y_m);
    p->capture.viability_back_m = c->Double("viability_back_m", 0.0, 0.5, "m", p->capture.viability_back_m);
    p->capture.viability_front_m = c->Double("viability_front_m", 0.0, 0.5, "m", p->capture.viability_front_m);
    p->capture.viability_inside_m = c->Double("viability_inside_m", 0.0, 0.5, "m", p->capture.viability_inside_m);
    p->capture.viability_outside_m = c->Double("viability_outside_m", 0.0, 0.5, "m", p->capture.viability_outside_m);
    p->capture.cop_x_m = c->Double("cop_x_m", 0.0, 0.15, "m", p->capture.cop_x_m);
    p->capture.cop_y_m = c->Double("cop_y_m", 0.0, 0.1, "m", p->capture.cop_y_m);
    c->Finish();
  }
  if (auto d = top.OptionalMap("detour")) {  // goal walks: the way around a standing obstacle
    p->detour_enabled = d->Bool("enabled", p->detour_enabled);
    p->detour.clearance_m = d->Double("clearance_m", 0.0, 2.0, "m", p->detour.clearance_m);
    p->detour.max_speed_mps = d->Double("max_speed_mps", 0.0, 1.0, "m/s", p->detour.max_speed_mps);
    p->detour.spacing_m = d->Double("spacing_m", 0.05, 1.0, "m", p->detour.spacing_m);
    p->detour.switch_gain_m = d->Double("switch_gain_m", 0.0, 5.0, "m", p->detour.switch_gain_m);
    p->detour.merge_overlapping = d->Bool("merge_overlapping", p->detour.merge_overlapping);
    d->Finish();
  }
  if (auto w = top.OptionalMap("wait")) {  // goal walks: step in place while a moving obstacle leaves no safe plan
    p->wait_enabled = w->Bool("enabled", p->wait_enabled);
    p->wait_max_steps = w->Int("max_steps", 1, 30, p->wait_max_steps);
    p->wait_near_m = w->Double("near_m", 0.0, 10.0, "m", p->wait_near_m);
    p->retreat.enabled = w->Bool("retreat", p->retreat.enabled);
    p->retreat.margin_m = w->Double("retreat_margin_m", 0.0, 2.0, "m", p->retreat.margin_m);
    p->retreat.horizon_s = w->Double("retreat_horizon_s", 0.1, 10.0, "s", p->retreat.horizon_s);
    p->retreat.max_m = w->Double("retreat_max_m", 0.05, 2.0, "m", p->retreat.max_m);
    p->retreat.min_m = w->Double("retreat_min_m", 0.0, p->retreat.max_m, "m", p->retreat.min_m);
    p->retreat.max_swing_phase = w->Double("retreat_swing_phase", 0.0, 0.8, "", p->retreat.max_swing_phase);
    p->retreat.step_time_s = w->Double("retreat_step_time_s", 0.45, 2.0, "s", p->retreat.step_time_s);
    const double nodes = p->retreat.step_time_s / p->mpc.dt;
    if (std::fabs(nodes - std::round(nodes)) > 1e-6) {
      char what[128];
      std::snprintf(what, sizeof what, "= %g must be a whole number of MPC nodes (mpc dt %g s)", p->retreat.step_time_s,
                    p->mpc.dt);
      w->Fail("retreat_step_time_s", what);
    }
    w->Finish();
  }
  if (auto g = top.OptionalMap("goal_walk")) {  // goal walks: the shape of the footsteps
    const footstep::GoalGaitParams d;
    p->goal_sideways_out_m = g->Double("sideways_out_m", d.max_sideways_m, d.reach.y_max_m - d.step_width_m, "m",
                                       p->goal_sideways_out_m);
    g->Finish();
  }
  if (auto g = top.OptionalMap("gait")) {
    p->swing_height_m = g->Double("swing_height_m", 0.0, 0.3, "m", p->swing_height_m);
    p->swing_sink_m = g->Double("swing_sink_m", 0.0, 0.05, "m", p->swing_sink_m);
    p->swing_retarget_accel_mps2 =
        g->Double("swing_retarget_accel_mps2", 0.0, 1000.0, "m/s^2", p->swing_retarget_accel_mps2);
    p->swing_mpc_foothold_check = g->Bool("swing_mpc_foothold_check", p->swing_mpc_foothold_check);
    p->swing_clamp_to_reach = g->Bool("swing_clamp_to_reach", p->swing_clamp_to_reach);
    g->Finish();
  }
  top.Finish();
}

void ApplyParamsFile(const std::string& path, ControllerParams* params) {
  std::ifstream in(path);
  if (!in) throw core::ConfigError("--config: cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  ApplyParamsYaml(ss.str(), path, params);
}

RobotSetup LoadRobotSetup(const std::string& model_file, const std::string& params_file) {
  RobotSetup s;
  s.desc = config::LoadUrdf(model_file);
  s.params = DefaultParams(s.desc);
  if (!params_file.empty()) ApplyParamsFile(params_file, &s.params);
  return s;
}

}  // namespace strider::firmware
