// SPDX-License-Identifier: MIT
#include "control/locomotion/planner_client.hpp"

#include <chrono>

#include "control/core/status.hpp"

namespace strider::locomotion {

void InlinePlanner::Init(const footstep::FootstepConfig& config) {
  if (planner_.Init(config) != core::Status::kOk) throw core::ConfigError("planner: invalid configuration");
}

void InlinePlanner::Submit(const PlannerRequest& request) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  core::ContactPlan out = request.nominal;
  reply_.result = planner_.Solve(request.nominal, request.t, request.obstacles, &out);
  reply_.solve_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  reply_.plan = out;
  reply_.id = request.id;
  reply_.walk_seq = request.walk_seq;
  reply_.t = request.t;
  inline_us_ += reply_.solve_us;
  ++counts_.solves;
}

}  // namespace strider::locomotion
