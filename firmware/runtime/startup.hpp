// SPDX-License-Identifier: MIT
// The one start-up sequence of every program and test that runs the controller: (model file, parameter file,
// scenario) -> the controller stack (MPC runtime, Controller, scheduled walk) and the RT loop's configuration.
#pragma once

#include <limits>
#include <optional>

#include "control/footstep/nominal_plan.hpp"
#include "control/locomotion/controller.hpp"
#include "control/locomotion/mpc_client.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/loaders/scenario.hpp"
#include "firmware/runtime/mpc_runtime.hpp"
#include "firmware/runtime/planner_runtime.hpp"
#include "firmware/runtime/rt_loop.hpp"

namespace strider::firmware {

/// How a program runs the stack.
struct StackOptions {
  /// Real time: the MPC in its worker thread (started later by mpc_runtime().worker().Start()) with wall-clock
  /// budgets, and the footstep planner in its own thread. Otherwise (lockstep sim, bus-paced firmware) both are
  /// solved in the loop's thread when their modelled thread is free, visible after a latency modelled from their
  /// work (MpcLatencyModel, PlannerLatencyModel).
  bool threaded_mpc = false;
  bool lockstep = true;  ///< the loop's clock is simulated or bus-paced (the log is drained synchronously)
  double duration_s = std::numeric_limits<double>::infinity();  ///< loop time after which RtLoop::Run returns [s]
  double initial_damping_s = LoopConfig{}.damping_s;            ///< damping before the stand ramp [s]
  bool walk_after_stand = false;  ///< enter WALK after the stand ramp
};

/// The controller and the MPC behind it, initialised, with the scenario's walk scheduled. Not copyable or movable
/// (the controller keeps a reference to the MPC client). @rt init-only
class ControllerStack {
 public:
  /// @param setup    robot description and controller parameters (LoadRobotSetup)
  /// @param scenario its walk is scheduled from the stance measured when the loop starts; nullptr: stand only
  /// @param mpc      nullptr: the MPC runtime per `options`; else this client (timing tool, tests)
  /// @throws core::ConfigError naming the parameter or scenario field
  ControllerStack(const RobotSetup& setup, const Scenario* scenario, const StackOptions& options,
                  locomotion::MpcClient* mpc = nullptr);
  ControllerStack(const ControllerStack&) = delete;
  ControllerStack& operator=(const ControllerStack&) = delete;

  locomotion::Controller& controller() noexcept { return controller_; }
  const locomotion::Controller& controller() const noexcept { return controller_; }
  locomotion::MpcClient& mpc_client() noexcept { return *client_; }
  /// The MPC runtime (its worker thread in real time). @pre built without a client override.
  MpcRuntime& mpc_runtime() noexcept { return *runtime_; }
  const MpcRuntime& mpc_runtime_const() const noexcept { return *runtime_; }
  bool has_mpc_runtime() const noexcept { return runtime_.has_value(); }
  /// Where the footstep planner runs (its thread in real time).
  locomotion::PlannerClient& planner_client() noexcept { return planner_runtime_.client(); }
  /// Stops the planner thread (real time; idempotent). @rt init-only
  void StopPlanner() { planner_runtime_.Stop(); }
  const PlannerRuntime& planner_runtime() const noexcept { return planner_runtime_; }
  /// The RT loop's configuration: rate, stand ramp, the options' timing and mode.
  const LoopConfig& loop_config() const noexcept { return loop_config_; }

 private:
  std::optional<MpcRuntime> runtime_;
  PlannerRuntime planner_runtime_;
  locomotion::MpcClient* client_ = nullptr;
  locomotion::Controller controller_;
  LoopConfig loop_config_;
};

/// The nominal walk of a scenario, with 2 MPC nodes of double stance (paper Fig. 4). @throws core::ConfigError
/// naming walk.step_time_s when a step leaves no single-stance node. @rt init-only
footstep::NominalParams NominalWalk(const Scenario& scenario, double mpc_dt);

}  // namespace strider::firmware
