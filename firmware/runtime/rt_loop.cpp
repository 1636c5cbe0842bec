// SPDX-License-Identifier: MIT
#include "firmware/runtime/rt_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "firmware/alloc_counter/alloc_counter.hpp"
#include "firmware/runtime/thread_cpu_clock.hpp"

namespace strider::firmware {
namespace {

double NowUs() noexcept {
  using namespace std::chrono;
  return static_cast<double>(duration_cast<nanoseconds>(steady_clock::now().time_since_epoch()).count()) * 1e-3;
}

double Tilt(const core::ConfigVector& q) noexcept {
  const core::Quat qb(q(6), q(3), q(4), q(5));
  const double c = (qb.normalized() * core::Vec3::UnitZ()).z();
  return std::acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c));
}

}  // namespace

const char* ToString(Mode m) noexcept {
  switch (m) {
    case Mode::kInit: return "init";
    case Mode::kDamping: return "damping";
    case Mode::kStand: return "stand";
    case Mode::kWalk: return "walk";
  }
  return "unknown";
}

RtLoop::RtLoop(hal::Hal hal, locomotion::Controller& controller, const core::RobotDescription& desc, const LoopConfig& config,
               LogSink* log, TickObserver* observer)
    : hal_(hal), ctl_(controller), cfg_(config), log_(log), observer_(observer) {
  supervisor_.Init(config.safety, desc);
  walk_.store(config.walk_after_stand);
}

// ---- The phases of one tick ----------------------------------------------------------------------------------

core::Status RtLoop::ReadHal(std::uint64_t cycle, TickIo* io) noexcept {
  const double t0 = NowUs();
  const double c0 = ThreadCpuUs();
  io->joints_status = hal_.joints.Read(&joints_);
  io->imu_status = hal_.imu.Read(&imu_);
  (void)hal_.obstacles.Read(&obstacles_);  // kWouldBlock keeps the previous set
  if (observer_ != nullptr) observer_->OnHalRead(cycle, &supervisor_.mutable_faults());
  io->hal_us += NowUs() - t0;
  io->hal_cpu_us += ThreadCpuUs() - c0;
  return io->joints_status != core::Status::kOk ? io->joints_status : io->imu_status;
}

void RtLoop::Start() {
  // INIT: the HAL must answer with sane values before anything is commanded.
  TickIo io;
  const core::Status read = ReadHal(0, &io);
  const locomotion::TickInput in{0.0, &joints_, &imu_, &obstacles_, observer_ ? observer_->Truth() : nullptr};
  safety::SupervisorInput sin;
  sin.joints = &joints_;
  sin.hal_read_ok = read == core::Status::kOk;
  sin.hal_error_code = static_cast<int>(read);
  ctl_.Damping(&cmd_);
  supervisor_.Check(sin, cmd_);
  if (!supervisor_.faults().any() && ctl_.Start(in) != core::Status::kOk)
    supervisor_.mutable_faults().Latch(core::FaultId::kNonFiniteState, 0, -1, 0.0);
  mode_ = Mode::kDamping;
  mode_t0_ = 0.0;
}

void RtLoop::Update(std::uint64_t cycle, double t, TickIo* io) noexcept {
  const locomotion::TickInput in{t, &joints_, &imu_, &obstacles_, observer_ ? observer_->Truth() : nullptr};
  const double est_start = NowUs();
  io->estimator_status = ctl_.Estimate(in);
  io->wbc_us = NowUs() - est_start;

  if (link_ != nullptr) TakeOperatorCommands(cycle, t);  // an e-stop latches here: damping in this tick
  if (estop_.load(std::memory_order_relaxed))
    supervisor_.mutable_faults().Latch(core::FaultId::kEstop, cycle, -1, 1.0);
  // Mode machine.
  if (supervisor_.faults().any()) mode_ = Mode::kDamping;
  switch (mode_) {
    case Mode::kInit:
    case Mode::kDamping:
      ctl_.Damping(&cmd_);
      if (!supervisor_.faults().any() && t - mode_t0_ >= cfg_.damping_s) {
        mode_ = Mode::kStand;
        mode_t0_ = t;
        ramp_from_ = ctl_.measured_q();
      }
      break;
    case Mode::kStand: {
      const double alpha = cfg_.stand_ramp_s > 0.0 ? (t - mode_t0_) / cfg_.stand_ramp_s : 1.0;
      if (ctl_.Stand(alpha, ramp_from_, &cmd_) != core::Status::kOk) ctl_.Damping(&cmd_);
      if (alpha >= 1.0 &&
          ((walk_.load(std::memory_order_relaxed) && !stop_.load(std::memory_order_relaxed)) || op_pending_)) {
        mode_ = Mode::kWalk;
        mode_t0_ = t;
        walk_entry_mpc_seq_ = ctl_.telemetry().mpc_seq;
      }
      break;
    }
    case Mode::kWalk: {
      const double w0 = NowUs();
      const core::Status sw = ctl_.Walk(in, &cmd_);
      const locomotion::Telemetry& tel = ctl_.telemetry();
      io->wbc_us += NowUs() - w0 - tel.mpc_call_us - tel.planner_us;
      if (tel.planner_reply) stats_.planner_us.Add(tel.planner_solve_us);
      if (sw != core::Status::kOk) ++stats_.wbc_failures;
      io->plan_required = true;
      if (link_ != nullptr) OperatorWalkRules(cycle, t);
      if (stop_.load(std::memory_order_relaxed)) {
        stop_.store(false);
        walk_.store(false);
        mode_ = Mode::kStand;
        mode_t0_ = t;
        ramp_from_ = ctl_.measured_q();
      }
      break;
    }
  }
  stats_.wbc_us.Add(io->wbc_us);
}

void RtLoop::SuperviseAndWrite(std::uint64_t cycle, double t, TickIo* io_out) noexcept {
  const TickIo& io = *io_out;
  // Safety: measurements, the command, plan age, loop health, fall.
  const locomotion::Telemetry& tel = ctl_.telemetry();
  const core::Status se = io.estimator_status;
  safety::SupervisorInput sin;
  sin.cycle = cycle;
  sin.joints = &joints_;
  sin.hal_read_ok = io.joints_status == core::Status::kOk && io.imu_status == core::Status::kOk &&
                    se != core::Status::kInvalidInput;
  sin.hal_error_code = static_cast<int>(
      io.joints_status != core::Status::kOk ? io.joints_status : (io.imu_status != core::Status::kOk ? io.imu_status : se));
  sin.plan_required = io.plan_required;
  // A plan from before this WALK (an earlier operator walk) does not count: until a new one arrives, the age is
  // the time in WALK, as at the first entry.
  sin.plan_age_s = tel.mpc_seq > walk_entry_mpc_seq_ ? tel.mpc_age_s : (t - mode_t0_);
  sin.consecutive_overruns = consecutive_overruns_;
  sin.base_height_m = tel.state.q(2);
  sin.tilt_rad = Tilt(tel.state.q);
  const bool had_fault = supervisor_.faults().any();
  if (supervisor_.Check(sin, cmd_) && !had_fault) {
    mode_ = Mode::kDamping;
    mode_t0_ = t;
    ctl_.Damping(&cmd_);
  }
  supervisor_.Sanitise(joints_, ctl_.params().damping_kd, &cmd_);
  cmd_.cycle = cycle;
  const double w0 = NowUs();
  const double c0 = ThreadCpuUs();
  (void)hal_.joints.Write(cmd_);
  io_out->hal_us += NowUs() - w0;
  io_out->hal_cpu_us += ThreadCpuUs() - c0;
}

void RtLoop::Record(std::uint64_t cycle, double t, const TickIo& io, double tick_start_us) noexcept {
  const locomotion::Telemetry& tel = ctl_.telemetry();
  LogRecord& rec = rec_;  // a member: the record is ~1.7 kB, filled in place
  StateRecord& s = rec.state;
  s = StateRecord{};
  s.t = t;
  s.cycle = cycle;
  s.mode = static_cast<std::uint8_t>(mode_);
  s.faults = static_cast<std::uint32_t>(supervisor_.faults().mask());
  Put3(s.est, tel.state.q.head<3>());
  const core::Quat qb(tel.state.q(6), tel.state.q(3), tel.state.q(4), tel.state.q(5));
  // Z-Y-X (yaw, pitch, roll) in the usual ranges (|roll|, |yaw| <= pi, |pitch| <= pi/2); Eigen's eulerAngles()
  // puts its first angle in [0, pi] and so flips all three near yaw = 0.
  const core::Mat3 R = qb.toRotationMatrix();
  s.rpy[0] = static_cast<float>(std::atan2(R(2, 1), R(2, 2)));
  s.rpy[1] = static_cast<float>(std::asin(std::clamp(-R(2, 0), -1.0, 1.0)));
  s.rpy[2] = static_cast<float>(std::atan2(R(1, 0), R(0, 0)));
  const core::Vec3 v_world = R * tel.state.v.head<3>();
  Put3(s.est_v, v_world);
  Put3(s.com, tel.com);
  Put3(s.com_ref, tel.com_ref);
  for (std::size_t f = 0; f < 2; ++f) {
    Put3(s.foot[f], tel.foot[f]);
    s.stance[f] = tel.stance[f] ? 1 : 0;
    Put3(s.foot_ref[f], tel.foot_ref[f]);
    s.fz[f] = static_cast<float>(tel.foot_force[f].z());
  }
  s.mpc_seq = tel.mpc_seq;
  s.mpc_age = static_cast<float>(tel.mpc_age_s);
  s.plan_seq = tel.plan_seq;
  s.mpc_solved = tel.mpc_completed ? 1 : 0;
  s.mpc_iterations = static_cast<std::uint16_t>(std::clamp(tel.mpc_completed ? tel.mpc_iterations : 0, 0, 65535));
  s.planner_ran = tel.planner_ran ? 1 : 0;
  s.planner_iterations = static_cast<std::uint16_t>(std::clamp(tel.planner_iterations, 0, 65535));
  s.planner_clearance = static_cast<float>(std::isfinite(tel.planner_clearance_m) ? tel.planner_clearance_m : -1.0);
  s.planner_safe = tel.planner_safe ? 1 : 0;
  s.wbc_iterations = static_cast<std::uint16_t>(std::clamp(tel.wbc_iterations, 0, 65535));
  s.wbc_status = static_cast<std::int8_t>(tel.wbc_status);
  s.planner_status = static_cast<std::int8_t>(tel.planner_status);

  // Joints: what was measured and what was commanded this tick.
  JointsRecord& j = rec.joints;
  j.cycle = cycle;
  for (int i = 0; i < kLogJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const core::JointMeasurement& m = joints_.joint[k];
    const core::JointCommand& c = cmd_.joint[k];
    j.q[k] = LogFixed(m.q, kLogQScale);
    j.qd[k] = LogFixed(m.qd, kLogQdScale);
    j.tau[k] = LogFixed(m.tau, kLogTauScale);
    j.temperature[k] = static_cast<std::int16_t>(std::clamp(m.temperature_c * 100.0, -32768.0, 32767.0));
    j.error_flags[k] = m.error_flags;
    j.age[k] = static_cast<std::uint8_t>(std::min<std::uint32_t>(m.age_cycles, 255));
    j.q_des[k] = LogFixed(c.q_des, kLogQScale);
    j.qd_des[k] = LogFixed(c.qd_des, kLogQdScale);
    j.tau_ff[k] = LogFixed(c.tau_ff, kLogTauScale);
    j.kp[k] = static_cast<float>(c.kp);
    j.kd[k] = static_cast<float>(c.kd);
  }

  // The obstacle set the controller has (what arrived from outside).
  ObstaclesRecord& o = rec.obstacles;
  o.cycle = cycle;
  o.t_meas = obstacles_.t;
  o.count = static_cast<std::uint8_t>(std::clamp(obstacles_.count, 0, kLogObstacles));
  for (int i = 0; i < kLogObstacles; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const core::ObstacleState& ob = obstacles_.obstacle[k];
    const bool on = i < o.count;
    for (int a = 0; a < 3; ++a) {
      o.p[a][k] = on ? static_cast<float>(ob.p_WO(a)) : 0.0F;
      o.v[a][k] = on ? static_cast<float>(ob.v_WO(a)) : 0.0F;
      o.size[a][k] = on ? static_cast<float>(ob.size(a)) : 0.0F;
    }
    o.id[k] = on ? ob.id : 0;
    o.shape[k] = on ? static_cast<std::uint8_t>(ob.shape) : 0;
  }

  TimingRecord& tm = rec.timing;
  tm.cycle = cycle;
  tm.mono_ns = static_cast<std::uint64_t>(tick_start_us * 1e3);
  tm.wbc_us = static_cast<float>(io.wbc_us);
  tm.planner_us = static_cast<float>(tel.planner_reply ? tel.planner_solve_us : 0.0);
  tm.mpc_solve_ms = static_cast<float>(tel.mpc_completed ? tel.mpc_solve_ms : 0.0);
  rec.has_truth = false;

  double observer_us = 0.0, observer_cpu_us = 0.0;
  if (observer_ != nullptr) {
    const double o0 = NowUs();
    const double c0 = ThreadCpuUs();
    observer_->OnTick(cycle, t, mode_, &rec);
    observer_us = NowUs() - o0;
    observer_cpu_us = ThreadCpuUs() - c0;
  }
  const double tick_us = NowUs() - tick_start_us;
  tm.tick_us = static_cast<float>(tick_us);
  stats_.tick_us.Add(tick_us);
  const bool walk = io.plan_required;  // the controller's walk telemetry is this tick's
  const double inline_us = walk ? tel.mpc_inline_us + tel.planner_inline_us : 0.0;
  stats_.tick_compute_us.Add(std::max(0.0, tick_us - io.hal_us - observer_us - inline_us));
  const double inline_cpu_us = walk ? tel.mpc_inline_cpu_us + tel.planner_inline_cpu_us : 0.0;
  stats_.tick_compute_cpu_us.Add(
      std::max(0.0, ThreadCpuUs() - io.cpu_start_us - io.hal_cpu_us - observer_cpu_us - inline_cpu_us));
  if (walk && tel.planner_us > 0.0) stats_.planner_tick_us.Add(std::max(0.0, tel.planner_us - tel.planner_inline_us));
  if (link_ != nullptr) PublishOperator(cycle, t, io, tick_us);
  if (log_ != nullptr) {
    RecordEvents(cycle, t);
    log_->Push(rec);
    if (cfg_.lockstep && (cycle % 256) == 0) {
      const ScopedAllocPause pause;  // stands in for the log worker thread
      log_->Drain();
    }
  }
}

void RtLoop::RecordEvents(std::uint64_t cycle, double t) noexcept {
  (void)t;
  // Mode changes and newly latched faults, as events (never decimated).
  const auto mode = static_cast<std::uint8_t>(mode_);
  if (mode != logged_mode_) {
    EventRecord e;
    e.cycle = cycle;
    e.kind = static_cast<std::uint16_t>(EventKind::kMode);
    e.code = mode;
    e.value = logged_mode_;
    (void)log_->PushEvent(e);
    logged_mode_ = mode;
  }
  const std::uint64_t mask = supervisor_.faults().mask();
  if (mask != logged_faults_) {
    for (int id = 1; id < static_cast<int>(core::FaultId::kCount); ++id) {
      const std::uint64_t bit = std::uint64_t{1} << static_cast<unsigned>(id);
      if ((mask & bit) == 0 || (logged_faults_ & bit) != 0) continue;
      const core::FaultRecord& f = supervisor_.faults().record(static_cast<core::FaultId>(id));
      EventRecord e;
      e.cycle = cycle;
      e.kind = static_cast<std::uint16_t>(EventKind::kFault);
      e.code = static_cast<std::uint16_t>(id);
      e.index = f.index;
      e.value = f.value;
      e.value2 = static_cast<double>(f.cycle);
      const char* name = core::ToString(f.id);
      std::size_t n = 0;
      while (name[n] != '\0' && n + 1 < sizeof e.text) {
        e.text[n] = name[n];
        ++n;
      }
      (void)log_->PushEvent(e);
    }
    logged_faults_ = mask;
  }
  // Contact plans, when they change.
  const core::ContactPlan* plans[2] = {&ctl_.nominal_plan(), &ctl_.planned_plan()};
  for (int k = 0; k < 2; ++k) {
    const core::ContactPlan& p = *plans[k];
    if (p.count == 0 || (p.seq == logged_plan_seq_[k] && p.count == logged_plan_count_[k])) continue;
    logged_plan_seq_[k] = p.seq;
    logged_plan_count_[k] = p.count;
    PlanRecord& r = plan_rec_;
    r = PlanRecord{};
    r.cycle = cycle;
    r.seq = p.seq;
    r.kind = static_cast<std::uint8_t>(k);
    r.count = static_cast<std::uint8_t>(std::clamp(p.count, 0, kLogContacts));
    for (int i = 0; i < r.count; ++i) {
      const auto n = static_cast<std::size_t>(i);
      const core::Contact& c = p.contact[n];
      r.foot[n] = c.foot;
      r.x[n] = static_cast<float>(c.p_WS.x());
      r.y[n] = static_cast<float>(c.p_WS.y());
      r.z[n] = static_cast<float>(c.p_WS.z());
      r.yaw[n] = static_cast<float>(c.yaw);
      r.t_touchdown[n] = c.t_touchdown;
      r.t_liftoff[n] = c.t_liftoff;
    }
    (void)log_->PushPlan(r);
  }
}

// ---- The operator link --------------------------------------------------------------------------------------

namespace {
constexpr double kOperatorSettleS = 0.5;  ///< WALK in double stance after an operator walk's last touchdown [s]
}  // namespace

void RtLoop::TakeOperatorCommands(std::uint64_t cycle, double t) noexcept {
  op_now_ns_ = deadline_ns_ - t0_ns_;  // loop time: lockstep and real time alike
  link_->Poll(op_now_ns_);
  core::OperatorCommand c;
  while (link_->TakeCommand(&c)) HandleOperatorCommand(cycle, t, c);
  // Obstacle data gone stale by the source's bound (hal/lcm: no newer set within obstacle_max_age_s of the newest
  // measurement; the source holds the obstacles frozen where they were last seen): one event per staleness, and an
  // operator walk under way stops at the next double stance: the robot does not walk on into what it can no longer
  // see. A walk commanded while stale is taken (the operator has the event and the telemetry).
  const bool stale = hal_.obstacles.freshness() == core::ObstacleFreshness::kStale;
  if (stale && !op_obstacles_stale_) {
    ++op_stats_.obstacles_stale;
    const bool walking = op_walk_ && mode_ == Mode::kWalk && ctl_.walk_status().phase == locomotion::WalkPhase::kWalking;
    if (walking) {
      locomotion::WalkCommand w;
      w.kind = locomotion::WalkCommand::Kind::kStop;
      (void)ctl_.Command(w, t);  // ends the walk at the next touchdown
      ++op_stats_.obstacle_stops;
    }
    Emit(core::OperatorEventKind::kObstaclesStale, walking ? 1 : 0, hal_.obstacles.age_s(), cycle, t,
         walking ? &op_walk_cmd_ : nullptr);
  }
  op_obstacles_stale_ = stale;
}

void RtLoop::Emit(core::OperatorEventKind kind, std::int32_t code, double value, std::uint64_t cycle, double t,
                  const core::OperatorCommand* about) noexcept {
  core::OperatorEvent e;
  e.kind = kind;
  e.code = code;
  e.value = value;
  e.t_s = t;
  e.cycle = cycle;
  if (about != nullptr) {
    e.command_sender = about->sender;
    e.command_seq = about->seq;
  }
  link_->PublishEvent(e);
  ++op_stats_.events;
}

void RtLoop::Verdict(bool applied, core::RejectReason reason, std::uint64_t cycle, double t,
                     const core::OperatorCommand& c) noexcept {
  if (applied) {
    ++op_stats_.applied;
    Emit(core::OperatorEventKind::kCommandApplied, static_cast<std::int32_t>(c.kind), static_cast<double>(c.kind),
         cycle, t, &c);
  } else {
    ++op_stats_.refused;
    Emit(core::OperatorEventKind::kCommandRejected, static_cast<std::int32_t>(reason), static_cast<double>(c.kind),
         cycle, t, &c);
  }
}

namespace {
core::RejectReason ReasonOf(core::Status s) noexcept {
  return s == core::Status::kInvalidInput ? core::RejectReason::kOutOfRange : core::RejectReason::kRejectedByMode;
}
}  // namespace

bool RtLoop::ApplyWalk(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept {
  locomotion::WalkCommand w;
  w.kind = c.kind == core::OperatorCommandKind::kWalkToGoal ? locomotion::WalkCommand::Kind::kGoal
                                                            : locomotion::WalkCommand::Kind::kVelocity;
  w.goal = core::Vec3(c.goal_x_m, c.goal_y_m, c.goal_yaw_rad);
  w.velocity = core::Vec3(c.vx_mps, c.vy_mps, c.wz_radps);
  const core::Status s = ctl_.Command(w, t);
  Verdict(s == core::Status::kOk, ReasonOf(s), cycle, t, c);
  if (s != core::Status::kOk) return false;
  op_walk_ = true;
  op_walk_cmd_ = c;
  op_idle_t_ = -1.0;
  return true;
}

void RtLoop::StopOperatorWalk(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept {
  op_pending_ = false;
  if (mode_ != Mode::kWalk || ctl_.walk_status().phase != locomotion::WalkPhase::kWalking) {
    Verdict(true, core::RejectReason::kNone, cycle, t, c);  // nothing under way: stopped already
    return;
  }
  locomotion::WalkCommand w;
  w.kind = locomotion::WalkCommand::Kind::kStop;
  const core::Status s = ctl_.Command(w, t);
  Verdict(s == core::Status::kOk, ReasonOf(s), cycle, t, c);
}

void RtLoop::HandleOperatorCommand(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept {
  using K = core::OperatorCommandKind;
  ++op_stats_.commands;
  op_last_cmd_ = c;
  const core::FaultSet& faults = supervisor_.faults();
  switch (c.kind) {
    case K::kEstop:
      ++op_stats_.estops;
      supervisor_.mutable_faults().Latch(core::FaultId::kEstop, cycle, -1, 1.0);  // the mode machine damps now
      op_pending_ = false;
      op_walk_ = false;
      Verdict(true, core::RejectReason::kNone, cycle, t, c);
      return;
    case K::kStand:
      if (mode_ == Mode::kDamping || mode_ == Mode::kInit) {
        // A stand clears an operator e-stop (and only that): damping_s, then the stand ramp.
        const std::uint64_t estop_bit = std::uint64_t{1} << static_cast<unsigned>(core::FaultId::kEstop);
        if (faults.any() && (faults.mask() != estop_bit || estop_.load(std::memory_order_relaxed))) {
          Verdict(false, core::RejectReason::kRejectedByMode, cycle, t, c);
          return;
        }
        if (faults.any()) {
          supervisor_.mutable_faults().Clear();
          mode_ = Mode::kDamping;
          mode_t0_ = t;
        }
        Verdict(true, core::RejectReason::kNone, cycle, t, c);
        return;
      }
      StopOperatorWalk(cycle, t, c);  // standing already, or stop at the next double stance
      return;
    case K::kStop:
      StopOperatorWalk(cycle, t, c);
      return;
    case K::kWalkToGoal:
    case K::kVelocity:
      if (faults.any() || mode_ == Mode::kDamping || mode_ == Mode::kInit) {
        Verdict(false, core::RejectReason::kRejectedByMode, cycle, t, c);
        return;
      }
      if (mode_ == Mode::kStand) {  // WALK when the stand ramp is done; the controller's verdict there
        if (op_pending_) Verdict(false, core::RejectReason::kRejectedByMode, cycle, t, op_pending_cmd_);
        op_pending_ = true;
        op_pending_cmd_ = c;
        return;
      }
      (void)ApplyWalk(cycle, t, c);
      return;
    case K::kHeartbeat:
    case K::kNone:
      break;
  }
  Verdict(false, core::RejectReason::kBadKind, cycle, t, c);
}

void RtLoop::OperatorWalkRules(std::uint64_t cycle, double t) noexcept {
  if (op_pending_) {
    op_pending_ = false;
    if (!ApplyWalk(cycle, t, op_pending_cmd_) && !op_walk_ && !walk_.load(std::memory_order_relaxed)) {
      mode_ = Mode::kStand;  // refused: back to standing (the ramp from here)
      mode_t0_ = t;
      ramp_from_ = ctl_.measured_q();
      return;
    }
  }
  if (!op_walk_) return;
  const locomotion::WalkStatus& ws = ctl_.walk_status();
  if (ws.phase == locomotion::WalkPhase::kWalking) {
    const std::int64_t hb = link_->last_heartbeat_ns();
    const double age = hb == hal::OperatorLink::kNever ? std::numeric_limits<double>::infinity()
                                                         : static_cast<double>(op_now_ns_ - hb) * 1e-9;
    if (age > kHeartbeatTimeoutS) {
      locomotion::WalkCommand w;
      w.kind = locomotion::WalkCommand::Kind::kStop;
      (void)ctl_.Command(w, t);  // ends the walk at the next touchdown
      ++op_stats_.heartbeat_losses;
      Emit(core::OperatorEventKind::kHeartbeatLost, 0, std::isfinite(age) ? age : -1.0, cycle, t, &op_walk_cmd_);
    }
    return;
  }
  if (ws.phase != locomotion::WalkPhase::kIdle) return;
  if (op_idle_t_ < 0.0) {
    op_idle_t_ = t;  // the last touchdown: settle in double stance under the MPC, then STAND
    if (op_walk_cmd_.kind == core::OperatorCommandKind::kWalkToGoal && ws.goal_reached) {
      ++op_stats_.goals_reached;
      Emit(core::OperatorEventKind::kGoalReached, 0, ws.goal_distance_m, cycle, t, &op_walk_cmd_);
    }
  }
  if (t - op_idle_t_ + 1e-9 < kOperatorSettleS) return;
  op_walk_ = false;
  walk_.store(false);
  mode_ = Mode::kStand;
  mode_t0_ = t;
  ramp_from_ = ctl_.measured_q();
}

core::OperatorMode RtLoop::OperatorModeNow() const noexcept {
  switch (mode_) {
    case Mode::kInit: return core::OperatorMode::kInit;
    case Mode::kDamping: return core::OperatorMode::kDamping;
    case Mode::kStand: return core::OperatorMode::kStand;
    case Mode::kWalk: {
      const locomotion::WalkPhase ph = ctl_.walk_status().phase;
      if (ph == locomotion::WalkPhase::kStopping || (op_walk_ && ph == locomotion::WalkPhase::kIdle))
        return core::OperatorMode::kStopping;
      return core::OperatorMode::kWalk;
    }
  }
  return core::OperatorMode::kInit;
}

void RtLoop::PublishOperator(std::uint64_t cycle, double t, const TickIo& io, double tick_us) noexcept {
  const locomotion::Telemetry& tel = ctl_.telemetry();
  const locomotion::WalkStatus& ws = ctl_.walk_status();
  core::StateTelemetry& s = op_tel_;
  s.t_s = t;
  s.cycle = cycle;
  s.mode = OperatorModeNow();
  s.p_WB = tel.state.q.head<3>();
  const core::Quat qb(tel.state.q(6), tel.state.q(3), tel.state.q(4), tel.state.q(5));
  const core::Mat3 R = qb.normalized().toRotationMatrix();
  s.rpy_WB = core::Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                        std::atan2(R(1, 0), R(0, 0)));
  s.v_WB = R * tel.state.v.head<3>();
  s.w_B = tel.state.v.segment<3>(3);
  // Goal and progress: the pending or running goal walk, else the last goal.
  const bool pending_goal = op_pending_ && op_pending_cmd_.kind == core::OperatorCommandKind::kWalkToGoal;
  const bool running_goal = op_walk_ && op_walk_cmd_.kind == core::OperatorCommandKind::kWalkToGoal;
  s.goal_active = pending_goal || running_goal;
  const core::Vec3 goal = pending_goal ? core::Vec3(op_pending_cmd_.goal_x_m, op_pending_cmd_.goal_y_m,
                                                    op_pending_cmd_.goal_yaw_rad)
                                       : ws.goal;
  s.goal_x_m = goal.x();
  s.goal_y_m = goal.y();
  s.goal_yaw_rad = goal.z();
  s.goal_distance_m = std::hypot(goal.x() - s.p_WB.x(), goal.y() - s.p_WB.y());
  s.goal_yaw_error_rad = std::remainder(goal.z() - s.rpy_WB.z(), 2.0 * M_PI);
  s.goal_reached = !s.goal_active && ws.goal_reached && ws.phase == locomotion::WalkPhase::kIdle;
  const bool vel = op_walk_ && op_walk_cmd_.kind == core::OperatorCommandKind::kVelocity &&
                   ws.phase == locomotion::WalkPhase::kWalking;
  s.cmd_vx_mps = vel ? op_walk_cmd_.vx_mps : 0.0;
  s.cmd_vy_mps = vel ? op_walk_cmd_.vy_mps : 0.0;
  s.cmd_wz_radps = vel ? op_walk_cmd_.wz_radps : 0.0;
  // Contact plan: the planned footsteps still ahead.
  s.stance = tel.stance;
  const core::ContactPlan& plan = ctl_.planned_plan();
  s.plan_seq = plan.seq;
  s.steps_remaining = 0;
  s.footsteps = 0;
  const bool walking_plan = mode_ == Mode::kWalk;
  for (int k = 0; walking_plan && k < plan.count; ++k) {
    const core::Contact& c = plan.contact[static_cast<std::size_t>(k)];
    if (!(c.t_touchdown > t) || !std::isfinite(c.t_touchdown)) continue;
    ++s.steps_remaining;
    if (s.footsteps < core::kTelemetryFootsteps) {
      core::TelemetryFootstep& f = s.footstep[static_cast<std::size_t>(s.footsteps++)];
      f.foot = c.foot;
      f.x_m = c.p_WS.x();
      f.y_m = c.p_WS.y();
      f.yaw_rad = c.yaw;
      f.t_touchdown_s = c.t_touchdown;
    }
  }
  // MPC and planner (the last solve's figures).
  s.mpc_seq = tel.mpc_seq;
  s.mpc_age_s = tel.mpc_age_s;
  s.mpc_solve_ms = tel.mpc_solve_ms;
  s.mpc_iterations = tel.mpc_iterations;
  s.mpc_status = 0;
  s.mpc_failures = 0;
  s.planner_ran = tel.planner_ran;
  s.planner_status = static_cast<std::uint8_t>(tel.planner_status);
  s.planner_us = tel.planner_solve_us;
  s.planner_clearance_m = std::isfinite(tel.planner_clearance_m) ? tel.planner_clearance_m : -1.0;
  s.planner_safe = tel.planner_safe;
  s.tick_us = tick_us;
  s.wbc_us = io.wbc_us;
  s.overruns = stats_.overruns;
  const core::FaultSet& faults = supervisor_.faults();
  s.fault_mask = faults.mask();
  s.first_fault = static_cast<std::uint8_t>(faults.first().id);
  s.first_fault_cycle = faults.first().cycle;
  const std::int64_t hb = link_->last_heartbeat_ns();
  s.heartbeat_age_s = hb == hal::OperatorLink::kNever ? -1.0 : static_cast<double>(op_now_ns_ - hb) * 1e-9;
  s.last_command_sender = op_last_cmd_.sender;
  s.last_command_seq = op_last_cmd_.seq;
  s.last_command_kind = op_last_cmd_.kind;
  // Obstacles: the source's own age and freshness where it has them (hal/lcm), else from the set.
  s.obstacles = obstacles_.count;
  const double source_age = hal_.obstacles.age_s();
  s.obstacle_age_s = source_age >= 0.0 ? source_age : (obstacles_.count > 0 ? t - obstacles_.t : -1.0);
  const core::ObstacleFreshness fresh = hal_.obstacles.freshness();
  s.obstacle_freshness = fresh != core::ObstacleFreshness::kNever
                             ? fresh
                             : (obstacles_.count > 0 ? core::ObstacleFreshness::kFresh : core::ObstacleFreshness::kNever);
  link_->PublishTelemetry(s);
  ++op_stats_.telemetry;
  // Events: mode changes, newly latched faults.
  if (s.mode != op_logged_mode_) {
    Emit(core::OperatorEventKind::kModeChange, static_cast<std::int32_t>(s.mode),
         static_cast<double>(op_logged_mode_), cycle, t, nullptr);
    op_logged_mode_ = s.mode;
  }
  const std::uint64_t mask = faults.mask();
  if (mask != op_logged_faults_) {
    for (int id = 1; id < static_cast<int>(core::FaultId::kCount); ++id) {
      const std::uint64_t bit = std::uint64_t{1} << static_cast<unsigned>(id);
      if ((mask & bit) == 0 || (op_logged_faults_ & bit) != 0) continue;
      Emit(core::OperatorEventKind::kFault, id, faults.record(static_cast<core::FaultId>(id)).value, cycle, t,
           nullptr);
    }
    op_logged_faults_ = mask;
  }
}

std::uint64_t RtLoop::WaitForNextPeriod(std::uint64_t cycle) noexcept {
  // Next absolute deadline; overrun policy: skip missed periods, stay on the grid.
  deadline_ns_ += period_ns_;
  const std::int64_t now = hal_.clock.now_ns();
  if (now > deadline_ns_) {
    ++stats_.overruns;
    ++consecutive_overruns_;
    const std::int64_t missed = (now - deadline_ns_) / period_ns_ + 1;
    stats_.skipped_periods += static_cast<std::uint64_t>(missed);
    deadline_ns_ += missed * period_ns_;
    cycle += static_cast<std::uint64_t>(missed);
  } else {
    consecutive_overruns_ = 0;
  }
  if (consecutive_overruns_ > stats_.max_consecutive_overruns) stats_.max_consecutive_overruns = consecutive_overruns_;
  if (cfg_.lockstep) {
    const ScopedAllocPause pause;  // lockstep: the simulated physics runs here, standing in for the plant
    hal_.clock.SleepUntil(deadline_ns_);
  } else {
    hal_.clock.SleepUntil(deadline_ns_);  // real time: nothing paused (a simulated plant stepped here counts too)
  }
  if (!cfg_.lockstep) stats_.period_error_us.Add(static_cast<double>(hal_.clock.now_ns() - deadline_ns_) * 1e-3);
  return cycle;
}

// ---- The loop ------------------------------------------------------------------------------------------------

int RtLoop::Run() {
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / cfg_.rate_hz));
  t0_ns_ = hal_.clock.now_ns();
  deadline_ns_ = t0_ns_;
  hal_.obstacles.SetLoopEpoch(t0_ns_);  // loop time 0 for sources that carry stamps into it (hal/lcm)
  consecutive_overruns_ = 0;
  Start();

  AllocCounter::Begin();  // start-up is over: from here the loop's own code must not allocate
  for (std::uint64_t cycle = 0;; ++cycle) {
    const double tick_start_us = NowUs();
    const double t = static_cast<double>(deadline_ns_ - t0_ns_) * 1e-9;
    TickIo io;
    io.cpu_start_us = ThreadCpuUs();
    (void)ReadHal(cycle, &io);       // joints, IMU, obstacles; the backend's own faults
    Update(cycle, t, &io);           // estimator, mode machine, the mode's command
    SuperviseAndWrite(cycle, t, &io); // safety checks on measurements and command, then the HAL write
    Record(cycle, t, io, tick_start_us);
    stats_.cycles = cycle + 1;
    if (exit_.load(std::memory_order_relaxed) || t + 0.5 / cfg_.rate_hz >= cfg_.duration_s) break;
    cycle = WaitForNextPeriod(cycle);
  }
  stats_.rt_heap_allocations = AllocCounter::End();
  if (log_ != nullptr) log_->Drain();
  return supervisor_.faults().any() ? 1 : 0;
}

}  // namespace strider::firmware
