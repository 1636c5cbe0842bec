// SPDX-License-Identifier: MIT
#include "firmware/rt_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "firmware/alloc_counter.hpp"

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

RtLoop::RtLoop(hal::Hal hal, Controller& controller, const core::RobotDescription& desc, const LoopConfig& config,
               LogSink* log, TickObserver* observer)
    : hal_(hal), ctl_(controller), cfg_(config), log_(log), observer_(observer) {
  supervisor_.Init(config.safety, desc);
  walk_.store(config.walk_after_stand);
}

int RtLoop::Run() {
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg_.rate_hz));
  const std::int64_t t0_ns = hal_.clock.now_ns();
  std::int64_t deadline = t0_ns;
  core::JointSample joints;
  core::ImuSample imu;
  core::ObstacleSet obstacles;
  core::JointCommandSet cmd;
  int consecutive_overruns = 0;

  // INIT: the HAL must answer with sane values before anything is commanded.
  {
    const core::Status sj = hal_.joints.Read(&joints);
    const core::Status si = hal_.imu.Read(&imu);
    (void)hal_.obstacles.Read(&obstacles);
    if (observer_ != nullptr) observer_->OnHalRead(0, &supervisor_.mutable_faults());
    TickInput in{0.0, &joints, &imu, &obstacles, observer_ ? observer_->Truth() : nullptr};
    safety::SupervisorInput sin;
    sin.joints = &joints;
    sin.hal_read_ok = sj == core::Status::kOk && si == core::Status::kOk;
    sin.hal_error_code = static_cast<int>(sj != core::Status::kOk ? sj : si);
    ctl_.Damping(&cmd);
    supervisor_.Check(sin, cmd);
    if (!supervisor_.faults().any() && ctl_.Start(in) != core::Status::kOk)
      supervisor_.mutable_faults().Latch(core::FaultId::kNonFiniteState, 0, -1, 0.0);
    mode_ = Mode::kDamping;
    mode_t0_ = 0.0;
  }

  AllocCounter::Begin();  // start-up is over: from here the loop's own code must not allocate
  for (std::uint64_t cycle = 0;; ++cycle) {
    const double tick_start_us = NowUs();
    const double t = static_cast<double>(deadline - t0_ns) * 1e-9;
    const core::Status sj = hal_.joints.Read(&joints);
    const core::Status si = hal_.imu.Read(&imu);
    (void)hal_.obstacles.Read(&obstacles);  // kWouldBlock keeps the previous set
    if (observer_ != nullptr) observer_->OnHalRead(cycle, &supervisor_.mutable_faults());
    TickInput in{t, &joints, &imu, &obstacles, observer_ ? observer_->Truth() : nullptr};

    const double est_start = NowUs();
    const core::Status se = ctl_.Estimate(in);
    double wbc_us = NowUs() - est_start;

    if (estop_.load(std::memory_order_relaxed))
      supervisor_.mutable_faults().Latch(core::FaultId::kEstop, cycle, -1, 1.0);
    // Mode machine.
    core::Status sw = core::Status::kOk;
    bool plan_required = false;
    if (supervisor_.faults().any()) mode_ = Mode::kDamping;
    switch (mode_) {
      case Mode::kInit:
      case Mode::kDamping:
        ctl_.Damping(&cmd);
        if (!supervisor_.faults().any() && t - mode_t0_ >= cfg_.damping_s) {
          mode_ = Mode::kStand;
          mode_t0_ = t;
          ramp_from_ = ctl_.measured_q();
        }
        break;
      case Mode::kStand: {
        const double alpha = cfg_.stand_ramp_s > 0.0 ? (t - mode_t0_) / cfg_.stand_ramp_s : 1.0;
        sw = ctl_.Stand(alpha, ramp_from_, &cmd);
        if (sw != core::Status::kOk) ctl_.Damping(&cmd);
        if (alpha >= 1.0 && walk_.load(std::memory_order_relaxed) && !stop_.load(std::memory_order_relaxed)) {
          mode_ = Mode::kWalk;
          mode_t0_ = t;
        }
        break;
      }
      case Mode::kWalk: {
        const double w0 = NowUs();
        sw = ctl_.Walk(in, &cmd);
        const Telemetry& tel = ctl_.telemetry();
        wbc_us += NowUs() - w0 - tel.mpc_call_us - tel.planner_us;
        if (tel.planner_ran) stats_.planner_us.Add(tel.planner_us);
        if (sw != core::Status::kOk) ++stats_.wbc_failures;
        plan_required = true;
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
    stats_.wbc_us.Add(wbc_us);

    // Safety: measurements, the command, plan age, loop health, fall.
    const Telemetry& tel = ctl_.telemetry();
    safety::SupervisorInput sin;
    sin.cycle = cycle;
    sin.joints = &joints;
    sin.hal_read_ok = sj == core::Status::kOk && si == core::Status::kOk && se != core::Status::kInvalidInput;
    sin.hal_error_code = static_cast<int>(sj != core::Status::kOk ? sj : (si != core::Status::kOk ? si : se));
    sin.plan_required = plan_required;
    sin.plan_age_s = tel.mpc_seq > 0 ? tel.mpc_age_s : (t - mode_t0_);
    sin.consecutive_overruns = consecutive_overruns;
    sin.base_height_m = tel.state.q(2);
    sin.tilt_rad = Tilt(tel.state.q);
    const bool had_fault = supervisor_.faults().any();
    if (supervisor_.Check(sin, cmd) && !had_fault) {
      mode_ = Mode::kDamping;
      mode_t0_ = t;
      ctl_.Damping(&cmd);
    }
    supervisor_.Sanitise(joints, ctl_.params().damping_kd, &cmd);
    cmd.cycle = cycle;
    (void)hal_.joints.Write(cmd);

    // Log record.
    LogRecord rec;
    rec.t = t;
    rec.cycle = cycle;
    rec.mode = static_cast<std::uint8_t>(mode_);
    rec.faults = supervisor_.faults().mask();
    rec.est_base = tel.state.q.head<3>();
    const core::Quat qb(tel.state.q(6), tel.state.q(3), tel.state.q(4), tel.state.q(5));
    // Z-Y-X (yaw, pitch, roll) in the usual ranges (|roll|, |yaw| <= pi, |pitch| <= pi/2); Eigen's eulerAngles()
    // puts its first angle in [0, pi] and so flips all three near yaw = 0.
    const core::Mat3 R = qb.toRotationMatrix();
    rec.rpy = core::Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
    rec.com = tel.com;
    rec.com_ref = tel.com_ref;
    for (std::size_t f = 0; f < 2; ++f) {
      rec.foot[f] = tel.foot[f];
      rec.stance[f] = tel.stance[f] ? 1 : 0;
      rec.foot_ref[f] = tel.foot_ref[f];
      rec.fz[f] = tel.foot_force[f].z();
    }
    rec.mpc_seq = tel.mpc_seq;
    rec.mpc_age = tel.mpc_age_s;
    rec.plan_seq = tel.plan_seq;
    rec.mpc_solved = tel.mpc_submitted ? 1 : 0;
    rec.mpc_solve_ms = tel.mpc_submitted ? tel.mpc_solve_ms : 0.0;
    rec.mpc_iterations = tel.mpc_submitted ? tel.mpc_iterations : 0;
    rec.planner_ran = tel.planner_ran ? 1 : 0;
    rec.planner_us = tel.planner_ran ? tel.planner_us : 0.0;
    rec.planner_iterations = tel.planner_iterations;
    rec.planner_clearance = std::isfinite(tel.planner_clearance_m) ? tel.planner_clearance_m : -1.0;
    rec.planner_safe = tel.planner_safe ? 1 : 0;
    rec.wbc_us = wbc_us;
    rec.wbc_iterations = tel.wbc_iterations;
    rec.wbc_status = static_cast<int>(tel.wbc_status);
    if (observer_ != nullptr) observer_->OnTick(cycle, t, mode_, &rec);
    rec.tick_us = NowUs() - tick_start_us;
    stats_.tick_us.Add(rec.tick_us);
    if (log_ != nullptr) {
      log_->Push(rec);
      if (cfg_.lockstep && (cycle % 256) == 0) {
        const ScopedAllocPause pause;  // stands in for the log worker thread
        log_->Drain();
      }
    }
    stats_.cycles = cycle + 1;
    if (exit_.load(std::memory_order_relaxed) || t + 0.5 / cfg_.rate_hz >= cfg_.duration_s) break;

    // Next absolute deadline; overrun policy: skip missed periods, stay on the grid.
    deadline += period_ns;
    const std::int64_t now = hal_.clock.now_ns();
    if (now > deadline) {
      ++stats_.overruns;
      ++consecutive_overruns;
      const std::int64_t missed = (now - deadline) / period_ns + 1;
      stats_.skipped_periods += static_cast<std::uint64_t>(missed);
      deadline += missed * period_ns;
      cycle += static_cast<std::uint64_t>(missed);
    } else {
      consecutive_overruns = 0;
    }
    if (consecutive_overruns > stats_.max_consecutive_overruns) stats_.max_consecutive_overruns = consecutive_overruns;
    {
      const ScopedAllocPause pause;  // lockstep: the simulated physics runs here
      hal_.clock.SleepUntil(deadline);
    }
    if (!cfg_.lockstep) stats_.period_error_us.Add(static_cast<double>(hal_.clock.now_ns() - deadline) * 1e-3);
  }
  stats_.rt_heap_allocations = AllocCounter::End();
  if (log_ != nullptr) log_->Drain();
  return supervisor_.faults().any() ? 1 : 0;
}

}  // namespace strider::firmware
