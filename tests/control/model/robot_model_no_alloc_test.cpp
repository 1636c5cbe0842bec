// SPDX-License-Identifier: MIT
// Every per-tick model function, warmed up, makes zero heap allocations over 10k calls.
#include <gtest/gtest.h>

#include <vector>

#include "control/model/configuration.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "tests/control/model/model_test_util.hpp"

namespace strider::model::test {
namespace {

constexpr int kCalls = 10000;

// Outputs live here (outside the counted scope); the sum keeps the optimiser from dropping the calls.
struct Outputs {
  MatrixNv M;
  MatrixNr Mr;
  Matrix6xNv J;
  Matrix6xNr Jr;
  Matrix3xNv J_C;
  Matrix6xNv A_G;
  core::VelocityVector h;
  core::VelocityVector g;
  core::VelocityVector tau;
  double sum = 0.0;
};

void OneTick(RobotData* m, const std::vector<State>& states, int i, const std::array<int, 4>& frames, Outputs* o) {
  const State& s = states[static_cast<std::size_t>(i) % states.size()];
  if (m->Update(s.q, s.v) != core::Status::kOk) o->sum += 1e9;
  for (const int f : frames) {
    o->sum += m->FramePose(f).p.x();
    for (const Vec3& p : SoleCorners()) {
      m->ComputeFrameJacobian(f, p, &o->J);
      o->sum += o->J(0, 0) + m->FrameBias(f, p)(2) + m->FrameVelocity(f, p)(1);
    }
  }
  m->ComputeMassMatrix(&o->M);
  m->ComputeNonlinearEffects(&o->h);
  m->ComputeGravity(&o->g);
  m->ComputeInverseDynamics(s.a, &o->tau);
  m->ComputeComJacobian(&o->J_C);
  m->ComputeCentroidalMatrix(&o->A_G);
  o->sum += m->ComputeComBias().z() + m->ComputeCentroidalBias()(4) + m->ComputeLockedInertiaBase()(0, 0) +
            m->ComputeLockedInertiaWorld()(1, 1) + m->com_position().z() + m->com_velocity().x() +
            m->centroidal_momentum()(3);
  ReduceMassMatrix(o->M, &o->Mr);
  ReduceJacobian<6>(o->J, &o->Jr);
  o->sum += ReduceForce(o->h)(7) + ReduceVelocity(s.v)(8) + ExpandVelocity(ReduceVelocity(s.a))(9) +
            ExpandConfiguration(ReduceConfiguration(s.q))(10) + ExpandTorque(ReduceForce(o->tau))(11) +
            Integrate(s.q, 1e-3 * s.v)(2) + o->M(5, 7) + o->Mr(3, 3) + o->Jr(1, 2) + o->J_C(0, 1) + o->A_G(4, 4) +
            o->h(10) + o->g(12) + o->tau(13);
  // Position-only update too (the velocity pass is skipped).
  if (m->Update(s.q) != core::Status::kOk) o->sum += 1e9;
  m->ComputeMassMatrix(&o->M);
  o->sum += o->M(9, 9);
}

TEST(RobotModelNoAllocTest, PerTickFunctionsDoNotAllocate) {
  RobotModel model;
  ASSERT_EQ(model.Init(Draco3()), core::Status::kOk);
  RobotData m(model);
  std::mt19937 rng(71);
  std::vector<State> states;
  for (int i = 0; i < 64; ++i) states.push_back(RandomState(rng));
  const std::array<int, 4> frames = {model.FrameIndex("l_foot_contact"), model.FrameIndex("r_foot_contact"),
                                     model.FrameIndex("l_hand_contact"), model.FrameIndex("torso_imu")};
  Outputs out;
  for (int i = 0; i < 100; ++i) OneTick(&m, states, i, frames, &out);  // warm-up

  firmware::ScopedAllocCount count;
  for (int i = 0; i < kCalls; ++i) OneTick(&m, states, i, frames, &out);
  const auto allocations = count.Stop();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(out.sum));
}

// The guard itself must be able to see an allocation, or the test above proves nothing.
TEST(RobotModelNoAllocTest, CounterSeesAnAllocation) {
  firmware::ScopedAllocCount count;
  std::vector<State> v(3);
  const auto allocations = count.Stop();
  EXPECT_GE(allocations, 1u);
  EXPECT_EQ(v.size(), 3u);
}

}  // namespace
}  // namespace strider::model::test
