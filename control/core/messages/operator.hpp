// SPDX-License-Identifier: MIT
// Operator link messages shared by the RT loop and the link backend: accepted commands in, state telemetry and
// events out (POD, fixed size; the wire format is the backend's, hal/lcm/messages/*.lcm).
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_dims.hpp"

namespace strider::core {

/// What an operator asked for. The wire values of hal/lcm/messages/command_t.lcm are the same numbers.
enum class OperatorCommandKind : std::uint8_t {
  kNone = 0,
  kWalkToGoal = 1,  ///< walk to (goal_x_m, goal_y_m, goal_yaw_rad), world frame, then stand
  kVelocity = 2,    ///< walk at (vx_mps, vy_mps, wz_radps), heading frame, until stop
  kStop = 3,        ///< stop at the next double stance, then stand
  kStand = 4,       ///< stand (the stand ramp from damping, or stay standing)
  kEstop = 5,       ///< damping now (kp = 0, kd > 0, tau_ff = 0), in every mode
  kHeartbeat = 6,   ///< link alive; never queued as a command (OperatorLink::last_heartbeat_ns)
};
inline constexpr int kNumOperatorCommandKinds = 7;

/// One authenticated, range-checked command as handed to the RT loop.
struct OperatorCommand {
  OperatorCommandKind kind = OperatorCommandKind::kNone;
  std::uint64_t sender = 0;     ///< sender id (random per operator session)
  std::uint64_t seq = 0;        ///< sender's sequence number (strictly increasing per sender)
  std::int64_t stamp_us = 0;    ///< sender's time stamp [us since the Unix epoch, CLOCK_REALTIME]
  std::int64_t arrival_ns = 0;  ///< loop-clock time of the tick that first saw it [ns] (OperatorLink::Poll)
  std::int64_t accepted_mono_ns = 0;  ///< CLOCK_MONOTONIC when the link accepted it [ns] (latency figures only)
  double goal_x_m = 0.0;        ///< kWalkToGoal: goal of the base, world frame [m]
  double goal_y_m = 0.0;        ///< kWalkToGoal [m]
  double goal_yaw_rad = 0.0;    ///< kWalkToGoal: heading at the goal [rad], in [-pi, pi]
  double vx_mps = 0.0;          ///< kVelocity: forward, heading frame [m/s]
  double vy_mps = 0.0;          ///< kVelocity: leftward, heading frame [m/s]
  double wz_radps = 0.0;        ///< kVelocity: yaw rate [rad/s]
};

/// Why a message from the network was not acted on. Wire values of event_t.code for kCommandRejected.
enum class RejectReason : std::uint8_t {
  kNone = 0,
  kMalformed = 1,       ///< wrong length, wrong type fingerprint, undecodable
  kNoKey = 2,           ///< the robot has no key file: nothing is authenticated, so nothing is accepted
  kBadMac = 3,          ///< HMAC-SHA256 does not verify (forged, corrupted, other key, other channel)
  kStale = 4,           ///< time stamp older than the window, or older than the link's start
  kFuture = 5,          ///< time stamp ahead of the robot's clock by more than the window
  kReplayed = 6,        ///< sequence number (or time stamp) not above the sender's last accepted one
  kTooManySenders = 7,  ///< every slot of the replay table holds a sender heard from within the window
  kBadKind = 8,         ///< unknown command kind, shape or frame
  kNonFinite = 9,       ///< a NaN or infinite field
  kOutOfRange = 10,     ///< a field outside its bound (goal range, velocity limits, obstacle sizes, count)
  kQueueFull = 11,      ///< the command queue to the RT loop was full (the RT loop is not draining it)
  kRejectedByMode = 12, ///< the RT loop's mode machine refused it (e.g. walk while in damping)
  kCount = 13,
};

/// Mode as reported to the operator (the firmware maps its own mode machine onto these).
enum class OperatorMode : std::uint8_t { kInit = 0, kDamping = 1, kStand = 2, kWalk = 3, kStopping = 4 };

/// Whether obstacle data is fresh (hal::lcm::LcmObstacleSource).
enum class ObstacleFreshness : std::uint8_t { kNever = 0, kFresh = 1, kStale = 2 };

inline constexpr int kTelemetryFootsteps = 4;  ///< upcoming footsteps carried by StateTelemetry

/// One upcoming footstep of the contact plan.
struct TelemetryFootstep {
  std::uint8_t foot = kLeft;
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;  ///< sole centre and heading, world frame
  double t_touchdown_s = 0.0;                  ///< loop time [s]
};

/// State published by the RT loop at the telemetry rate (the link adds its own statistics on the wire).
struct StateTelemetry {
  double t_s = 0.0;  ///< loop time [s]
  std::uint64_t cycle = 0;
  OperatorMode mode = OperatorMode::kInit;
  Vec3 p_WB = Vec3::Zero();    ///< estimated base position, world [m]
  Vec3 rpy_WB = Vec3::Zero();  ///< estimated base roll, pitch, yaw (Z-Y-X) [rad]
  Vec3 v_WB = Vec3::Zero();    ///< estimated base velocity, world [m/s]
  Vec3 w_B = Vec3::Zero();     ///< estimated base angular velocity, base frame [rad/s]
  // Goal and progress.
  bool goal_active = false;
  double goal_x_m = 0.0, goal_y_m = 0.0, goal_yaw_rad = 0.0;
  double goal_distance_m = 0.0;     ///< horizontal distance base -> goal [m]
  double goal_yaw_error_rad = 0.0;  ///< goal yaw - base yaw, wrapped to [-pi, pi]
  bool goal_reached = false;        ///< within the goal tolerance, standing
  double cmd_vx_mps = 0.0, cmd_vy_mps = 0.0, cmd_wz_radps = 0.0;  ///< velocity command in force
  // Contact plan.
  std::array<bool, kNumFeet> stance{};
  std::uint32_t plan_seq = 0;
  int steps_remaining = 0;
  int footsteps = 0;  ///< valid entries of `footstep`
  std::array<TelemetryFootstep, kTelemetryFootsteps> footstep{};
  // MPC and planner.
  std::uint64_t mpc_seq = 0;
  double mpc_age_s = 0.0;
  double mpc_solve_ms = 0.0;  ///< last solve, wall clock
  int mpc_iterations = 0;
  std::uint8_t mpc_status = 0;  ///< core::Status of the last solve
  std::uint64_t mpc_failures = 0;
  bool planner_ran = false;
  std::uint8_t planner_status = 0;  ///< core::Status
  double planner_us = 0.0;
  double planner_clearance_m = -1.0;  ///< smallest clearance of the plan to an obstacle (-1: none)
  bool planner_safe = true;
  // Timing (wall clock, this tick).
  double tick_us = 0.0;
  double wbc_us = 0.0;
  std::uint64_t overruns = 0;
  // Faults (core::FaultSet).
  std::uint64_t fault_mask = 0;
  std::uint8_t first_fault = 0;  ///< core::FaultId
  std::uint64_t first_fault_cycle = 0;
  // The link as the RT loop sees it.
  double heartbeat_age_s = -1.0;  ///< loop time since the last valid heartbeat (-1: none yet)
  std::uint64_t last_command_sender = 0;
  std::uint64_t last_command_seq = 0;
  OperatorCommandKind last_command_kind = OperatorCommandKind::kNone;
  // Obstacles as the planner sees them.
  int obstacles = 0;
  double obstacle_age_s = -1.0;  ///< -1: none yet
  ObstacleFreshness obstacle_freshness = ObstacleFreshness::kNever;
};

enum class OperatorEventKind : std::uint8_t {
  kNone = 0,
  kModeChange = 1,       ///< code = new OperatorMode, value = previous mode
  kFault = 2,            ///< code = core::FaultId, value = the fault's value
  kCommandAccepted = 3,  ///< the link authenticated and queued it: code = OperatorCommandKind
  kCommandRejected = 4,  ///< not acted on (link or RT loop): code = RejectReason, value = OperatorCommandKind (0: unknown)
  kHeartbeatLost = 5,    ///< value = heartbeat age [s]
  kObstaclesStale = 6,   ///< value = obstacle age [s]
  kGoalReached = 7,      ///< value = final distance to the goal [m]
  kObstaclesRejected = 8,  ///< an obstacle message not acted on: code = RejectReason
  kCommandApplied = 9,     ///< the RT loop's mode machine acted on it: code = OperatorCommandKind
};

/// A discrete event (RT loop or link), published once.
struct OperatorEvent {
  OperatorEventKind kind = OperatorEventKind::kNone;
  std::int32_t code = 0;
  double value = 0.0;
  double t_s = 0.0;  ///< loop time [s] (link events: the link's monotonic time since start)
  std::uint64_t cycle = 0;
  std::uint64_t command_sender = 0;  ///< the command it concerns (0: none)
  std::uint64_t command_seq = 0;
};

}  // namespace strider::core
