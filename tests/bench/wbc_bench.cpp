// SPDX-License-Identifier: MIT
// BM_WbcTick: one whole-body control tick as the RT loop runs it in WALK (model update, dynamics, Jacobians, QP),
// single stance with a swing reference and double stance, at the nominal configuration with random joint rates.
#include <benchmark/benchmark.h>

#include <random>

#include "control/model/knee_coupling.hpp"
#include "control/wbc/whole_body_controller.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "firmware/loaders/params.hpp"
#include "tests/support/test_paths.hpp"

namespace {

using namespace strider;

void RunWbcTick(benchmark::State& state, bool single_stance) {
  const auto desc = config::LoadUrdf(test::ModelPath());
  const auto params = firmware::DefaultParams(desc);
  model::RobotModel model;
  (void)model.Init(desc);
  model::RobotData m(model);
  wbc::WbcConfig cfg = params.wbc;
  cfg.left_sole_frame = model.FrameIndex("l_foot_contact");
  cfg.right_sole_frame = model.FrameIndex("r_foot_contact");
  cfg.torso_frame = model.FrameIndex("torso_link");
  wbc::WholeBodyController wbc;
  (void)wbc.Init(cfg);
  model::ReducedConfigVector qr = model::ReducedConfigVector::Zero();
  qr(6) = 1.0;
  qr.tail<core::kNumActuated>() = params.posture;
  core::ConfigVector q = model::ExpandConfiguration(qr);
  (void)m.Update(q);
  q.head<3>() = -0.5 * (m.FramePose(cfg.left_sole_frame).p + m.FramePose(cfg.right_sole_frame).p);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  core::ReducedVector vr = core::ReducedVector::Zero();
  for (int k = 6; k < core::kNvReduced; ++k) vr(k) = u(rng);
  const core::VelocityVector v = model::ExpandVelocity(vr);
  (void)m.Update(q, v);
  wbc::WbcReference ref;
  ref.com_pos = m.com_position() + core::Vec3(0.01, single_stance ? 0.05 : 0.0, 0.0);
  ref.base_ori = core::Quat::Identity();
  ref.posture = params.posture;
  ref.stance = {true, !single_stance};
  for (int f = 0; f < 2; ++f) {
    const auto i = static_cast<std::size_t>(f);
    ref.foot_pos[i] = m.FramePose(f == 0 ? cfg.left_sole_frame : cfg.right_sole_frame).p + core::Vec3(0, 0, 0.03);
    ref.force[i] = core::Vec3(0, 0, (single_stance && f == 1 ? 0.0 : 1.0) * model.total_mass() * 9.81 /
                                        (single_stance ? 1.0 : 2.0));
  }
  const core::ActuatedVector qa = qr.tail<core::kNumActuated>(), qd = vr.tail<core::kNumActuated>();
  wbc::WbcOutput out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.Update(q, v));
    benchmark::DoNotOptimize(wbc.Step(m, ref, qa, qd, &out));
  }
  state.counters["qp_iterations"] = out.qp_iterations;
}

void BM_WbcTick(benchmark::State& state) { RunWbcTick(state, state.range(0) == 1); }
BENCHMARK(BM_WbcTick)->Arg(0)->Arg(1)->ArgName("single_stance")->Unit(benchmark::kMicrosecond);

}  // namespace
