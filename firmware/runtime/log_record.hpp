// SPDX-License-Identifier: MIT
// What the RT loop logs, as the flight log's fixed-size records (firmware/loaders/flight_log.hpp; their schema, with
// names, types and units, is written into every log file by firmware/runtime/log_schema.cpp). The RT thread fills
// these PODs and pushes them into fixed rings (LogSink); only the log worker does I/O.
//
// Streams (id name, when):
//   1 state     every logged tick: mode, faults, estimated base/torso, CoM and reference, soles and references,
//               stance, WBC forces, MPC / planner / WBC status (the columns of the old log.csv)
//   2 truth     every logged tick, simulation only: ground-truth base, CoM, soles, clearance, obstacle centres
//   3 joints    every logged tick: per actuated joint measured q, qd, tau, temperature, driver flags, reply age,
//               and the command sent (q_des, qd_des, tau_ff, kp, kd)
//   4 obstacles every logged tick while the controller has obstacles (and the tick the set empties): all of them
//   5 timing    every logged tick: wall-clock figures (not deterministic): tick, WBC, planner, MPC solve times
//   6 plan      when the contact plan changes (nominal or planned): every contact of it
//   7 events    as they happen, never decimated: mode changes, faults, log degradation, run start/end, ring drops,
//               reserved: operator command and verdict ([ops])
//   8 operator  reserved for [ops]: every operator command received and the verdict on it
// Every record starts with the control cycle (t = cycle / rate_hz); floats are f32 (1 um at 10 m) except times.
// Members are ordered so that no record has padding (static_asserts below); spare bytes are explicit and zero.
#pragma once

#include <array>
#include <climits>
#include <cstdint>

#include "control/core/robot_dims.hpp"

namespace strider::firmware {

inline constexpr int kLogJoints = core::kNumActuated;
inline constexpr int kLogObstacles = core::kMaxObstacles;
inline constexpr int kLogContacts = core::kMaxContacts;

enum class LogStream : std::uint16_t {
  kState = 1, kTruth = 2, kJoints = 3, kObstacles = 4, kTiming = 5, kPlan = 6, kEvents = 7, kOperator = 8,
};

struct StateRecord {
  std::uint64_t cycle = 0;
  double t = 0.0;                ///< loop time [s]
  std::uint64_t mpc_seq = 0;
  std::uint32_t faults = 0;      ///< bit mask of core::FaultId
  std::uint32_t plan_seq = 0;
  float est[3] = {};             ///< estimated base position [m]
  float rpy[3] = {};             ///< estimated torso roll pitch yaw [rad]
  float est_v[3] = {};           ///< estimated base velocity (world) [m/s]
  float com[3] = {}, com_ref[3] = {};
  float foot[2][3] = {}, foot_ref[2][3] = {};
  float fz[2] = {};              ///< WBC contact forces [N]
  float mpc_age = 0.0F;          ///< [s]
  float planner_clearance = 0.0F;  ///< [m] (-1: none)
  std::uint16_t mpc_iterations = 0, planner_iterations = 0, wbc_iterations = 0;
  std::uint8_t mode = 0;         ///< 0 init 1 damping 2 stand 3 walk
  std::uint8_t stance[2] = {};
  std::uint8_t mpc_solved = 0, planner_ran = 0, planner_safe = 1;
  std::int8_t wbc_status = 0, planner_status = 0;
  std::uint8_t spare[6] = {};
};
static_assert(sizeof(StateRecord) == 176, "StateRecord: no padding");

struct TruthRecord {
  std::uint64_t cycle = 0;
  float base[3] = {};            ///< [m]
  float quat[4] = {};            ///< base orientation x y z w
  float vel[3] = {};             ///< base linear velocity (world) [m/s]
  float com[3] = {};
  float foot[2][3] = {};
  float clearance = 0.0F;        ///< robot-obstacle distance [m] (-1: no obstacle)
  float obstacle[kLogObstacles][3] = {};  ///< centres [m]
  std::uint8_t obstacles = 0;
  std::uint8_t spare[7] = {};
};
static_assert(sizeof(TruthRecord) == 8 + 4 * (3 + 4 + 3 + 3 + 6 + 1 + 3 * kLogObstacles) + 8, "TruthRecord: no padding");

/// Joint positions, rates and torques are fixed-point (value = stored * scale): finer than the encoders and torque
/// estimates, and slowly changing integers compress ~10x better than floats whose low mantissa bits are noise.
/// INT32_MIN stands for a value that was not finite; values beyond the range saturate.
inline constexpr double kLogQScale = 1e-5;    ///< [rad]
inline constexpr double kLogQdScale = 1e-4;   ///< [rad/s]
inline constexpr double kLogTauScale = 1e-3;  ///< [N m]

inline std::int32_t LogFixed(double v, double scale) noexcept {
  if (!(v == v)) return INT32_MIN;
  const double x = v / scale;
  if (x >= 2147483647.0) return INT32_MAX;
  if (x <= -2147483647.0) return INT32_MIN + 1;
  return static_cast<std::int32_t>(x < 0.0 ? x - 0.5 : x + 0.5);
}

struct JointsRecord {
  std::uint64_t cycle = 0;
  std::int32_t q[kLogJoints] = {}, qd[kLogJoints] = {}, tau[kLogJoints] = {};  ///< measured (fixed point)
  std::int32_t q_des[kLogJoints] = {}, qd_des[kLogJoints] = {}, tau_ff[kLogJoints] = {};  ///< command
  float kp[kLogJoints] = {}, kd[kLogJoints] = {};
  std::int16_t temperature[kLogJoints] = {};  ///< [0.01 degC]
  std::uint8_t error_flags[kLogJoints] = {};
  std::uint8_t age[kLogJoints] = {};          ///< reply age [cycles], saturated at 255
  std::uint8_t spare[4] = {};
};
static_assert(sizeof(JointsRecord) == 8 + 8 * 4 * kLogJoints + 4 * kLogJoints + 4, "JointsRecord: no padding");

struct ObstaclesRecord {
  std::uint64_t cycle = 0;
  double t_meas = 0.0;  ///< measurement time [s]
  float p[3][kLogObstacles] = {};  ///< centres, by axis [m]
  float v[3][kLogObstacles] = {};  ///< velocities [m/s]
  float size[3][kLogObstacles] = {};
  std::uint8_t id[kLogObstacles] = {};
  std::uint8_t shape[kLogObstacles] = {};  ///< 0 sphere 1 cylinder 2 box (core::ShapeType)
  std::uint8_t count = 0;
  std::uint8_t spare[7] = {};
};
static_assert(sizeof(ObstaclesRecord) == 16 + 9 * 4 * kLogObstacles + 2 * kLogObstacles + 8, "no padding");

struct TimingRecord {
  std::uint64_t cycle = 0;
  std::uint64_t mono_ns = 0;  ///< CLOCK_MONOTONIC at the start of the tick [ns]
  float tick_us = 0.0F, wbc_us = 0.0F, planner_us = 0.0F, mpc_solve_ms = 0.0F;
};
static_assert(sizeof(TimingRecord) == 32, "TimingRecord: no padding");

struct PlanRecord {
  std::uint64_t cycle = 0;
  double t_touchdown[kLogContacts] = {};  ///< [s] (-inf: before the log)
  double t_liftoff[kLogContacts] = {};    ///< [s] (inf: stays)
  float x[kLogContacts] = {}, y[kLogContacts] = {}, z[kLogContacts] = {}, yaw[kLogContacts] = {};
  std::uint32_t seq = 0;
  std::uint8_t kind = 0;  ///< 0 nominal 1 planned
  std::uint8_t count = 0;
  std::uint8_t foot[kLogContacts] = {};
  std::uint8_t spare[2] = {};
};
static_assert(sizeof(PlanRecord) == 8 + 16 * kLogContacts + 16 * kLogContacts + 8 + kLogContacts, "no padding");

enum class EventKind : std::uint16_t {
  kRunStart = 1,   ///< text: program; value: rate [Hz]
  kRunEnd = 2,     ///< text: "clean" / reason; code: exit code
  kMode = 3,       ///< code: new mode; value: previous mode
  kFault = 4,      ///< code: core::FaultId; index, value: FaultRecord
  kLog = 5,        ///< code: LogEventCode; value, value2: counters
  kRingDrops = 6,  ///< value: records dropped by a full ring so far
  kMarker = 7,     ///< free text from the program
  // Reserved for [ops] (operator commands over LCM): the stream `operator` holds the full record; these events put
  // the command and its verdict on the run's time line.
  kOperatorCommand = 16,  ///< code: command id; index: sequence; text: sender / command name
  kOperatorVerdict = 17,  ///< code: 0 accepted 1 rejected; index: sequence; value: reason code; text: reason
};

enum class LogEventCode : std::uint16_t {
  kDegraded = 1,        ///< value: records lost so far; text: why (write error, budget, disk low)
  kRecovered = 2,       ///< value: records lost so far
  kFullTierOff = 3,     ///< the full-rate tier was switched off (its writes failed)
  kFaultWindow = 4,     ///< value: start of the pinned full-rate window [s]; value2: its end [s]
  kEvicted = 5,         ///< value: files evicted so far; value2: bytes evicted so far
};

struct EventRecord {
  std::uint64_t cycle = 0;
  double value = 0.0, value2 = 0.0;
  std::int32_t index = -1;
  std::uint16_t kind = 0, code = 0;
  char text[40] = {};
};
static_assert(sizeof(EventRecord) == 72, "EventRecord: no padding");

/// Reserved for [ops]: one operator command as received and the verdict of the command gate on it.
struct OperatorRecord {
  std::uint64_t cycle = 0;
  std::uint64_t seq = 0;       ///< the command's sequence number
  double t_received = 0.0;     ///< loop time when it arrived [s]
  float args[6] = {};          ///< command arguments (e.g. vx vy yaw_rate) in the command's units
  std::uint16_t command = 0;   ///< command id (the [ops] message's enum)
  std::uint8_t verdict = 0;    ///< 0 accepted 1 rejected 2 expired
  std::uint8_t auth = 0;       ///< 0 unauthenticated 1 authenticated
  std::uint32_t reason = 0;    ///< rejection reason code
  char sender[16] = {};
  char name[16] = {};
};
static_assert(sizeof(OperatorRecord) == 8 + 8 + 8 + 24 + 2 + 1 + 1 + 4 + 32, "OperatorRecord: no padding");

/// One control tick as the RT loop pushes it (the worker splits it into the stream records).
struct LogRecord {
  StateRecord state;
  JointsRecord joints;
  TimingRecord timing;
  TruthRecord truth;
  ObstaclesRecord obstacles;
  bool has_truth = false;  ///< the simulator filled `truth`
};

/// Float helpers for the RT side.
template <typename V>
inline void Put3(float (&dst)[3], const V& v) noexcept {
  dst[0] = static_cast<float>(v.x());
  dst[1] = static_cast<float>(v.y());
  dst[2] = static_cast<float>(v.z());
}

}  // namespace strider::firmware
