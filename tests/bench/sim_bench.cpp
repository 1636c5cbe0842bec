// SPDX-License-Identifier: MIT
// BM_SimStep: cost of one 1 ms control step of the ODE world with DRACO3 standing (DESIGN.md §8: 340-430 us with
// dWorldStep on this machine), plus the QuickStep and moving-obstacle variants for comparison.
#include <benchmark/benchmark.h>

#include "firmware/loaders/urdf_loader.hpp"
#include "sim_hal/world/kinematics.hpp"
#include "sim_hal/world/world.hpp"
#include "tests/sim_hal/stand_helper.hpp"
#include "tests/support/test_paths.hpp"

namespace {

using namespace strider;

void RunStanding(benchmark::State& state, const sim::WorldConfig& cfg,
                 const sim::standing::Gains& gains = sim::standing::StandGains()) {
  const core::RobotDescription desc = config::LoadUrdf(test::ModelPath());
  sim::World world(desc, cfg);
  const core::ConfigVector q = sim::PlaceOnGround(desc, sim::NominalStanceJoints());
  if (world.SetState(q, core::VelocityVector::Zero()) != core::Status::kOk ||
      world.SetCommand(sim::standing::StandCommand(desc, q, gains)) != core::Status::kOk) {
    state.SkipWithError("setup failed");
    return;
  }
  for (int i = 0; i < 200; ++i) (void)world.Step();  // settle on the ground
  for (auto _ : state) {
    if (world.Step() != core::Status::kOk) {
      state.SkipWithError("simulation diverged");
      break;
    }
  }
  // Simulated seconds per wall second (> 1: faster than real time).
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * cfg.step_s, benchmark::Counter::kIsRate);
  state.counters["base_height_m"] = world.ground_truth().base_height;
}

void BM_SimStep(benchmark::State& state) { RunStanding(state, sim::WorldConfig{}); }
BENCHMARK(BM_SimStep)->Unit(benchmark::kMicrosecond);

void BM_SimStepQuickStep(benchmark::State& state) {
  sim::WorldConfig cfg;
  cfg.stepper = sim::Stepper::kQuickStep;
  // QuickStep's projected Gauss-Seidel does not converge on the stiff implicit driver rows of the default leg
  // damping (kd up to 100, CFM = 1/kd): the robot falls. With leg kd <= 6 it stands (and creeps a few mm).
  sim::standing::Gains gains = sim::standing::StandGains();
  constexpr double kLegKd[6] = {3, 5, 5, 6, 4, 2};
  for (int i = 0; i < 12; ++i) gains.kd[static_cast<std::size_t>(i)] = kLegKd[i % 6];
  RunStanding(state, cfg, gains);
}
BENCHMARK(BM_SimStepQuickStep)->Unit(benchmark::kMicrosecond);

// The paper's obstacle (a 0.3 m sphere) resting 0.5 m in front of the robot: adds the clearance computation.
void BM_SimStepObstacle(benchmark::State& state) {
  sim::WorldConfig cfg;
  cfg.num_obstacles = 1;
  cfg.obstacles[0].size = core::Vec3(0.3, 0.0, 0.0);
  cfg.obstacles[0].start_W = core::Vec3(0.8, 0.0, 0.3);
  cfg.obstacles[0].stop_W = cfg.obstacles[0].start_W;
  RunStanding(state, cfg);
}
BENCHMARK(BM_SimStepObstacle)->Unit(benchmark::kMicrosecond);

}  // namespace
