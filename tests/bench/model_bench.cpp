// SPDX-License-Identifier: MIT
// Benchmarks of the rigid-body model: mass matrix (ours vs DART 6.12 on the same URDF), RNEA, frame Jacobians.
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "control/model/robot_model.hpp"
#include "tests/control/model/model_test_util.hpp"
#if STRIDER_MODEL_BENCH_DART
#include "tests/control/model/dart_reference.hpp"
#endif

namespace strider::model::test {
namespace {

// Two random states (seeded). Each iteration alternates between them: DART skips its update when
// setPositions() receives the positions it already has, so a fixed configuration would time a cache hit.
const std::array<State, 2>& BenchStates() {
  static const std::array<State, 2> s = [] {
    std::mt19937 rng(2024);
    return std::array<State, 2>{RandomState(rng), RandomState(rng)};
  }();
  return s;
}

const RobotModel& BenchModel() {
  static const RobotModel m = [] {
    RobotModel model;
    if (model.Init(Draco3()) != core::Status::kOk) std::abort();
    return model;
  }();
  return m;
}

// Ours: forward kinematics at q, then CRBA (what DART does after setPositions()), alternating states.
void BM_MassMatrix(benchmark::State& state) {
  RobotData m(BenchModel());
  MatrixNv M;
  std::size_t i = 0;
  for (auto _ : state) {
    const State& s = BenchStates()[i++ & 1U];
    if (m.Update(s.q) != core::Status::kOk) state.SkipWithError("Update failed");
    m.ComputeMassMatrix(&M);
    benchmark::DoNotOptimize(M.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MassMatrix);

#if STRIDER_MODEL_BENCH_DART
// DART: setPositions() (invalidates its caches) then getMassMatrix(), same configuration.
void BM_MassMatrixDart(benchmark::State& state) {
  static DartReference dart(strider::test::ModelPath());
  const std::array<Eigen::VectorXd, 2> positions = {dart.DartPositions(BenchStates()[0].q),
                                                    dart.DartPositions(BenchStates()[1].q)};
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::MatrixXd& M = dart.SetPositionsAndGetMassMatrix(positions[i++ & 1U]);
    benchmark::DoNotOptimize(M.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MassMatrixDart);
#endif

// Inverse dynamics: kinematics with velocities, then RNEA with accelerations.
void BM_Rnea(benchmark::State& state) {
  RobotData m(BenchModel());
  core::VelocityVector tau;
  std::size_t i = 0;
  for (auto _ : state) {
    const State& s = BenchStates()[i++ & 1U];
    if (m.Update(s.q, s.v) != core::Status::kOk) state.SkipWithError("Update failed");
    m.ComputeInverseDynamics(s.a, &tau);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rnea);

// What the WBC needs for its contacts: kinematics with velocities, then Jacobian and Jdot v of the 4 sole
// corners of both feet (8 points).
void BM_FrameJacobians(benchmark::State& state) {
  RobotData m(BenchModel());
  const int feet[2] = {m.model().FrameIndex("l_foot_contact"), m.model().FrameIndex("r_foot_contact")};
  const auto corners = SoleCorners();
  Matrix6xNv J;
  std::size_t i = 0;
  for (auto _ : state) {
    const State& s = BenchStates()[i++ & 1U];
    if (m.Update(s.q, s.v) != core::Status::kOk) state.SkipWithError("Update failed");
    for (const int f : feet) {
      for (const Vec3& p : corners) {
        m.ComputeFrameJacobian(f, p, &J);
        Vec6 bias = m.FrameBias(f, p);
        benchmark::DoNotOptimize(J.data());
        benchmark::DoNotOptimize(bias.data());
      }
    }
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FrameJacobians);

}  // namespace
}  // namespace strider::model::test
