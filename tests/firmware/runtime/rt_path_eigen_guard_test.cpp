// SPDX-License-Identifier: MIT
// The RT path under Eigen's runtime malloc guard with asserts live. This executable compiles every Eigen-using
// source of the path itself with -UNDEBUG -DEIGEN_RUNTIME_NO_MALLOC (no unguarded copy of an inline Eigen function
// can be linked in from a library), then forbids Eigen heap allocation around: model update + CRBA, the supervisor,
// and whole RtLoop ticks (estimator, footstep planner with an obstacle, MPC plan interpolation, swing references,
// WBC, supervisor) in STAND and WALK. An allocation aborts the process, so the test fails. Single-threaded: Debian's
// Eigen 3.4 keeps the guard in one process-wide static (hardware.md §4).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "compile with -DEIGEN_RUNTIME_NO_MALLOC"
#endif
#ifdef NDEBUG
#error "compile with -UNDEBUG: the guard is an eigen_assert"
#endif

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "control/safety/safety_supervisor.hpp"
#include "hal/null/null_hal.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "tests/firmware/runtime/rt_test_support.hpp"

namespace strider::firmware {
namespace {

/// RAII: Eigen heap allocation forbidden in this scope.
class ForbidEigenMalloc {
 public:
  ForbidEigenMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
  ~ForbidEigenMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
  ForbidEigenMalloc(const ForbidEigenMalloc&) = delete;
  ForbidEigenMalloc& operator=(const ForbidEigenMalloc&) = delete;
};

TEST(RtPathEigenGuardTest, GuardIsLiveInThisBuild) {
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(4, 4);  // a heap allocation while forbidden
        m.setZero();
      },
      "heap allocation is forbidden");
}

TEST(RtPathEigenGuardTest, ModelUpdateAndMassMatrixDoNotAllocate) {
  model::RobotModel model;
  ASSERT_EQ(model.Init(test::Draco3()), core::Status::kOk);
  model::RobotData m(model);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  auto M = std::make_unique<model::MatrixNv>();
  double trace = 0.0;
  for (int i = 0; i < 50; ++i) {
    model::ReducedConfigVector qr = model::ReducedConfigVector::Zero();
    for (int k = 0; k < qr.size(); ++k) qr(k) = u(rng);
    qr.segment<4>(3) = Eigen::Vector4d(u(rng), u(rng), u(rng), 1.0).normalized();
    const core::ConfigVector q = model::ExpandConfiguration(qr);
    core::ReducedVector vr;
    for (int k = 0; k < vr.size(); ++k) vr(k) = u(rng);
    const core::VelocityVector v = model::ExpandVelocity(vr);
    const ForbidEigenMalloc guard;
    ASSERT_EQ(m.Update(q, v), core::Status::kOk);
    m.ComputeMassMatrix(M.get());
    trace += M->trace() + m.com_position().norm();
  }
  EXPECT_TRUE(std::isfinite(trace));
  EXPECT_GT(trace, 0.0);
}

TEST(RtPathEigenGuardTest, SupervisorCheckAndSanitiseDoNotAllocate) {
  safety::SafetySupervisor sup;
  sup.Init(safety::SafetyConfig{}, test::Draco3());
  core::JointSample joints;
  core::JointCommandSet cmd;
  cmd.joint[3].tau_ff = std::numeric_limits<double>::quiet_NaN();
  cmd.joint[4].tau_ff = 1e6;
  safety::SupervisorInput in;
  in.joints = &joints;
  in.plan_required = true;
  in.plan_age_s = 1.0;
  const core::ActuatedVector kd = core::ActuatedVector::Constant(2.0);
  const ForbidEigenMalloc guard;
  for (std::uint64_t c = 0; c < 100; ++c) {
    in.cycle = c;
    (void)sup.Check(in, cmd);
    core::JointCommandSet out = cmd;
    sup.Sanitise(joints, kd, &out);
    ASSERT_TRUE(std::isfinite(out.joint[3].tau_ff));
  }
  EXPECT_TRUE(sup.faults().has(core::FaultId::kNonFiniteCommand));
}

/// One sphere ahead of the robot, beside the path: the footstep planner runs every planner_period_ticks in WALK.
class OneObstacle final : public hal::ObstacleSource {
 public:
  core::Status Read(core::ObstacleSet* out) noexcept override {
    out->count = 1;
    out->obstacle[0].shape = core::ShapeType::kSphere;
    out->obstacle[0].size = core::Vec3(0.2, 0.0, 0.0);
    out->obstacle[0].p_WO = core::Vec3(0.8, 0.45, 0.3);
    out->obstacle[0].v_WO = core::Vec3(0.0, -0.1, 0.0);
    return core::Status::kOk;
  }
};

/// Forbids Eigen allocation from the first loop tick's HAL read (start-up is over) and wiggles the measured joints
/// so that no tick sees exactly the same input.
class GuardObserver final : public TickObserver {
 public:
  GuardObserver(hal::NullHal& hal, const locomotion::Controller& ctl) : hal_(hal), ctl_(ctl) {}
  void OnHalRead(std::uint64_t, core::FaultSet*) noexcept override {
    if (++reads_ == 2) Eigen::internal::set_is_malloc_allowed(false);  // read 1 is INIT's
  }
  void OnTick(std::uint64_t cycle, double, Mode mode, LogRecord*) noexcept override {
    if (mode == Mode::kWalk) ++walk_ticks;
    if (mode == Mode::kStand) ++stand_ticks;
    if (ctl_.telemetry().planner_ran) ++planner_runs;
    if (allocate_in_walk && walk_ticks == 100) {
      Eigen::VectorXd v(16);
      v.setOnes();
      sink_ = v.sum();
    }
    const double s = 0.002 * std::sin(0.01 * static_cast<double>(cycle));
    for (int a = 0; a < core::kNumActuated; ++a) {
      auto& j = hal_.joints.sample.joint[static_cast<std::size_t>(a)];
      j.q = q0_(a) + s;
      j.qd = 0.2 * std::cos(0.01 * static_cast<double>(cycle)) * 0.01;
    }
  }
  void SetRest(const core::ActuatedVector& q0) { q0_ = q0; }
  int walk_ticks = 0, stand_ticks = 0, planner_runs = 0;
  bool allocate_in_walk = false;  ///< the guard's own proof: one dynamic Eigen vector in a WALK tick

 private:
  hal::NullHal& hal_;
  const locomotion::Controller& ctl_;
  core::ActuatedVector q0_ = core::ActuatedVector::Zero();
  int reads_ = 0;
  double sink_ = 0.0;
};

struct GuardedRun {
  int stand_ticks = 0, walk_ticks = 0, planner_runs = 0;
  std::uint64_t faults = 0;
};

// Two seconds of RtLoop (STAND ramp, then WALK on a 6-step plan with an obstacle) under the guard.
GuardedRun RunGuardedLoop(bool allocate_in_walk) {
  ControllerParams params = DefaultParams(test::Draco3());
  test::StandingPlanClient mpc(params.mpc.mass, params.mpc.dt);
  locomotion::Controller controller;
  controller.Init(test::Draco3(), params, &mpc);
  footstep::NominalParams w;
  w.steps = 6;
  w.step_length_m = 0.2;
  w.step_width_m = 0.2;
  w.step_time_s = 0.75;
  w.double_stance_s = 2.0 * params.mpc.dt;
  w.start_s = 0.3;
  controller.ScheduleWalk(w);
  hal::ManualClock clock;
  hal::NullHal null_hal(test::Draco3(), params.posture, clock);
  OneObstacle obstacle;
  const hal::Hal hal{null_hal.joints, null_hal.imu, obstacle, clock};
  LoopConfig lc;
  lc.damping_s = 0.01;
  lc.stand_ramp_s = 0.2;
  lc.duration_s = 2.0;
  lc.walk_after_stand = true;
  GuardObserver obs(null_hal, controller);
  obs.SetRest(params.posture);
  obs.allocate_in_walk = allocate_in_walk;
  RtLoop loop(hal, controller, test::Draco3(), lc, nullptr, &obs);
  (void)loop.Run();  // aborts on an Eigen heap allocation
  Eigen::internal::set_is_malloc_allowed(true);
  return GuardedRun{obs.stand_ticks, obs.walk_ticks, obs.planner_runs, loop.faults().mask()};
}

TEST(RtPathEigenGuardTest, RtLoopTicksInStandAndWalkDoNotAllocate) {
  const GuardedRun r = RunGuardedLoop(false);
  std::printf("under the guard: %d STAND ticks, %d WALK ticks, %d planner solves; faults 0x%llx\n", r.stand_ticks,
              r.walk_ticks, r.planner_runs, static_cast<unsigned long long>(r.faults));
  EXPECT_GT(r.stand_ticks, 150);
  EXPECT_GT(r.walk_ticks, 1000);
  EXPECT_GT(r.planner_runs, 100);
}

TEST(RtPathEigenGuardTest, GuardCatchesAnEigenAllocationInsideALoopTick) {
  EXPECT_DEATH((void)RunGuardedLoop(true), "heap allocation is forbidden");
}

}  // namespace
}  // namespace strider::firmware
