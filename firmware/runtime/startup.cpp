// SPDX-License-Identifier: MIT
#include "firmware/runtime/startup.hpp"

#include <string>

#include "control/core/status.hpp"

namespace strider::firmware {

ControllerStack::ControllerStack(const RobotSetup& setup, const Scenario* scenario, const StackOptions& options,
                                 locomotion::MpcClient* mpc) {
  const locomotion::ControllerParams& params = setup.params;
  if (mpc != nullptr) {
    client_ = mpc;
  } else {
    runtime_.emplace();
    runtime_->Init(params.mpc, params.mpc_latency, options.threaded_mpc);
    client_ = &runtime_->client();
  }
  planner_runtime_.Init(params.planner, params.planner_latency, options.threaded_mpc);
  controller_.Init(setup.desc, params, client_, &planner_runtime_.client());
  // The footsteps start from the stance measured when the loop starts (Controller::Start).
  if (scenario != nullptr && scenario->walk.enabled && scenario->walk.goal) {
    locomotion::WalkCommand goal;
    goal.kind = locomotion::WalkCommand::Kind::kGoal;
    goal.goal = *scenario->walk.goal;
    goal.step_time_s = scenario->walk.step_time_s;
    goal.max_step_length_m = scenario->walk.max_step_length_m;
    goal.max_steps = scenario->walk.max_steps;
    goal.timeout_s = scenario->walk.timeout_s;
    controller_.ScheduleGoal(goal, scenario->walk.start_s);
  } else if (scenario != nullptr && scenario->walk.enabled) {
    controller_.ScheduleWalk(NominalWalk(*scenario, params.mpc.dt));
  }
  loop_config_.rate_hz = params.rate_hz;
  loop_config_.duration_s = options.duration_s;
  loop_config_.stand_ramp_s = params.stand_ramp_s;
  loop_config_.damping_s = options.initial_damping_s;
  loop_config_.walk_after_stand = options.walk_after_stand;
  loop_config_.lockstep = options.lockstep;
}

footstep::NominalParams NominalWalk(const Scenario& scenario, double mpc_dt) {
  footstep::NominalParams w;
  w.steps = scenario.walk.steps;
  w.step_length_m = scenario.walk.step_length_m;
  w.step_width_m = scenario.walk.step_width_m;
  w.step_time_s = scenario.walk.step_time_s;
  w.double_stance_s = 2.0 * mpc_dt;  // paper Fig. 4: 2 nodes of double stance
  w.start_s = scenario.walk.start_s;
  w.start_yaw_rad = scenario.walk.heading_rad;
  if (w.step_time_s <= w.double_stance_s + mpc_dt)
    throw core::ConfigError(scenario.source + ": walk.step_time_s must exceed " +
                            std::to_string(w.double_stance_s + mpc_dt) + " s (double stance + one node)");
  return w;
}
}  // namespace strider::firmware
