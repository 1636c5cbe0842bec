// SPDX-License-Identifier: MIT
#include "control/locomotion/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "control/core/status.hpp"
#include "control/footstep/capture_step.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/mpc/contact_schedule.hpp"
#include "control/mpc/plan_interpolation.hpp"

namespace strider::locomotion {
namespace {

using core::Vec3;

core::ConfigVector ConfigFrom(const Vec3& p, const core::Quat& q, const core::ActuatedVector& joints) {
  model::ReducedConfigVector qr;
  qr.head<3>() = p;
  qr.segment<4>(3) = q.coeffs();
  qr.tail<core::kNumActuated>() = joints;
  return model::ExpandConfiguration(qr);
}

core::VelocityVector VelocityFrom(const Vec3& v_B, const Vec3& w_B, const core::ActuatedVector& qd) {
  core::ReducedVector vr;
  vr.head<3>() = v_B;
  vr.segment<3>(3) = w_B;
  vr.tail<core::kNumActuated>() = qd;
  return model::ExpandVelocity(vr);
}

double Yaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

constexpr double kInf = std::numeric_limits<double>::infinity();

double MicrosSince(std::chrono::steady_clock::time_point t0) noexcept {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void Controller::Init(const core::RobotDescription& desc, const ControllerParams& params, MpcClient* mpc,
                      PlannerClient* planner) {
  p_ = params;
  mpc_ = mpc;
  mpc_completed_ = 0;
  if (!(p_.rate_hz >= 100.0 && p_.rate_hz <= 4000.0))
    throw core::ConfigError("control.rate_hz = " + std::to_string(p_.rate_hz) + " is out of range [100, 4000] Hz");
  if (model_.Init(desc) != core::Status::kOk)
    throw core::ConfigError("robot model: " + std::string(model_.init_error()));
  left_sole_ = model_.FrameIndex("l_foot_contact");
  right_sole_ = model_.FrameIndex("r_foot_contact");
  torso_ = model_.FrameIndex("torso_link");
  if (left_sole_ < 0 || right_sole_ < 0 || torso_ < 0)
    throw core::ConfigError("robot model: needs frames l_foot_contact, r_foot_contact and torso_link");
  const int imu = desc.FindFrame("torso_imu");
  if (imu < 0 || desc.frames[static_cast<std::size_t>(imu)].body != 0)
    throw core::ConfigError("robot model: needs frame torso_imu on the torso");

  p_.stand.left_sole_frame = left_sole_;
  p_.stand.right_sole_frame = right_sole_;
  if (stand_.Init(p_.stand) != core::Status::kOk)
    throw core::ConfigError("stand: gains must be finite, kp >= 0, kd > 0, tau_limit > 0");
  p_.wbc.left_sole_frame = left_sole_;
  p_.wbc.right_sole_frame = right_sole_;
  p_.wbc.torso_frame = torso_;
  p_.wbc.dt = 1.0 / p_.rate_hz;
  if (wbc_.Init(p_.wbc) != core::Status::kOk)
    throw core::ConfigError("wbc: invalid parameters (mu > 0, fz_max > fz_min >= 0, positive limits and kd)");

  const core::Transform& X_BI = desc.frames[static_cast<std::size_t>(imu)].X_BF;
  p_.estimator.R_IB = core::Quat(X_BI.R.transpose()).normalized();
  p_.estimator.p_BI = X_BI.p;
  p_.estimator.dt = 1.0 / p_.rate_hz;
  if (estimator_.Init(p_.estimator) != core::Status::kOk)
    throw core::ConfigError("estimator: noise levels must be > 0 and dt in (0, 0.05] s");
  if (planner != nullptr) {
    planner_ = planner;
  } else {
    inline_planner_.Init(p_.planner);
    planner_ = &inline_planner_;
  }
  if (p_.planner_period_ticks < 1) throw core::ConfigError("planner.period_ticks must be >= 1");
  {
    // The MPC keeps a free foothold within +-foothold_box_m (x and y) of the target it was given: a foothold
    // farther than the box's half-diagonal (plus 2 cm) from the current target belongs to an earlier one.
    const double box = p_.mpc.foothold_box_m;
    swing_.Init(SwingConfig{p_.swing_height_m, p_.swing_sink_m, p_.swing_freeze_fraction,
                            p_.swing_retarget_accel_mps2,
                            p_.swing_mpc_foothold_check && box > 0.0 ? std::sqrt(2.0) * box + 0.02 : 0.0,
                            p_.swing_clamp_to_reach, p_.capture.reach});
  }
  if (!(p_.mpc_stale_s > p_.mpc.dt)) throw core::ConfigError("mpc.stale_s must exceed the node time mpc.dt");
  p_.capture.omega = std::sqrt(model::kGravity / p_.mpc.com_height);
  p_.capture.node_s = p_.mpc.dt;  // step-timing advances in whole MPC nodes
  if (footstep::ValidateDetour(p_.detour) != core::Status::kOk)
    throw core::ConfigError("detour: clearance_m, max_speed_mps, switch_gain_m must be finite and >= 0, spacing_m > 0.01 m");
  if (p_.wait_max_steps < 1 || !(p_.wait_near_m >= 0.0)) throw core::ConfigError("wait: max_steps >= 1, near_m >= 0");
  if (footstep::ValidateRetreat(p_.retreat) != core::Status::kOk)
    throw core::ConfigError("wait: retreat_margin_m >= 0, retreat_horizon_s > 0, retreat_max_m > 0, 0 <= "
                            "retreat_min_m <= retreat_max_m, retreat_swing_phase in [0, 1], retreat_step_time_s > 0");
  {
    const double nodes = p_.retreat.step_time_s / p_.mpc.dt;
    if (std::fabs(nodes - std::round(nodes)) > 1e-6)
      throw core::ConfigError("wait: retreat_step_time_s must be a whole number of MPC nodes (mpc dt " +
                              std::to_string(p_.mpc.dt) + " s)");
    // The goal walk's double stance is two nodes (Command).
    if (p_.retreat.step_time_s - 2.0 * p_.mpc.dt < p_.capture.min_swing_s - 1e-9)
      throw core::ConfigError("wait: retreat_step_time_s must leave a swing of capture.min_swing_s after the double "
                              "stance (2 MPC nodes)");
  }
  footstep::GoalGaitParams gait;
  gait.max_sideways_out_m = p_.goal_sideways_out_m;
  if (footstep::ValidateGoalGait(gait) != core::Status::kOk)
    throw core::ConfigError("goal_walk.sideways_out_m = " + std::to_string(p_.goal_sideways_out_m) +
                            " must keep the widest stance inside the reach: at most " +
                            std::to_string(gait.reach.y_max_m - gait.step_width_m) + " m");
  detour_memory_.Clear();
}

void Controller::KinematicInput(const TickInput& in, estimation::EstimatorInput* e) noexcept {
  // Base-relative leg kinematics: the model evaluated with the base at the origin and at rest.
  const core::ConfigVector q_rel = ConfigFrom(Vec3::Zero(), core::Quat::Identity(), q_meas_);
  const core::VelocityVector v_rel = VelocityFrom(Vec3::Zero(), Vec3::Zero(), qd_meas_);
  (void)kin_.Update(q_rel, v_rel);
  const std::array<int, 2> sole{left_sole_, right_sole_};
  for (std::size_t f = 0; f < 2; ++f) {
    e->p_BF[f] = kin_.FramePose(sole[f]).p;
    e->v_BF[f] = kin_.FrameVelocity(sole[f], Vec3::Zero()).head<3>();
  }
  e->quat_WI = core::Quat(in.imu->quat_WI(3), in.imu->quat_WI(0), in.imu->quat_WI(1), in.imu->quat_WI(2));
  e->w_I = in.imu->w_I;
  e->a_I = in.imu->a_I;
  for (int f = 0; f < 2; ++f) {
    const auto i = static_cast<std::size_t>(f);
    e->stance[i] = walking_ ? mpc::EvalFootReference(planned_, f, in.t).stance : true;
    // With estimator.load_trust, a stance foot is trusted by the normal force the WBC last commanded to it (a
    // lightly loaded foot slides); before the WBC has run (standing) both feet are.
    e->trust[i] = walking_ && wbc_force_valid_ ? estimation::StanceTrust(p_.estimator, wbc_out_.foot_force[i].z())
                                               : 1.0;
  }
}

core::Status Controller::Start(const TickInput& in) {
  for (int a = 0; a < core::kNumActuated; ++a) {
    q_meas_(a) = in.joints->joint[static_cast<std::size_t>(a)].q;
    qd_meas_(a) = 0.0;
  }
  wbc_force_valid_ = false;
  estimation::EstimatorInput e;
  KinematicInput(in, &e);
  // World frame: origin below the sole midpoint, soles on z = 0.
  const core::Quat q_WB = (e.quat_WI * p_.estimator.R_IB).normalized();
  const Eigen::Matrix3d R = q_WB.toRotationMatrix();
  const Vec3 mid = 0.5 * (R * e.p_BF[0] + R * e.p_BF[1]);
  const Vec3 p_WB(-mid.x(), -mid.y(), -mid.z());
  // Where the base stands over its stance (the goal of a walk is the base's pose; its footsteps need the stance's).
  base_to_stance_B_ = (R.transpose() * (-p_WB)).head<2>();  // the stance midpoint is the origin
  const core::Status s = estimator_.Reset(e, p_WB, Vec3::Zero());
  if (s != core::Status::kOk) return s;
  // Standing plan until a walk is set: both feet where they are, forever.
  nominal_ = core::ContactPlan{};
  nominal_.count = 2;
  for (int f = 0; f < 2; ++f) {
    auto& c = nominal_.contact[static_cast<std::size_t>(f)];
    c.foot = static_cast<std::uint8_t>(f);
    c.p_WS = p_WB + R * e.p_BF[static_cast<std::size_t>(f)];
    c.p_WS.z() = 0.0;
    c.yaw = Yaw(R);
  }
  nominal_.swing_height = p_.swing_height_m;
  planned_ = nominal_;
  ++walk_seq_;
  next_mpc_t_ = in.t;
  if (walk_scheduled_) {
    const core::Status w = SetWalk(scheduled_walk_);
    if (w != core::Status::kOk) return w;
  }
  return Estimate(in);
}

void Controller::ScheduleWalk(const footstep::NominalParams& walk) {
  if (footstep::ValidateNominalParams(walk) != core::Status::kOk)
    throw core::ConfigError("walk: invalid footstep parameters (steps, step_length_m, step_width_m, step_time_s, "
                            "start_s out of the generator's range)");
  scheduled_walk_ = walk;
  walk_scheduled_ = true;
}

core::Status Controller::SetWalk(const footstep::NominalParams& walk) {
  footstep::NominalParams w = walk;
  const Vec3 mid = 0.5 * (nominal_.contact[0].p_WS + nominal_.contact[1].p_WS);
  w.start_x_m = mid.x();
  w.start_y_m = mid.y();
  w.swing_height_m = p_.swing_height_m;
  core::ContactPlan plan;
  const core::Status s = footstep::GenerateNominalPlan(w, &plan);
  if (s != core::Status::kOk) return s;
  // Keep the measured initial stance.
  for (int f = 0; f < 2; ++f) {
    const auto i = static_cast<std::size_t>(f);
    for (int k = 0; k < 2; ++k)
      if (plan.contact[static_cast<std::size_t>(k)].foot == f) plan.contact[static_cast<std::size_t>(k)].p_WS = nominal_.contact[i].p_WS;
  }
  plan.seq = nominal_.seq + 1;
  nominal_ = plan;
  planned_ = plan;
  ++walk_seq_;
  walking_ = true;
  walk_status_.phase = plan.count > 2 ? WalkPhase::kWalking : WalkPhase::kIdle;
  // Snapshots on the gait's node grid (the schedule changes exactly at node boundaries).
  const double dt = p_.mpc.dt;
  const double k = std::ceil((next_mpc_t_ - w.start_s) / dt - 1e-9);
  next_mpc_t_ = w.start_s + k * dt;
  return core::Status::kOk;
}

void Controller::ScheduleGoal(const WalkCommand& walk, double start_s) {
  if (walk.kind != WalkCommand::Kind::kGoal || !walk.goal.allFinite() || !std::isfinite(start_s) || start_s < 0.0)
    throw core::ConfigError("walk.goal: needs a finite goal [x, y, yaw] and start_s >= 0");
  if (!(walk.step_time_s > 3.0 * p_.mpc.dt) || walk.step_time_s > 3.0)
    throw core::ConfigError("walk.step_time_s = " + std::to_string(walk.step_time_s) + " must be in (" +
                            std::to_string(3.0 * p_.mpc.dt) + ", 3] s (double stance + at least one node)");
  if (!(walk.max_step_length_m >= 0.05) || walk.max_step_length_m > goal_gait_.reach.x_max_m)
    throw core::ConfigError("walk.max_step_length_m = " + std::to_string(walk.max_step_length_m) +
                            " must be in [0.05, " + std::to_string(goal_gait_.reach.x_max_m) + "] m");
  scheduled_goal_ = walk;
  scheduled_goal_s_ = start_s;
  goal_scheduled_ = true;
}

Vec3 Controller::StanceGoal(const Vec3& base_goal) const noexcept {
  const double c = std::cos(base_goal.z()), s = std::sin(base_goal.z());
  return Vec3(base_goal.x() + c * base_to_stance_B_.x() - s * base_to_stance_B_.y(),
              base_goal.y() + s * base_to_stance_B_.x() + c * base_to_stance_B_.y(), base_goal.z());
}

void Controller::ResetStance() noexcept {
  core::ContactPlan st{};
  st.count = 2;
  for (int f = 0; f < 2; ++f) {
    core::Contact c{};
    for (int k = 0; k < nominal_.count; ++k)
      if (nominal_.contact[static_cast<std::size_t>(k)].foot == f) c = nominal_.contact[static_cast<std::size_t>(k)];
    c.foot = static_cast<std::uint8_t>(f);
    c.p_WS.head<2>() = tel_.foot[static_cast<std::size_t>(f)].head<2>();
    c.t_touchdown = -kInf;
    c.t_liftoff = kInf;
    st.contact[static_cast<std::size_t>(f)] = c;
  }
  st.seq = nominal_.seq + 1;
  st.swing_height = p_.swing_height_m;
  nominal_ = st;
}

void Controller::StopAtNextTouchdown(double t) noexcept {
  // End the plan at the first touchdown after t: that foot and the other one's current contact stay for good.
  for (core::ContactPlan* plan : {&nominal_, &planned_}) {
    int last = -1;
    for (int k = 0; k < plan->count; ++k)
      if (plan->contact[static_cast<std::size_t>(k)].t_touchdown > t) {
        last = k;
        break;
      }
    if (last < 0) continue;
    plan->count = last + 1;
    for (int k = 0; k <= last; ++k) {
      core::Contact& ct = plan->contact[static_cast<std::size_t>(k)];
      if (ct.t_liftoff > plan->contact[static_cast<std::size_t>(last)].t_touchdown) ct.t_liftoff = kInf;
    }
    plan->contact[static_cast<std::size_t>(last)].t_liftoff = kInf;
    for (int k = last + 1; k < core::kMaxContacts; ++k) plan->contact[static_cast<std::size_t>(k)] = core::Contact{};
    ++plan->seq;
  }
  ++walk_seq_;
  goal_walk_ = false;
  walk_status_.phase = WalkPhase::kStopping;
}

core::Status Controller::Command(const WalkCommand& c, double t) noexcept {
  using Kind = WalkCommand::Kind;
  if (!std::isfinite(t) || !c.goal.allFinite() || !c.velocity.allFinite() || !std::isfinite(c.step_time_s) ||
      !std::isfinite(c.max_step_length_m) || !std::isfinite(c.timeout_s) || c.max_steps < 0 || c.timeout_s < 0.0)
    return core::Status::kInvalidInput;
  const bool both_down = walk_status_.phase == WalkPhase::kIdle;
  if (c.kind == Kind::kStop) {
    if (walk_status_.phase != WalkPhase::kWalking) return core::Status::kOk;  // nothing under way: already stopped
    StopAtNextTouchdown(t);
    ++walk_status_.commands;
    return core::Status::kOk;
  }
  if (c.kind != Kind::kGoal && c.kind != Kind::kVelocity) return core::Status::kInvalidInput;
  if (!(c.step_time_s > 3.0 * p_.mpc.dt) || c.step_time_s > 3.0) return core::Status::kInvalidInput;
  if (!both_down && c.kind == Kind::kGoal && goal_walk_ && walk_status_.phase == WalkPhase::kWalking &&
      c.step_time_s == goal_cmd_.step_time_s) {
    // A new goal during a goal walk: the footsteps after the next touchdown go to it (the swing under way lands
    // where it was going). The step limit starts again from here.
    if (!(c.max_step_length_m >= 0.05)) return core::Status::kInvalidInput;
    stance_goal_ = StanceGoal(c.goal);
    detour_memory_.Clear();
    waits_in_row_ = 0;
    waiting_ = false;
    goal_gait_.max_forward_m = std::min(c.max_step_length_m, goal_gait_.reach.x_max_m);
    goal_cmd_ = c;
    goal_t0_ = t;
    goal_steps_at_start_ = walk_status_.steps_taken;
    const double d = std::hypot(c.goal.x() - state_.q(0), c.goal.y() - state_.q(1));
    goal_max_steps_ = c.max_steps > 0 ? c.max_steps
                                      : static_cast<int>(std::min(2.0 * (2.0 * M_PI / goal_gait_.max_turn_rad +
                                                                         d / goal_gait_.max_forward_m), 1e6)) + 16;
    walk_status_.goal = c.goal;
    walk_status_.goal_reached = false;
    walk_status_.goal_unreachable = false;
    ++walk_status_.commands;
    return core::Status::kOk;
  }
  if (!both_down) return core::Status::kWouldBlock;
  ResetStance();
  if (c.kind == Kind::kGoal) {
    // Footsteps from the measured stance to the goal pose, regenerated at every touchdown (ContinueGoalWalk).
    footstep::GoalGaitParams g;
    g.step_time_s = c.step_time_s;
    g.double_stance_s = 2.0 * p_.mpc.dt;
    if (!(c.max_step_length_m >= 0.05)) return core::Status::kInvalidInput;
    g.max_forward_m = std::min(c.max_step_length_m, g.reach.x_max_m);
    g.max_sideways_out_m = p_.goal_sideways_out_m;
    g.ground_z_m = 0.0;
    if (footstep::ValidateGoalGait(g) != core::Status::kOk) return core::Status::kInvalidInput;
    const core::Contact& left = nominal_.contact[core::kLeft];
    const core::Contact& right = nominal_.contact[core::kRight];
    const std::uint8_t first = footstep::FirstSwingFoot(left, right, c.goal);
    // One node from now, on the MPC's node grid (which the grid of snapshots then follows).
    const double t0 = std::max(next_mpc_t_, t) + p_.mpc.dt;
    core::ContactPlan plan;
    footstep::GoalPlanInfo info;
    const Vec3 stance_goal = StanceGoal(c.goal);
    if (footstep::GoalPlan(g, first == core::kLeft ? left : right, first == core::kLeft ? right : left, t0,
                           stance_goal, &plan, &info) != core::Status::kOk)
      return core::Status::kInvalidInput;
    stance_goal_ = stance_goal;
    detour_memory_.Clear();
    waits_in_row_ = 0;
    waiting_ = false;
    walk_plan_unsafe_ = false;
    walk_status_.goal = c.goal;
    walk_status_.goal_unreachable = false;
    walk_status_.goal_steps = 0;
    walk_status_.active = c.kind;
    ++walk_status_.commands;
    goal_gait_ = g;
    goal_cmd_ = c;
    goal_t0_ = t;
    goal_steps_at_start_ = walk_status_.steps_taken;
    // Step limit: the command's, else twice turn-walk-turn from here plus 16.
    const Vec3 mid = 0.5 * (left.p_WS + right.p_WS);
    const double d = std::hypot(c.goal.x() - mid.x(), c.goal.y() - mid.y());
    const double bearing = d > 1e-6 ? std::atan2(c.goal.y() - mid.y(), c.goal.x() - mid.x()) : c.goal.z();
    const double n_est = (std::fabs(footstep::WrapAngle(bearing - left.yaw)) +
                          std::fabs(footstep::WrapAngle(c.goal.z() - bearing))) / g.max_turn_rad +
                         d / g.max_forward_m;
    goal_max_steps_ = c.max_steps > 0 ? c.max_steps : static_cast<int>(std::min(2.0 * n_est, 1e6)) + 16;
    if (info.steps == 0) {  // already there
      walk_status_.goal_reached = true;
      walk_status_.active = Kind::kNone;
      goal_walk_ = false;
      return core::Status::kOk;
    }
    walk_status_.goal_reached = false;
    plan.seq = nominal_.seq + 1;
    plan.swing_height = p_.swing_height_m;
    nominal_ = plan;
    planned_ = plan;
    ++walk_seq_;
    walking_ = true;
    goal_walk_ = true;
    walk_status_.phase = WalkPhase::kWalking;
    const double k = std::ceil((next_mpc_t_ - t0) / p_.mpc.dt - 1e-9);
    next_mpc_t_ = t0 + k * p_.mpc.dt;
    return core::Status::kOk;
  }
  // A straight walk from the measured stance along the commanded velocity.
  const double heading = nominal_.contact[0].yaw;
  footstep::NominalParams w;
  w.step_time_s = c.step_time_s;
  w.double_stance_s = 2.0 * p_.mpc.dt;
  w.step_width_m = (tel_.foot[0] - tel_.foot[1]).head<2>().norm();
  const double v = c.velocity.head<2>().norm();
  w.start_yaw_rad = heading + std::atan2(c.velocity.y(), c.velocity.x());
  w.step_length_m = std::min(v * c.step_time_s, c.max_step_length_m);
  w.steps = core::kMaxContacts - 2;
  // Start on the MPC's node grid, one node from now.
  w.start_s = std::max(next_mpc_t_, t) + p_.mpc.dt;
  const core::Status s = SetWalk(w);
  if (s != core::Status::kOk) return s;
  goal_walk_ = false;
  walk_status_.active = c.kind;
  walk_status_.phase = WalkPhase::kWalking;
  ++walk_status_.commands;
  return core::Status::kOk;
}

void Controller::ContinueGoalWalk(int foot, double t) noexcept {
  if (!goal_walk_ || walk_status_.phase != WalkPhase::kWalking) return;
  const int k = core::StandingContact(nominal_, foot, t, 1e-9);  // the contact that just landed
  int o = -1;  // the other foot's stance contact
  for (int j = 0; j < k; ++j)
    if (nominal_.contact[static_cast<std::size_t>(j)].foot != foot) o = j;
  if (k < 0 || o < 0) return;
  walk_status_.goal_steps = walk_status_.steps_taken - goal_steps_at_start_;
  const bool over_steps = walk_status_.goal_steps >= goal_max_steps_;
  const bool over_time = goal_cmd_.timeout_s > 0.0 && t - goal_t0_ > goal_cmd_.timeout_s;
  const Eigen::Vector2d mid = 0.5 * (nominal_.contact[static_cast<std::size_t>(o)].p_WS.head<2>() +
                                     nominal_.contact[static_cast<std::size_t>(k)].p_WS.head<2>());
  core::ContactPlan plan;
  footstep::GoalPlanInfo info;
  // Wait: no safe plan for the walk's footsteps while an obstacle nearby moves: steps in place until every such
  // obstacle has stopped (at most wait_max_steps in a row), then on toward the goal.
  const bool moving_near = p_.wait_enabled && MovingObstacleNear(mid);
  const bool wait = !over_steps && !over_time && moving_near && (waiting_ || walk_plan_unsafe_) &&
                    waits_in_row_ < p_.wait_max_steps;
  if (wait) {
    // With the retreat on, standing in a moving obstacle's predicted sweep, the wait's steps go back out of it
    // (detour.hpp); otherwise (back 0) they are steps in place.
    const core::Contact& cn = nominal_.contact[static_cast<std::size_t>(o)];
    const core::Contact& ck = nominal_.contact[static_cast<std::size_t>(k)];
    Eigen::Vector2d d;
    const double back = SweepBack(cn, ck, mid, &d);
    if (footstep::RetreatPlan(RetreatGait(back), goal_gait_.reach, cn, ck, ck.t_touchdown, d, 4, &plan) ==
        core::Status::kOk) {
      BeginWaitStep(plan, back);
      return;
    }
  }
  if (!moving_near) waits_in_row_ = 0;  // a wait that ran out is not started again while the obstacle still moves
  waiting_ = false;
  walk_plan_unsafe_ = false;  // the new footsteps are the planner's to judge
  // The way around a standing obstacle that blocks the stance midpoint's line to the goal (detour.hpp).
  footstep::Route route;
  const footstep::Route* via = nullptr;
  if (p_.detour_enabled && obstacles_.count > 0) {
    if (footstep::DetourRoute(p_.detour, mid, stance_goal_.head<2>(), obstacles_, &detour_memory_, &route) ==
            core::Status::kOk &&
        route.count > 0) {
      via = &route;
      ++tel_.detour_routes;
    }
    tel_.detour_side_switches = detour_memory_.side_switches;
  }
  if (over_steps || over_time ||
      footstep::GoalPlan(goal_gait_, nominal_.contact[static_cast<std::size_t>(o)],
                         nominal_.contact[static_cast<std::size_t>(k)],
                         nominal_.contact[static_cast<std::size_t>(k)].t_touchdown, stance_goal_, &plan,
                         &info, via) != core::Status::kOk) {
    StopAtNextTouchdown(t);  // give up: stand at the next touchdown
    walk_status_.goal_unreachable = true;
    return;
  }
  AdoptGoalPlan(plan);
}

void Controller::AdoptGoalPlan(core::ContactPlan plan) noexcept {
  plan.seq = nominal_.seq + 1;
  plan.swing_height = p_.swing_height_m;
  // Until the planner's next reply, the planned contacts that survive keep the planner's positions.
  const core::ContactPlan& old = planned_;
  core::ContactPlan next = plan;
  for (int j = 2; j < next.count; ++j) {
    core::Contact& c = next.contact[static_cast<std::size_t>(j)];
    for (int i = 0; i < old.count; ++i) {
      const core::Contact& q = old.contact[static_cast<std::size_t>(i)];
      if (q.foot == c.foot && std::fabs(q.t_touchdown - c.t_touchdown) <= 1e-6) c.p_WS.head<2>() = q.p_WS.head<2>();
    }
  }
  next.seq = planned_.seq + 1;
  nominal_ = plan;
  planned_ = next;
  ++walk_seq_;  // planner replies in flight were for the old sequence
}

double Controller::SweepBack(const core::Contact& a, const core::Contact& b, const Eigen::Vector2d& mid,
                             Eigen::Vector2d* d) const noexcept {
  const double heading = footstep::MidlineYaw(a, b);
  const double back = footstep::SweepRetreat(p_.retreat, mid, heading, obstacles_, p_.detour.max_speed_mps);
  *d = -back * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  return back;
}

void Controller::BeginWaitStep(const core::ContactPlan& plan, double back) noexcept {
  waiting_ = true;
  ++waits_in_row_;
  ++tel_.wait_steps;
  if (back > 0.0) {
    ++tel_.retreats;
    tel_.retreat_max_m = std::max(tel_.retreat_max_m, back);
  }
  AdoptGoalPlan(plan);
}

footstep::GoalGaitParams Controller::RetreatGait(double back) const noexcept {
  footstep::GoalGaitParams g = goal_gait_;
  if (back > 0.0) g.step_time_s = p_.retreat.step_time_s;  // Init: a swing of at least capture.min_swing_s
  return g;
}

void Controller::RetreatMidSwing(double t) noexcept {
  if (!goal_walk_ || walk_status_.phase != WalkPhase::kWalking || !p_.wait_enabled || !p_.retreat.enabled ||
      waiting_ || !walk_plan_unsafe_ || waits_in_row_ >= p_.wait_max_steps)
    return;
  int swing = -1;
  for (int f = 0; f < 2; ++f)
    if (core::StandingContact(nominal_, static_cast<std::uint8_t>(f), t, 1e-9) < 0) swing = f;
  if (swing < 0) return;  // double stance: the next touchdown's ContinueGoalWalk decides
  const int o = core::StandingContact(nominal_, static_cast<std::uint8_t>(1 - swing), t, 1e-9);
  int j = -1, jl = -1;  // the swing's landing contact and the contact it lifted off from
  for (int i = 0; i < nominal_.count; ++i) {
    const core::Contact& c = nominal_.contact[static_cast<std::size_t>(i)];
    if (c.foot != swing) continue;
    if (c.t_touchdown > t) {
      j = i;
      break;
    }
    jl = i;
  }
  if (o < 0 || j < 0 || jl < 0) return;
  const core::Contact& cs = nominal_.contact[static_cast<std::size_t>(o)];
  const core::Contact& cl = nominal_.contact[static_cast<std::size_t>(jl)];
  const core::Contact& cj = nominal_.contact[static_cast<std::size_t>(j)];
  const double swing_s = cj.t_touchdown - cl.t_liftoff;
  if (!(swing_s > 0.0) || (t - cl.t_liftoff) / swing_s > p_.retreat.max_swing_phase) return;
  const Eigen::Vector2d mid = 0.5 * (cs.p_WS.head<2>() + cl.p_WS.head<2>());
  if (!MovingObstacleNear(mid)) return;
  Eigen::Vector2d d;
  const double back = SweepBack(cs, cl, mid, &d);
  if (!(back > 0.0)) return;
  // The swing under way lands where it lifted off, moved back by up to one reach step, within reach of the stance.
  core::Contact land = cj;
  land.p_WS = cl.p_WS;
  land.yaw = cl.yaw;
  land.p_WS.head<2>() += d * std::min(1.0, std::fabs(goal_gait_.reach.x_min_m) / back);
  (void)footstep::ClampToReach(goal_gait_.reach, cs, &land);
  const Eigen::Vector2d rest = d - (land.p_WS.head<2>() - cl.p_WS.head<2>());
  core::ContactPlan plan;
  if (footstep::RetreatPlan(RetreatGait(back), goal_gait_.reach, cs, land, cj.t_touchdown, rest, 4, &plan) !=
      core::Status::kOk)
    return;
  BeginWaitStep(plan, back);
}

bool Controller::MovingObstacleNear(const Eigen::Vector2d& p) const noexcept {
  for (int i = 0; i < obstacles_.count; ++i) {
    const core::ObstacleState& ob = obstacles_.obstacle[static_cast<std::size_t>(i)];
    if (ob.v_WO.head<2>().norm() > p_.detour.max_speed_mps &&
        (ob.p_WO.head<2>() - p).norm() - footstep::FootprintRadius(ob) < p_.wait_near_m)
      return true;
  }
  return false;
}

void Controller::UpdateWalkStatus(double t) noexcept {
  WalkStatus& w = walk_status_;
  w.walk_end_s = walk_end_s();
  const Vec3 base = state_.q.head<3>();
  w.goal_distance_m = std::hypot(w.goal.x() - base.x(), w.goal.y() - base.y());
  const core::Quat q_WB(state_.q(6), state_.q(3), state_.q(4), state_.q(5));
  w.goal_yaw_error_rad = std::remainder(w.goal.z() - Yaw(q_WB.toRotationMatrix()), 2.0 * M_PI);
  if (w.active == WalkCommand::Kind::kGoal) w.goal_steps = w.steps_taken - goal_steps_at_start_;
  if (w.phase != WalkPhase::kIdle && t >= w.walk_end_s) {
    w.phase = WalkPhase::kIdle;
    goal_walk_ = false;
    if (w.active == WalkCommand::Kind::kGoal)
      w.goal_reached = w.goal_distance_m <= kGoalTolerance_m && std::fabs(w.goal_yaw_error_rad) <= kGoalTolerance_rad;
    w.active = WalkCommand::Kind::kNone;
  }
}

double Controller::walk_end_s() const noexcept {
  if (!walking_ || nominal_.count == 0) return std::numeric_limits<double>::infinity();
  return nominal_.contact[static_cast<std::size_t>(nominal_.count - 1)].t_touchdown;
}

core::Status Controller::Estimate(const TickInput& in) noexcept {
  ++tick_;
  for (int a = 0; a < core::kNumActuated; ++a) {
    q_meas_(a) = in.joints->joint[static_cast<std::size_t>(a)].q;
    qd_meas_(a) = in.joints->joint[static_cast<std::size_t>(a)].qd;
  }
  if (!q_meas_.allFinite() || !qd_meas_.allFinite()) return core::Status::kInvalidInput;
  if (in.truth != nullptr) {
    state_ = *in.truth;
  } else {
    estimation::EstimatorInput e;
    KinematicInput(in, &e);
    estimation::EstimatorOutput o;
    const core::Status s = estimator_.Update(e, &o);
    if (s != core::Status::kOk) return s;
    state_.t = in.t;
    state_.q = ConfigFrom(o.p_WB, o.quat_WB, q_meas_);
    state_.v = VelocityFrom(o.quat_WB.conjugate() * o.v_WB, o.w_B, qd_meas_);
    state_.foot_contact = e.stance;
  }
  state_.t = in.t;
  const core::Status s = data_.Update(state_.q, state_.v);
  tel_.state = state_;
  tel_.com = data_.com_position();
  tel_.foot[0] = data_.FramePose(left_sole_).p;
  tel_.foot[1] = data_.FramePose(right_sole_).p;
  return s;
}

void Controller::Damping(core::JointCommandSet* cmd) const noexcept {
  for (int a = 0; a < core::kNumActuated; ++a) {
    auto& j = cmd->joint[static_cast<std::size_t>(a)];
    j.tau_ff = 0.0;
    j.q_des = q_meas_(a);
    j.qd_des = 0.0;
    j.kp = 0.0;
    j.kd = p_.damping_kd(a);
  }
}

core::Status Controller::Stand(double alpha, const core::ActuatedVector& from, core::JointCommandSet* cmd) noexcept {
  alpha = alpha < 0.0 ? 0.0 : (alpha > 1.0 ? 1.0 : alpha);
  const double s = 0.5 - 0.5 * std::cos(M_PI * alpha);  // smooth ramp
  const core::ActuatedVector posture = from + s * (p_.posture - from);
  return stand_.Compute(data_, posture, cmd);
}

void Controller::CommitFoothold(int foot, double t, const Vec3& p_WS) noexcept {
  // The foot landed where the MPC put it (its x-y tracking is deliberately light, paper Sec. IV-A.2), which may
  // differ from the planner's contact: record the measured foothold in both sequences so that the planner's
  // relative-distance bounds apply to the real stance foot from now on.
  for (core::ContactPlan* plan : {&nominal_, &planned_}) {
    const int k = core::StandingContact(*plan, foot, t, 1e-9);
    if (k >= 0) {
      plan->contact[static_cast<std::size_t>(k)].p_WS.head<2>() = p_WS.head<2>();
      ++plan->seq;
    }
  }
}

void Controller::AdjustForCapture(double t) noexcept {
  // The lateral margin first (the plan's own prediction, the push included); the DCM error rule when it moved
  // nothing (the two would take the same lateral error twice).
  const Eigen::Vector2d lat = footstep::AdjustForLateralMargin(p_.capture, td_dcm_.data(), td_dcm_count_, &nominal_);
  if (lat.squaredNorm() > 0.0) {
    ++tel_.capture_lateral;
    tel_.capture_lateral_max_m = std::max(tel_.capture_lateral_max_m, lat.norm());
    planned_ = nominal_;
    return;
  }
  const Eigen::Vector2d xi = data_.com_position().head<2>() + data_.com_velocity().head<2>() / p_.capture.omega;
  const footstep::CaptureResult r = footstep::AdjustForCapture(p_.capture, t, xi - ref_xi_, &nominal_);
  if (p_.capture.viability_timing) {
    // The DCM error against the MPC's reference fades as the MPC re-plans from the pushed state; the pendulum's
    // prediction from the measured DCM does not: an earlier touchdown when the reach leaves it beyond the landing
    // sole's outer side.
    const footstep::ViabilityResult v = footstep::AdjustTimingForViability(p_.capture, t, xi, &nominal_);
    if (v.advance_s > 0.0) {
      ++tel_.capture_viability_advances;
      tel_.capture_advance_max_s = std::max(tel_.capture_advance_max_s, v.advance_s);
      planned_ = nominal_;
    }
  }
  if (r.adjusted == 0) return;
  ++tel_.capture_adjustments;
  tel_.capture_shift_max_m = std::max(tel_.capture_shift_max_m, r.first_shift.norm());
  if (r.advance_s > 0.0) {
    ++tel_.capture_advances;
    tel_.capture_advance_max_s = std::max(tel_.capture_advance_max_s, r.advance_s);
  }
  planned_ = nominal_;  // no obstacles: planned_ mirrors nominal_
}

bool Controller::ApplyViability(double t) noexcept {
  if (!p_.capture.viability || !walking_ || walk_status_.phase == WalkPhase::kIdle) return false;
  if (!planner_in_force_ && !p_.capture.viability_open_floor) return false;
  const Eigen::Vector2d xi = data_.com_position().head<2>() + data_.com_velocity().head<2>() / p_.capture.omega;
  const footstep::ViabilityResult r = footstep::AdjustForViability(p_.capture, t, xi, &planned_);
  if (r.contact < 0) return false;
  tel_.capture_viability_max_m = std::max(tel_.capture_viability_max_m, r.shift.norm());
  return true;
}

mpc::SrbdState Controller::SnapshotState(double t) noexcept {
  mpc::SrbdState s;
  s.t = t;
  s.r = data_.com_position();
  s.rd = data_.com_velocity();
  const core::Quat q_WB(state_.q(6), state_.q(3), state_.q(4), state_.q(5));
  s.quat_WB = q_WB.coeffs();
  s.w_W = q_WB * state_.v.segment<3>(3);
  const std::array<int, 2> sole{left_sole_, right_sole_};
  for (std::size_t f = 0; f < 2; ++f) {
    s.p_foot[f] = data_.FramePose(sole[f]).p;
    s.pd_foot[f] = data_.FrameVelocity(sole[f], Vec3::Zero()).head<3>();
  }
  return s;
}

void Controller::FillReference(double t, const core::MpcPlan* plan, wbc::WbcReference* ref) noexcept {
  const std::array<int, 2> sole{left_sole_, right_sole_};
  mpc::PlanSample sample;
  const bool have_plan =
      plan != nullptr && mpc::InterpolatePlan(*plan, t, mpc::ForceInterpolation::kZeroOrderHold, &sample) ==
                             core::Status::kOk;
  const double mass = model_.total_mass();
  int n_stance = 0;
  int landed = -1;
  for (int f = 0; f < 2; ++f) {
    const auto i = static_cast<std::size_t>(f);
    const Vec3 p_now = data_.FramePose(sole[i]).p;
    const FootTarget ft = swing_.Update(f, t, planned_, have_plan ? plan : nullptr, p_now);
    if (ft.touched_down) {
      CommitFoothold(f, t, p_now);
      ++walk_status_.steps_taken;
      landed = f;
    }
    ref->stance[i] = ft.stance;
    n_stance += ft.stance ? 1 : 0;
    ref->foot_yaw[i] = ft.yaw;
    ref->foot_pos[i] = ft.p;
    ref->foot_vel[i] = ft.v;
    ref->foot_acc[i] = ft.a;
  }
  ref->posture = p_.posture;
  if (landed >= 0) ContinueGoalWalk(landed, t);  // the references above were taken from the plan before it
  have_ref_xi_ = have_plan;
  if (have_plan) ref_xi_ = sample.r.head<2>() + sample.rd.head<2>() / p_.capture.omega;
  // Lateral DCM margin (when on): the plan's DCM at the next two touchdowns that may still move (inside its horizon).
  td_dcm_count_ = 0;
  for (int j = 0; p_.capture.lateral_margin && have_plan && j < planned_.count && td_dcm_count_ < 2; ++j) {
    const core::Contact& c = planned_.contact[static_cast<std::size_t>(j)];
    if (c.t_touchdown <= t + p_.capture.min_lead_s) continue;
    if (c.t_touchdown > std::min(plan->t0 + core::kMpcIntervals * plan->dt, t + p_.capture.lateral_horizon_s)) break;
    mpc::PlanSample at;
    if (mpc::InterpolatePlan(*plan, c.t_touchdown, mpc::ForceInterpolation::kZeroOrderHold, &at) != core::Status::kOk)
      break;
    td_dcm_[static_cast<std::size_t>(td_dcm_count_++)] =
        footstep::PredictedDcm{j, c.t_touchdown, at.r.head<2>() + at.rd.head<2>() / p_.capture.omega};
  }
  if (have_plan) {
    ref->com_pos = sample.r;
    ref->com_vel = sample.rd;
    ref->com_acc = sample.rdd;
    ref->base_ori = core::Quat(sample.quat_WB(3), sample.quat_WB(0), sample.quat_WB(1), sample.quat_WB(2)).normalized();
    ref->base_w = sample.w_W;
    ref->base_wdot.setZero();
    for (int f = 0; f < 2; ++f) {
      const auto i = static_cast<std::size_t>(f);
      ref->force[i].setZero();
      ref->moment[i].setZero();
      const Eigen::Matrix3d R = Eigen::AngleAxisd(ref->foot_yaw[i], Vec3::UnitZ()).toRotationMatrix();
      for (int j = 0; j < core::kMpcPointsPerFoot; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const Vec3& W = sample.force[i][jj];
        ref->force[i] += W;
        ref->moment[i] += (R * p_.mpc.point_offset_S[i][jj]).cross(W);
      }
    }
    ref->force_weight_scale = 1.0;
  } else {
    // No plan yet: hold the CoM over the support, weight shared by the stance feet.
    Vec3 mid = Vec3::Zero();
    for (int f = 0; f < 2; ++f) mid += data_.FramePose(sole[static_cast<std::size_t>(f)]).p;
    mid /= 2.0;
    ref->com_pos = Vec3(mid.x(), mid.y(), p_.mpc.com_height);
    ref->com_vel.setZero();
    ref->com_acc.setZero();
    ref->base_ori = core::Quat(Eigen::AngleAxisd(planned_.contact[0].yaw, Vec3::UnitZ()));
    ref->base_w.setZero();
    ref->base_wdot.setZero();
    for (int f = 0; f < 2; ++f) {
      const auto i = static_cast<std::size_t>(f);
      ref->force[i] = ref->stance[i] ? Vec3(0, 0, mass * model::kGravity / std::max(1, n_stance)) : Vec3::Zero();
      ref->moment[i].setZero();
    }
    ref->force_weight_scale = 0.3;
  }
}

core::Status Controller::Walk(const TickInput& in, core::JointCommandSet* cmd) noexcept {
  const double t = in.t;
  if (goal_scheduled_ && t + 1e-9 >= scheduled_goal_s_ && walk_status_.phase == WalkPhase::kIdle) {
    goal_scheduled_ = false;
    (void)Command(scheduled_goal_, t);  // validated by ScheduleGoal
  }
  tel_.planner_ran = false;
  tel_.mpc_submitted = false;
  tel_.mpc_completed = false;
  tel_.planner_us = 0.0;
  tel_.planner_inline_us = 0.0;
  tel_.planner_inline_cpu_us = 0.0;
  tel_.mpc_call_us = 0.0;
  tel_.mpc_inline_us = 0.0;
  tel_.mpc_inline_cpu_us = 0.0;
  // Footstep planner: a request every planner_period_ticks while obstacles are around; its reply is taken when it
  // arrives (its own thread, or lockstep's modelled latency) if it is for the current walk. Otherwise the nominal
  // plan stands.
  tel_.planner_reply = false;
  tel_.planner_stale_reply = false;
  const bool obstacles_in_view = in.obstacles != nullptr && in.obstacles->count > 0;
  planner_in_force_ = walking_ && obstacles_in_view;
  if (planner_in_force_) obstacles_ = *in.obstacles;
  else obstacles_.count = 0;
  if (planner_in_force_) {
    const auto t0 = std::chrono::steady_clock::now();
    if (tick_ % static_cast<std::uint64_t>(p_.planner_period_ticks) == 0) {
      planner_request_.id = ++planner_request_id_;
      planner_request_.walk_seq = walk_seq_;
      planner_request_.t = t;
      planner_request_.nominal = nominal_;
      planner_request_.obstacles = *in.obstacles;
      planner_->Submit(planner_request_);
    }
    const PlannerReply& reply = planner_->Latest(t);
    tel_.planner_us = MicrosSince(t0);
    tel_.planner_inline_us = planner_->TakeInlineUs();
    tel_.planner_inline_cpu_us = planner_->TakeInlineCpuUs();
    if (reply.id != planner_reply_id_) {
      planner_reply_id_ = reply.id;
      tel_.planner_reply = true;
      tel_.planner_ran = true;
      planner_result_ = reply.result;
      tel_.planner_status = reply.result.status;
      tel_.planner_safe = reply.result.safe;
      tel_.planner_side_switches = std::max(tel_.planner_side_switches, reply.result.side_switches);
      tel_.planner_clearance_m = reply.result.min_clearance_m;
      tel_.planner_iterations = reply.result.iterations;
      tel_.planner_solve_us = reply.solve_us;
      if (reply.walk_seq != walk_seq_) {
        tel_.planner_stale_reply = true;
      } else if (reply.result.status != core::Status::kInvalidInput &&
                 reply.result.status != core::Status::kNotInitialised) {
        walk_plan_unsafe_ = !reply.result.safe;
        const std::uint32_t seq = planned_.seq + 1;
        planned_ = reply.plan;
        // Feet that touched down since the request keep their measured foothold (CommitFoothold). A contact landing
        // at this very tick is not committed yet (FillReference does it below): it keeps the reply's position, the
        // swing's target, rather than the nominal sequence's, which the planner may have moved far from.
        for (int k = 0; k < planned_.count && k < nominal_.count; ++k) {
          core::Contact& c = planned_.contact[static_cast<std::size_t>(k)];
          const core::Contact& n = nominal_.contact[static_cast<std::size_t>(k)];
          const bool landing_now = t < c.t_liftoff && !swing_.was_stance(c.foot);
          if (c.foot == n.foot && c.t_touchdown <= t + 1e-9 && !landing_now) c.p_WS.head<2>() = n.p_WS.head<2>();
        }
        planned_.seq = seq;
      }
    }
  } else if (planned_.seq != nominal_.seq) {
    planned_ = nominal_;
  }
  if (planner_in_force_) RetreatMidSwing(t);
  bool viable_moved = ApplyViability(t);
  // MPC snapshot on the node grid.
  if (t + 1e-9 >= next_mpc_t_) {
    // Push recovery on the open floor only: with obstacles around, the footstep planner owns the footholds (its warm
    // start and frozen contacts are keyed to the nominal sequence, which a shift would void).
    if (p_.capture_enabled && walking_ && have_ref_xi_ && !planner_in_force_ && walk_status_.phase != WalkPhase::kIdle) {
      AdjustForCapture(t);
      if (planned_.seq == nominal_.seq) viable_moved = ApplyViability(t);  // re-mirrored from the adjusted nominal_
    }
    if (viable_moved) ++tel_.capture_viability;
    mpc::MpcInput input;
    input.state = SnapshotState(t);
    input.plan = planned_;
    input.open_floor = !obstacles_in_view;  // nothing around (walking or not)
    const auto t0 = std::chrono::steady_clock::now();
    mpc_->Submit(input);
    tel_.mpc_call_us = MicrosSince(t0);
    tel_.mpc_submitted = true;
    // Stay on the grid: after a late snapshot (WALK entered after a grid instant, or a stall) the next one is the
    // first grid instant after t, so the contact switches stay at node boundaries.
    next_mpc_t_ += p_.mpc.dt * std::max(1.0, std::ceil((t + 1e-9 - next_mpc_t_) / p_.mpc.dt));
  }
  const auto t_latest = std::chrono::steady_clock::now();
  const core::MpcPlan& plan = mpc_->Latest(t);  // lockstep: may run a snapshot that waited for the previous solve
  tel_.mpc_call_us += MicrosSince(t_latest);
  tel_.mpc_inline_us = mpc_->TakeInlineUs();
  tel_.mpc_inline_cpu_us = mpc_->TakeInlineCpuUs();
  const std::uint64_t completed = mpc_->completed();
  tel_.mpc_completed = completed != mpc_completed_;
  mpc_completed_ = completed;
  if (tel_.mpc_completed) {
    tel_.mpc_solve_ms = mpc_->last_solve_ms();
    tel_.mpc_iterations = mpc_->last_iterations();
  }
  UpdateWalkStatus(t);
  const bool fresh = plan.seq > 0 && t - plan.t0 <= p_.mpc_stale_s;
  tel_.mpc_seq = plan.seq;
  tel_.mpc_age_s = plan.seq > 0 ? t - plan.t0 : 0.0;

  wbc::WbcReference ref;
  FillReference(t, fresh ? &plan : nullptr, &ref);
  const core::Status st = wbc_.Step(data_, ref, q_meas_, qd_meas_, &wbc_out_);
  tel_.wbc_status = st;
  tel_.wbc_iterations = wbc_out_.qp_iterations;
  tel_.com_ref = ref.com_pos;
  tel_.stance = ref.stance;
  tel_.foot_ref = ref.foot_pos;
  tel_.foot_force = wbc_out_.foot_force;
  tel_.plan_seq = planned_.seq;
  wbc_force_valid_ = st == core::Status::kOk;
  if (st == core::Status::kOk) {
    *cmd = wbc_out_.cmd;
    last_cmd_ = *cmd;
    have_last_cmd_ = true;
  } else if (have_last_cmd_) {
    *cmd = last_cmd_;  // hold the last good command; the supervisor counts the failures
  } else {
    Damping(cmd);
  }
  return st;
}

}  // namespace strider::locomotion
