// SPDX-License-Identifier: MIT
// The "timing", "mpc", "planner" and "wbc" parts of summary.json (strider-sim and strider-fw): the loop's timing
// statistics, the MPC's and the planner's counters and, in lockstep, the latency models the run used.
#pragma once

#include "control/locomotion/mpc_client.hpp"
#include "control/locomotion/planner_client.hpp"
#include "control/wbc/whole_body_controller.hpp"
#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "firmware/runtime/timing_stats.hpp"

namespace strider::firmware {

/// {"count", "p50", "p99", "max"} of one timing statistic.
inline void StatsJson(JsonWriter& j, const char* key, const TimingStats& s) {
  j.BeginObject(key)
      .Integer("count", static_cast<long long>(s.count()))
      .Number("p50", s.Percentile(50))
      .Number("p99", s.Percentile(99))
      .Number("max", s.max())
      .EndObject();
}

/// "mpc": solves, failures, outcome classes, iterations (p50, p99 of the completed solves), deadline misses and,
/// lockstep only, the latency model with the solves that exceeded it, and the snapshots that waited.
inline void MpcJson(JsonWriter& j, const locomotion::MpcClient& mpc, const locomotion::MpcLatencyModel& model,
                    double iterations_p50, double iterations_p99) {
  const locomotion::MpcOutcomeCounts c = mpc.outcomes();
  j.BeginObject("mpc");
  j.Integer("solves", static_cast<long long>(mpc.solves()));
  j.Integer("failures", static_cast<long long>(mpc.failures()));
  j.Integer("optimal", static_cast<long long>(c.optimal));
  j.Integer("acceptable", static_cast<long long>(c.acceptable));
  j.Integer("capped", static_cast<long long>(c.capped));
  if (iterations_p50 >= 0.0) j.Number("iterations_p50", iterations_p50);  // < 0: not collected by this program
  if (iterations_p99 >= 0.0) j.Number("iterations_p99", iterations_p99);
  j.Integer("deadline_misses", static_cast<long long>(mpc.deadline_misses()));
  if (mpc.solves_inline()) {
    j.BeginObject("latency_model")
        .String("form", "fixed_ms + per_iteration_ms * iterations + per_factorization_ms * extra_factorizations")
        .Number("fixed_ms", model.fixed_ms)
        .Number("per_iteration_ms", model.per_iteration_ms)
        .Number("per_factorization_ms", model.per_factorization_ms)
        .EndObject();
    j.Integer("latency_exceeded", static_cast<long long>(c.latency_exceeded));
    j.Integer("deferred", static_cast<long long>(c.deferred));
    j.Integer("superseded", static_cast<long long>(c.superseded));
  }
  j.EndObject();
}

/// "planner": solves, superseded requests, side switches (an obstacle passed on the other side than decided before)
/// and, lockstep only, its latency model and the solves that exceeded it.
inline void PlannerJson(JsonWriter& j, const locomotion::PlannerClient& planner,
                        const locomotion::PlannerLatencyModel& model, std::uint32_t side_switches) {
  const locomotion::PlannerCounts c = planner.counts();
  j.BeginObject("planner");
  j.String("runs_in", planner.solves_inline() ? "lockstep (modelled thread)" : "own thread");
  j.Integer("solves", static_cast<long long>(c.solves));
  j.Integer("superseded", static_cast<long long>(c.superseded));
  j.Integer("side_switches", static_cast<long long>(side_switches));
  if (planner.solves_inline()) {
    j.BeginObject("latency_model")
        .String("form", "fixed_us + per_iteration_us * iterations + per_inner_us * inner_iterations")
        .Number("fixed_us", model.fixed_us)
        .Number("per_iteration_us", model.per_iteration_us)
        .Number("per_inner_us", model.per_inner_us)
        .EndObject();
    j.Integer("latency_exceeded", static_cast<long long>(c.latency_exceeded));
  }
  j.EndObject();
}

/// "wbc": the whole-body QP's per-tick counters (deterministic: iteration counts, never times) and its cap.
inline void WbcJson(JsonWriter& j, const wbc::WbcStats& s, const wbc::WbcConfig& c) {
  j.BeginObject("wbc")
      .Integer("solves", static_cast<long long>(s.solves))
      .Integer("warm_started", static_cast<long long>(s.warm_started))
      .Integer("max_iterations_cap", c.qp.max_iterations)
      .Integer("capped", static_cast<long long>(s.capped))
      .Integer("capped_used", static_cast<long long>(s.capped_used))
      .Integer("capped_held", static_cast<long long>(s.capped_held))
      .Integer("failed", static_cast<long long>(s.failed))
      .Number("capped_accept_violation", c.capped_accept_violation)
      .Number("max_violation_used", s.max_violation_used)
      .Integer("iterations_p50", s.IterationsQuantile(0.5))
      .Integer("iterations_p99", s.IterationsQuantile(0.99))
      .Integer("iterations_max", s.max_iterations_seen)
      .EndObject();
}

/// "timing": the loop's statistics (wall clock) and the MPC's solve times.
inline void LoopTimingJson(JsonWriter& j, const LoopStats& st, const TimingStats* mpc_solve_ms) {
  j.BeginObject("timing");
  if (mpc_solve_ms != nullptr) StatsJson(j, "mpc_solve_ms", *mpc_solve_ms);
  StatsJson(j, "planner_solve_us", st.planner_us);
  StatsJson(j, "planner_tick_us", st.planner_tick_us);
  StatsJson(j, "wbc_tick_us", st.wbc_us);
  StatsJson(j, "tick_us", st.tick_us);
  StatsJson(j, "tick_compute_us", st.tick_compute_us);
  StatsJson(j, "tick_compute_cpu_us", st.tick_compute_cpu_us);
  j.EndObject();
}

/// The RT loop's operator-link counters and the controller's walk counters, inside summary.json's "operator"
/// object (strider-sim and strider-fw alike).
inline void OperatorCountersJson(JsonWriter& j, const OperatorStats& s, const locomotion::WalkStatus& w) {
  j.Integer("commands", static_cast<long long>(s.commands));
  j.Integer("applied", static_cast<long long>(s.applied));
  j.Integer("refused", static_cast<long long>(s.refused));
  j.Integer("estops", static_cast<long long>(s.estops));
  j.Integer("heartbeat_losses", static_cast<long long>(s.heartbeat_losses));
  j.Integer("goals_reached", static_cast<long long>(s.goals_reached));
  j.Integer("events", static_cast<long long>(s.events));
  j.Integer("walk_commands", static_cast<long long>(w.commands));
  j.Integer("steps_taken", w.steps_taken);
}

}  // namespace strider::firmware
