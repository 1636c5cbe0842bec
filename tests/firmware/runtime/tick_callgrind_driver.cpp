// SPDX-License-Identifier: MIT
// Callgrind driver for the compute budget of one control tick: warms the controller up on fixed standing
// measurements (null HAL values), then runs N STAND ticks and N WALK ticks (estimator + MPC plan interpolation +
// WBC, double stance, standing plan) each followed by the supervisor's Check + Sanitise, with callgrind collecting
// only those and dumping each group ("stand", "walk"). Natively (not under valgrind) it prints wall time per tick.
//   usage: tick_callgrind_driver [N]   (run under: valgrind --tool=callgrind --collect-atstart=no --instr-atstart=no)
#include <valgrind/callgrind.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "control/safety/safety_supervisor.hpp"
#include "hal/null/null_hal.hpp"
#include "tests/firmware/runtime/rt_test_support.hpp"

namespace strider::firmware {
namespace {

struct Rig {
  ControllerParams params = DefaultParams(test::Draco3());
  test::StandingPlanClient mpc{params.mpc.mass, params.mpc.dt};
  locomotion::Controller controller;
  hal::ManualClock clock;
  hal::NullHal hal{test::Draco3(), params.posture, clock};
  safety::SafetySupervisor supervisor;
  core::JointSample joints;
  core::ImuSample imu;
  core::ObstacleSet obstacles;
  core::JointCommandSet cmd;
  std::uint64_t cycle = 0;

  Rig() {
    controller.Init(test::Draco3(), params, &mpc);
    supervisor.Init(safety::SafetyConfig{}, test::Draco3());
    (void)hal.joints.Read(&joints);
    (void)hal.imu.Read(&imu);
    if (controller.Start(Input()) != core::Status::kOk) {
      std::fprintf(stderr, "tick_callgrind_driver: controller start failed\n");
      std::exit(1);
    }
  }
  locomotion::TickInput Input() const {
    return locomotion::TickInput{static_cast<double>(cycle) * 1e-3, &joints, &imu, &obstacles, nullptr};
  }
  // One RT-loop tick without the loop's bookkeeping: HAL read, estimator, mode work, supervisor.
  void Tick(bool walk) {
    (void)hal.joints.Read(&joints);
    (void)hal.imu.Read(&imu);
    const locomotion::TickInput in = Input();
    (void)controller.Estimate(in);
    if (walk) {
      (void)controller.Walk(in, &cmd);
    } else {
      (void)controller.Stand(1.0, params.posture, &cmd);
    }
    safety::SupervisorInput sin;
    sin.cycle = cycle;
    sin.joints = &joints;
    sin.plan_required = walk;
    sin.plan_age_s = controller.telemetry().mpc_age_s;
    sin.base_height_m = controller.telemetry().state.q(2);
    (void)supervisor.Check(sin, cmd);
    supervisor.Sanitise(joints, params.damping_kd, &cmd);
    (void)hal.joints.Write(cmd);
    ++cycle;
  }
};

double Run(Rig& rig, bool walk, int n) {
  const auto t0 = std::chrono::steady_clock::now();
  CALLGRIND_TOGGLE_COLLECT;
  for (int i = 0; i < n; ++i) rig.Tick(walk);
  CALLGRIND_TOGGLE_COLLECT;
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (walk) {
    CALLGRIND_DUMP_STATS_AT("walk");
  } else {
    CALLGRIND_DUMP_STATS_AT("stand");
  }
  return us / n;
}

int Main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 300;
  if (n < 1 || n > 1000000) {
    std::fprintf(stderr, "tick_callgrind_driver: N must be in [1, 1000000] (got '%s')\n", argv[1]);
    return 2;
  }
  Rig rig;
  // Warm-up (not collected): the WBC's warm start and active set settle on the fixed input.
  for (int i = 0; i < 300; ++i) rig.Tick(false);
  for (int i = 0; i < 300; ++i) rig.Tick(true);
  CALLGRIND_START_INSTRUMENTATION;
  const double stand_us = Run(rig, false, n);
  const double walk_us = Run(rig, true, n);
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("ticks per group: %d; wall time per tick%s: stand %.1f us, walk %.1f us; faults 0x%llx\n", n,
              RUNNING_ON_VALGRIND ? " (under valgrind)" : "", stand_us, walk_us,
              static_cast<unsigned long long>(rig.supervisor.faults().mask()));
  return 0;
}

}  // namespace
}  // namespace strider::firmware

int main(int argc, char** argv) { return strider::firmware::Main(argc, argv); }
