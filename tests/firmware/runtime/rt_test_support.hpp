// SPDX-License-Identifier: MIT
// Fixtures of the RT-loop tests: the robot description and tuned parameters, an MPC client that publishes a
// synthetic standing plan (no Ipopt; can be frozen to make the plan go stale), and a scriptable tick observer.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "control/core/messages/mpc_plan.hpp"
#include "control/core/robot_description.hpp"
#include "control/locomotion/controller.hpp"
#include "control/locomotion/mpc_client.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "tests/support/draco3_model.hpp"

namespace strider::firmware::test {

using strider::test::Draco3;

/// Standing MPC without a solver: every Submit() turns the snapshot into a plan that holds it (CoM, orientation and
/// feet constant, both feet in stance, the weight shared by the 4 contact points), visible from the next Latest().
/// While frozen, nothing new is published (the plan ages until it is stale). @rt safe
class StandingPlanClient final : public locomotion::MpcClient {
 public:
  explicit StandingPlanClient(double mass_kg, double dt_s) : mass_(mass_kg), dt_(dt_s) {}
  void Submit(const mpc::MpcInput& in) noexcept override {
    ++submits_;
    if (in.open_floor) ++open_floor_submits_;
    if (frozen) return;
    core::MpcPlan& p = plan_;
    p.seq = ++seq_;
    p.t0 = in.state.t;
    p.t_solution = in.state.t;
    p.dt = dt_;
    p.status = core::Status::kOk;
    p.iterations = 1;
    p.contact_plan_seq = in.plan.seq;
    const double fz = mass_ * 9.81 / (core::kNumFeet * core::kMpcPointsPerFoot);
    for (core::MpcNode& n : p.node) {
      n.r = in.state.r;
      n.quat = in.state.quat_WB;
      n.rd.setZero();
      n.w.setZero();
      n.rdd.setZero();
      for (std::size_t f = 0; f < core::kNumFeet; ++f) {
        n.p_foot[f] = in.state.p_foot[f];
        n.pd_foot[f].setZero();
        n.pdd_foot[f].setZero();
        n.stance[f] = true;
        for (auto& force : n.force[f]) force = core::Vec3(0.0, 0.0, fz);
      }
    }
  }
  const core::MpcPlan& Latest(double) noexcept override { return plan_; }
  std::uint64_t solves() const noexcept override { return seq_; }
  std::uint64_t failures() const noexcept override { return 0; }
  std::uint64_t deadline_misses() const noexcept override { return 0; }
  double last_solve_ms() const noexcept override { return 0.0; }
  int last_iterations() const noexcept override { return 1; }
  std::uint64_t submits() const noexcept { return submits_; }
  std::uint64_t open_floor_submits() const noexcept { return open_floor_submits_; }  ///< MpcInput::open_floor set

  bool frozen = false;  ///< stop publishing (the plan goes stale)

 private:
  double mass_, dt_;
  core::MpcPlan plan_{};
  std::uint64_t seq_ = 0, submits_ = 0, open_floor_submits_ = 0;
};

/// One tick as the observer saw it (after the HAL write).
struct TickRecord {
  std::uint64_t cycle = 0;
  double t = 0.0;
  Mode mode = Mode::kInit;
  std::uint64_t faults = 0;
};

/// Records every tick and runs the test's hooks. Hooks run inside the loop (tests only: they may do anything).
class ScriptedObserver final : public TickObserver {
 public:
  explicit ScriptedObserver(std::size_t capacity = 20000) { ticks.reserve(capacity); }
  void OnTick(std::uint64_t cycle, double t, Mode mode, LogRecord* rec) noexcept override {
    if (ticks.size() < ticks.capacity()) ticks.push_back(TickRecord{cycle, t, mode, rec->state.faults});
    if (on_tick) on_tick(cycle, t, mode);
  }
  void OnHalRead(std::uint64_t cycle, core::FaultSet* faults) noexcept override {
    if (on_hal_read) on_hal_read(cycle, faults);
  }
  /// Index of the first recorded tick in `mode` (-1: none).
  long First(Mode mode) const {
    for (std::size_t i = 0; i < ticks.size(); ++i)
      if (ticks[i].mode == mode) return static_cast<long>(i);
    return -1;
  }

  std::vector<TickRecord> ticks;
  std::function<void(std::uint64_t, double, Mode)> on_tick;
  std::function<void(std::uint64_t, core::FaultSet*)> on_hal_read;
};

}  // namespace strider::firmware::test
