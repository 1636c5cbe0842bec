// SPDX-License-Identifier: MIT
// A scenario's pushes and obstacles as the ODE world plays them (strider-sim and strider-busim).
#pragma once

#include <cstddef>
#include <string>

#include "control/core/status.hpp"
#include "firmware/loaders/scenario.hpp"
#include "sim_hal/world/world.hpp"

namespace strider::firmware {

/// Adds the scenario's pushes and obstacles to `wc`. @throws core::ConfigError naming the scenario when it has more
/// than the world holds. @rt init-only
inline void AddScenarioEvents(const Scenario& scenario, sim::WorldConfig* wc) {
  for (const auto& p : scenario.pushes) {
    if (wc->num_pushes >= sim::kMaxPushes)
      throw core::ConfigError(scenario.source + ": at most " + std::to_string(sim::kMaxPushes) + " pushes");
    wc->pushes[static_cast<std::size_t>(wc->num_pushes++)] = sim::PushSpec{p.at_s, p.duration_s, p.force_n};
  }
  for (const auto& o : scenario.obstacles) {
    if (wc->num_obstacles >= core::kMaxObstacles)
      throw core::ConfigError(scenario.source + ": at most " + std::to_string(core::kMaxObstacles) + " obstacles");
    sim::ObstacleSpec s;
    s.shape = o.shape;
    s.size = o.size;
    s.start_W = o.start_xyz;
    s.stop_W = o.stop_xyz;
    s.move_start_s = o.move_start_s;
    s.move_duration_s = o.move_duration_s;
    wc->obstacles[static_cast<std::size_t>(wc->num_obstacles++)] = s;
  }
}

}  // namespace strider::firmware
