// SPDX-License-Identifier: MIT
// summary.json's fields of the LCM operator link (strider-fw, strider-sim --realtime): the comms thread's counters
// (commands and obstacle messages accepted and rejected per reason, heartbeats, telemetry) and the obstacle source's
// state at the end of the run. Header-only: included by the programs that link strider::hal_lcm.
#pragma once

#include <cstddef>

#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "hal/lcm/lcm_comms.hpp"
#include "hal/lcm/lcm_obstacle_source.hpp"
#include "hal/lcm/protocol.hpp"

namespace strider::firmware {

/// Writes into the open "operator" object. `obstacles` may be nullptr (no LCM obstacle source). @rt init-only
inline void LinkJson(JsonWriter& j, const hal::lcm::LcmComms& comms, const hal::lcm::LcmObstacleSource* obstacles,
                     const OperatorStats& op) {
  const hal::lcm::LinkStats ls = comms.stats();
  const auto reasons = [&j](const char* key, const auto& counts) {
    j.BeginObject(key);
    for (std::size_t i = 1; i < counts.size(); ++i)
      j.Integer(hal::lcm::ToString(static_cast<core::RejectReason>(i)), static_cast<long long>(counts[i]));
    j.EndObject();
  };
  j.Bool("key_loaded", comms.has_key());
  j.Integer("commands_accepted", static_cast<long long>(ls.commands_accepted));
  reasons("commands_rejected", ls.commands_rejected);
  j.Integer("heartbeats", static_cast<long long>(ls.heartbeats));
  j.Integer("telemetry_published", static_cast<long long>(ls.telemetry_published));
  j.Integer("events_published", static_cast<long long>(ls.events_published));
  j.Integer("telemetry_drops", static_cast<long long>(ls.telemetry_drops));
  j.Integer("event_drops", static_cast<long long>(ls.event_drops));
  j.BeginObject("obstacles");
  j.String("source", obstacles != nullptr ? "lcm" : "none");
  j.Integer("accepted", static_cast<long long>(ls.obstacles_accepted));
  reasons("rejected", ls.obstacles_rejected);
  if (obstacles != nullptr) {
    j.Integer("delivered_fresh", static_cast<long long>(obstacles->delivered()));
    j.String("freshness_final", obstacles->freshness() == core::ObstacleFreshness::kStale   ? "stale"
                                : obstacles->freshness() == core::ObstacleFreshness::kFresh ? "fresh"
                                                                                            : "never");
    j.Number("age_final_s", obstacles->age_s());
  }
  j.Integer("went_stale", static_cast<long long>(op.obstacles_stale));
  j.Integer("walks_stopped_stale", static_cast<long long>(op.obstacle_stops));
  j.EndObject();
}

}  // namespace strider::firmware
