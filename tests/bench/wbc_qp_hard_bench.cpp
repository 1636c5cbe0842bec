// SPDX-License-Identifier: MIT
// BM_WbcQpHard: the whole-body controller's QP (its own size, QpSolver<55, 18, 65>, and settings) on the hardest
// ticks captured from the obstacles_short campaign (tests/control/wbc/fixtures/README.md). Arguments: the fixture
// (0 = falling_it109, 1 = walking_it047) and the mode:
//   0  cold, uncapped (what the controller did before the cap: 109 / 47 active-set changes),
//   1  cold, at the WBC's cap (DefaultWbcQpConfig: the deterministic worst case of one tick's QP under the cap),
//   2  warm from the previous tick (what the controller does now on those ticks).
// Counters: iterations, status (0 kOk), us_per_iteration = (time - time of a 0-change solve) / iterations for mode 0.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "control/wbc/whole_body_controller.hpp"
#include "tests/control/wbc/wbc_qp_fixture.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::wbc {
namespace {

using Qp = WholeBodyController::Qp;

void BM_WbcQpHard(benchmark::State& state) {
  static const char* kFiles[][2] = {{"falling_it109.txt", "falling_it109_prev.txt"},
                                    {"walking_it047.txt", "walking_it047_prev.txt"}};
  const auto* files = kFiles[state.range(0)];
  const int mode = static_cast<int>(state.range(1));
  test::DenseQp qp, prev;
  std::string error;
  const std::string dir = strider::test::SourcePath("tests/control/wbc/fixtures/");
  if (!test::LoadWbcQpFixture(dir + files[0], &qp, &error) || !test::LoadWbcQpFixture(dir + files[1], &prev, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  QpSolverConfig cfg = DefaultWbcQpConfig();
  if (mode == 0) cfg.max_iterations = 100000;
  cfg.warm_start = mode == 2;
  auto solver = std::make_unique<Qp>(cfg);
  auto p = std::make_unique<Qp::Problem>();
  auto p_prev = std::make_unique<Qp::Problem>();
  auto sol = std::make_unique<Qp::Solution>();
  test::CopyTo(qp, p.get());
  test::CopyTo(prev, p_prev.get());
  Status st = Status::kOk;
  for (auto _ : state) {
    if (mode == 2) {
      state.PauseTiming();
      solver->ResetWarmStart();
      for (int k = 0; k < 4 && solver->Solve(*p_prev, sol.get()) == Status::kIterationLimit; ++k) {
      }
      state.ResumeTiming();
    }
    st = solver->Solve(*p, sol.get());
    benchmark::DoNotOptimize(sol->x.data());
  }
  state.counters["iterations"] = sol->iterations;
  state.counters["status"] = static_cast<double>(static_cast<int>(st));
  state.counters["cap"] = cfg.max_iterations;
}
BENCHMARK(BM_WbcQpHard)
    ->ArgNames({"fixture", "mode"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace strider::wbc
