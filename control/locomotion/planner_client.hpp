// SPDX-License-Identifier: MIT
// How the walking controller reaches the footstep planner (the contact-space NLLS of paper Sec. III): it submits
// a request (nominal plan, time, obstacles) every few ticks while obstacles are around, and reads the newest reply
// every tick. The solve never runs inside the RT tick of a real-time program: firmware/runtime/planner_runtime.hpp
// runs it in its own thread, or (lockstep simulation) in the loop's thread with a latency modelled from its work.
#pragma once

#include <cstdint>

#include "control/core/messages/contact_plan.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/footstep/footstep_optimiser.hpp"

namespace strider::locomotion {

/// What the planner is asked: the walk's nominal plan at time t around the obstacles.
struct PlannerRequest {
  std::uint64_t id = 0;        ///< request counter (1, 2, ...)
  std::uint32_t walk_seq = 0;  ///< the controller's walk (a new walk or a stop makes older replies void)
  double t = 0.0;              ///< request time [s]
  core::ContactPlan nominal;
  core::ObstacleSet obstacles;
};

/// What it answers (id 0: nothing yet).
struct PlannerReply {
  std::uint64_t id = 0;        ///< the request it answers
  std::uint32_t walk_seq = 0;  ///< copied from the request
  double t = 0.0;              ///< the request's time [s]
  footstep::FootstepResult result;
  core::ContactPlan plan;
  double solve_us = 0.0;       ///< wall-clock solve time (not deterministic)
};

/// Lockstep model of the planner thread's solve time from the solve's deterministic work (Levenberg-Marquardt and
/// semismooth Newton steps): a reply becomes visible L after its solve starts. Calibrated like MpcLatencyModel
/// (>= 99 % of the measured solves of the obstacle campaign below it; README, "Honest time").
struct PlannerLatencyModel {
  double fixed_us = 150.0;
  double per_iteration_us = 40.0;
  double per_inner_us = 10.0;
  double Us(const footstep::FootstepResult& r) const noexcept {
    return fixed_us + per_iteration_us * r.iterations + per_inner_us * r.inner_iterations;
  }
};

/// Counters of a planner client (summary.json "planner").
struct PlannerCounts {
  std::uint64_t solves = 0;            ///< solves run
  std::uint64_t superseded = 0;        ///< requests replaced by a newer one before their solve started
  std::uint64_t latency_exceeded = 0;  ///< lockstep: measured solve time > modelled latency
};

/// The planner as the controller sees it. Implementations: firmware/runtime/planner_runtime.hpp, InlinePlanner.
class PlannerClient {
 public:
  virtual ~PlannerClient() = default;
  /// Hands a request over (an unsolved older one is replaced). Never blocks. @rt safe
  virtual void Submit(const PlannerRequest& request) noexcept = 0;
  /// The newest reply usable at time t (id 0: none yet). @rt safe
  virtual const PlannerReply& Latest(double t) noexcept = 0;
  /// True when Submit() and Latest() run the solve in the caller's thread (that time is not the RT tick's own).
  virtual bool solves_inline() const noexcept = 0;
  /// Wall-clock time spent solving in the caller's thread since the last call [us] (0 unless solves_inline()).
  virtual double TakeInlineUs() noexcept { return 0.0; }
  /// The same as thread CPU time [us] (0 unless solves_inline()).
  virtual double TakeInlineCpuUs() noexcept { return 0.0; }
  virtual PlannerCounts counts() const noexcept = 0;
};

/// The planner solved at Submit() in the caller's thread and visible at once: unit tests of the controller and
/// callers without a runtime. Not used by the programs (their lockstep is no kinder than the planner thread).
class InlinePlanner final : public PlannerClient {
 public:
  using Planner = footstep::FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;
  /// @throws core::ConfigError on an invalid planner configuration. @rt init-only
  void Init(const footstep::FootstepConfig& config);
  void Submit(const PlannerRequest& request) noexcept override;
  const PlannerReply& Latest(double) noexcept override { return reply_; }
  bool solves_inline() const noexcept override { return true; }
  double TakeInlineUs() noexcept override {
    const double us = inline_us_;
    inline_us_ = 0.0;
    return us;
  }
  PlannerCounts counts() const noexcept override { return counts_; }

 private:
  Planner planner_;
  double inline_us_ = 0.0;
  PlannerReply reply_{};
  PlannerCounts counts_{};
};

}  // namespace strider::locomotion
