// SPDX-License-Identifier: MIT
// The RT loop: HAL read -> estimator -> mode machine (INIT -> DAMPING -> STAND -> WALK; stop, e-stop, any latched
// fault -> DAMPING) -> safety supervisor -> HAL write -> log record -> sleep to the next absolute deadline.
// The same code runs in lockstep simulation (the clock is the simulator's) and in real time.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>

#include "control/core/fault.hpp"
#include "control/safety/safety_supervisor.hpp"
#include "control/locomotion/controller.hpp"
#include "firmware/runtime/log_sink.hpp"
#include "firmware/runtime/timing_stats.hpp"
#include "control/core/messages/operator.hpp"
#include "hal/joint_bus.hpp"
#include "hal/operator_link.hpp"

namespace strider::firmware {

enum class Mode : std::uint8_t { kInit = 0, kDamping = 1, kStand = 2, kWalk = 3 };
const char* ToString(Mode m) noexcept;

struct LoopConfig {
  double rate_hz = 1000.0;
  double duration_s = std::numeric_limits<double>::infinity();  ///< loop time after which Run() returns
  double damping_s = 0.05;       ///< initial damping before the stand ramp
  double stand_ramp_s = 1.0;     ///< posture ramp to the nominal stance
  bool walk_after_stand = false; ///< enter WALK (MPC + WBC) when the ramp completes
  bool lockstep = true;          ///< drain the log synchronously (deterministic, no drops)
  safety::SafetyConfig safety;
};

/// Per-tick hook of the composition root (the simulator fills ground truth into the record; tests inspect).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  /// Called after the command was written, before the record is logged. @rt safe in real time
  virtual void OnTick(std::uint64_t cycle, double t, Mode mode, LogRecord* record) noexcept = 0;
  /// The controller's truth override for this tick (nullptr: use the estimator).
  virtual const core::RobotState* Truth() noexcept { return nullptr; }
  /// Called right after the HAL reads of INIT and of every tick, before the mode machine: the composition root
  /// latches faults only its backend can see (CAN bus-off, error-passive) into the supervisor's set. @rt safe
  virtual void OnHalRead(std::uint64_t cycle, core::FaultSet* faults) noexcept {
    (void)cycle;
    (void)faults;
  }
};

struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;           ///< deadlines missed (real time)
  std::uint64_t skipped_periods = 0;    ///< periods skipped by the overrun policy
  int max_consecutive_overruns = 0;
  std::uint64_t rt_heap_allocations = 0;  ///< allocations in the loop's own code after start-up
  std::uint64_t wbc_failures = 0;
  TimingStats tick_us;     ///< whole tick compute time [us] (wall clock)
  TimingStats wbc_us;      ///< estimator + WBC (dynamics + QP) [us]
  TimingStats planner_us;  ///< footstep planner solves, wherever they ran (its thread, or lockstep inline) [us]
  /// Planner work inside the RT tick [us]: request and reply copies (not a lockstep inline solve, which stands in
  /// for the planner thread), per tick that touched the planner.
  TimingStats planner_tick_us;
  /// The RT tick's own compute [us]: the tick without HAL I/O (simulation: the plant step), without the simulation
  /// observer, and without lockstep's inline MPC and planner solves (their threads' stand-ins). Wall clock.
  TimingStats tick_compute_us;
  /// The same as thread CPU time [us]: what the tick computed, without the time it was preempted.
  TimingStats tick_compute_cpu_us;
  TimingStats period_error_us;  ///< |actual wake-up - deadline| [us] (real time)
};

/// What the loop did with the operator link's commands (hal::OperatorLink; all zero without a link).
struct OperatorStats {
  std::uint64_t commands = 0;          ///< commands taken from the link
  std::uint64_t applied = 0;           ///< ... that the mode machine acted on (kCommandApplied events)
  std::uint64_t refused = 0;           ///< ... that it refused (kCommandRejected events: mode, controller verdict)
  std::uint64_t estops = 0;            ///< e-stops taken
  std::uint64_t heartbeat_losses = 0;  ///< walks stopped because the heartbeat was lost
  std::uint64_t goals_reached = 0;     ///< kGoalReached events
  std::uint64_t events = 0;            ///< events handed to the link
  std::uint64_t telemetry = 0;         ///< telemetry samples offered to the link (one per tick)
  std::uint64_t obstacles_stale = 0;   ///< times the obstacle source's data went stale (kObstaclesStale events)
  std::uint64_t obstacle_stops = 0;    ///< ... of them with an operator walk under way, which was stopped
};

class RtLoop {
 public:
  /// Heartbeat timeout of an operator-commanded walk: no heartbeat for longer -> stop at the next double stance.
  static constexpr double kHeartbeatTimeoutS = 0.5;

  RtLoop(hal::Hal hal, locomotion::Controller& controller, const core::RobotDescription& desc, const LoopConfig& config,
         LogSink* log, TickObserver* observer);

  /// Runs until duration_s or a stop; returns 0, or 1 when a fault is latched (faults() names it).
  /// Overrun policy: when a tick ends past its deadline the loop does not try to catch up; it skips the missed
  /// periods and resumes on the original period grid (counted in overruns / skipped_periods). @rt safe loop body
  int Run();

  void RequestStop() noexcept { stop_.store(true); }        ///< WALK -> STAND (thread-safe)
  void RequestEstop() noexcept { estop_.store(true); }      ///< latches kEstop -> DAMPING (thread-safe)
  void RequestWalk() noexcept { walk_.store(true); }        ///< STAND -> WALK when the ramp is done
  void RequestExit() noexcept { exit_.store(true); }        ///< Run() returns after this tick

  /// The operator link (nullptr: none, the loop behaves exactly as without one). Per tick the loop calls Poll()
  /// with the tick's loop time [ns], takes every command (e-stop first: kEstop latched, damping in the same tick),
  /// runs the operator rules of the mode machine (hal/lcm/README.md "What the robot does with commands"), and
  /// publishes telemetry and events. Must outlive Run(). @rt init-only
  void SetOperatorLink(hal::OperatorLink* link) noexcept { link_ = link; }
  const OperatorStats& operator_stats() const noexcept { return op_stats_; }

  const LoopStats& stats() const noexcept { return stats_; }
  const core::FaultSet& faults() const noexcept { return supervisor_.faults(); }
  Mode mode() const noexcept { return mode_; }

 private:
  /// What the phases of one tick hand each other.
  struct TickIo {
    core::Status joints_status = core::Status::kOk;
    core::Status imu_status = core::Status::kOk;
    core::Status estimator_status = core::Status::kOk;
    double wbc_us = 0.0;         ///< estimator + WBC compute of this tick [us] (wall clock)
    double hal_us = 0.0;         ///< HAL reads and write (in simulation: the plant) [us]
    double hal_cpu_us = 0.0;     ///< the same as thread CPU time [us]
    double cpu_start_us = 0.0;   ///< thread CPU time at the start of the tick [us]
    bool plan_required = false;  ///< the mode needs a fresh MPC plan (WALK)
  };
  /// HAL reads into the loop's buffers; returns the first read error (kOk). @rt safe
  core::Status ReadHal(std::uint64_t cycle, TickIo* io) noexcept;
  /// INIT: first read, damping command, the controller's start from the first measurement. @rt init-only
  void Start();
  /// Estimator, mode machine and the mode's command. @rt safe
  void Update(std::uint64_t cycle, double t, TickIo* io) noexcept;
  /// Safety supervisor on measurements, command, plan age, loop health and fall; then the HAL write. @rt safe
  void SuperviseAndWrite(std::uint64_t cycle, double t, TickIo* io) noexcept;
  /// The tick's log record, the observer, the tick statistics. @rt safe
  void Record(std::uint64_t cycle, double t, const TickIo& io, double tick_start_us) noexcept;
  /// Mode changes, newly latched faults and changed contact plans into the log's event and plan rings. @rt safe
  void RecordEvents(std::uint64_t cycle, double t) noexcept;
  /// Operator link: Poll, then every command taken (before the mode machine). @rt safe
  void TakeOperatorCommands(std::uint64_t cycle, double t) noexcept;
  /// One command through the mode machine's operator rules. @rt safe
  void HandleOperatorCommand(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept;
  /// A goal or velocity command to the controller, with its verdict as an event. @rt safe
  bool ApplyWalk(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept;
  /// Stop (or stand while walking): the walk ends at the next touchdown. @rt safe
  void StopOperatorWalk(std::uint64_t cycle, double t, const core::OperatorCommand& c) noexcept;
  /// WALK: the pending walk command, the heartbeat rule, the end of an operator walk. @rt safe
  void OperatorWalkRules(std::uint64_t cycle, double t) noexcept;
  /// Telemetry, mode-change and fault events to the link (end of the tick). @rt safe
  void PublishOperator(std::uint64_t cycle, double t, const TickIo& io, double tick_us) noexcept;
  /// @rt safe
  void Emit(core::OperatorEventKind kind, std::int32_t code, double value, std::uint64_t cycle, double t,
            const core::OperatorCommand* about) noexcept;
  /// The verdict on a command as an event (applied, or refused with the reason). @rt safe
  void Verdict(bool applied, core::RejectReason reason, std::uint64_t cycle, double t,
               const core::OperatorCommand& c) noexcept;
  /// @rt safe
  core::OperatorMode OperatorModeNow() const noexcept;
  /// Sleeps to the next absolute deadline; an overrun skips the missed periods (returns the advanced cycle). @rt safe
  std::uint64_t WaitForNextPeriod(std::uint64_t cycle) noexcept;

  hal::Hal hal_;
  locomotion::Controller& ctl_;
  LoopConfig cfg_;
  LogSink* log_;
  TickObserver* observer_;
  safety::SafetySupervisor supervisor_;
  Mode mode_ = Mode::kInit;
  double mode_t0_ = 0.0;
  core::ActuatedVector ramp_from_ = core::ActuatedVector::Zero();
  std::atomic<bool> stop_{false}, estop_{false}, walk_{false}, exit_{false};
  LoopStats stats_;
  // Buffers and timing of the running loop.
  core::JointSample joints_;
  core::ImuSample imu_;
  core::ObstacleSet obstacles_;
  core::JointCommandSet cmd_;
  std::int64_t period_ns_ = 0;
  std::int64_t t0_ns_ = 0;
  std::int64_t deadline_ns_ = 0;
  int consecutive_overruns_ = 0;
  // Log state of the loop (what was logged last; records filled in place).
  LogRecord rec_;
  PlanRecord plan_rec_;
  std::uint8_t logged_mode_ = 0;
  std::uint64_t logged_faults_ = 0;
  std::uint64_t walk_entry_mpc_seq_ = 0;  ///< the MPC plan seq when WALK was entered (older plans: none yet)
  // Operator link state (unused without a link).
  hal::OperatorLink* link_ = nullptr;
  OperatorStats op_stats_;
  bool op_pending_ = false;          ///< a walk command waits for WALK (stand ramp) and its verdict
  core::OperatorCommand op_pending_cmd_;
  bool op_walk_ = false;             ///< an operator walk is under way (WALK; back to STAND when it ends)
  core::OperatorCommand op_walk_cmd_;  ///< the command of that walk
  double op_idle_t_ = -1.0;          ///< when that walk's last touchdown came (-1: not yet)
  core::OperatorCommand op_last_cmd_;  ///< the last command taken
  std::int64_t op_now_ns_ = 0;       ///< loop time of this tick [ns] (Poll's clock)
  core::StateTelemetry op_tel_;      ///< filled in place (~0.5 kB)
  bool op_obstacles_stale_ = false;  ///< the obstacle source was stale at the last tick
  core::OperatorMode op_logged_mode_ = core::OperatorMode::kInit;
  std::uint64_t op_logged_faults_ = 0;
  std::uint32_t logged_plan_seq_[2] = {0, 0};
  int logged_plan_count_[2] = {0, 0};
};

}  // namespace strider::firmware
