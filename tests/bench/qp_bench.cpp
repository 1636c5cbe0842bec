// SPDX-License-Identifier: MIT
// Benchmarks of the whole-body controller's QP solver (Goldfarb-Idnani, control/wbc/qp_solver.hpp) on seeded random
// problems: WBC-sized dense and structured ones, the peers' 30-variable anchor size, and warm vs cold sequences.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "control/wbc/qp_solver.hpp"
#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc {
namespace {

using Solver = WbcQpSolver;
constexpr int kPool = 16;

struct Pool {
  std::vector<std::unique_ptr<Solver::Problem>> problems;
};

Pool MakeDensePool(int n, int m_eq, int m_in) {
  test::QpGenerator gen(4242 + static_cast<std::uint64_t>(n * 10000 + m_eq * 100 + m_in));
  Pool pool;
  for (int k = 0; k < kPool; ++k) {
    test::QpGenerator::DenseOptions o;
    o.pull = 2.0;
    o.cond = 1e3;
    pool.problems.push_back(std::make_unique<Solver::Problem>());
    test::CopyTo(gen.Dense(n, m_eq, m_in, o), pool.problems.back().get());
  }
  return pool;
}

Pool MakeWbcPool() {
  test::QpGenerator gen(8080);
  Pool pool;
  for (int k = 0; k < kPool; ++k) {
    pool.problems.push_back(std::make_unique<Solver::Problem>());
    test::CopyTo(gen.WbcLike(k % 2 == 0 ? 4 : 8, 1e-4), pool.problems.back().get());
  }
  return pool;
}

// A sequence of consecutive "ticks": one WBC-like problem whose H, g and b drift slightly from tick to tick.
Pool MakeWbcSequence() {
  test::QpGenerator gen(9090);
  const test::DenseQp base = gen.WbcLike(4, 1e-4);
  const Eigen::MatrixXd dH = gen.RandomSpd(base.n(), 10.0) * (1e-3 * base.H.norm() / base.n());
  const Eigen::VectorXd dg = gen.RandomVector(base.n(), 1e-2 * base.g.lpNorm<Eigen::Infinity>());
  const Eigen::VectorXd db = gen.RandomVector(base.m_eq(), 1e-2 * (1.0 + base.b_eq.lpNorm<Eigen::Infinity>()));
  Pool pool;
  for (int k = 0; k < 64; ++k) {
    test::DenseQp qp = base;
    const double phase = 0.1 * k;
    qp.H += std::sin(phase) * dH + dH;
    qp.g += std::sin(1.3 * phase) * dg;
    qp.b_eq += std::sin(0.7 * phase) * db;
    pool.problems.push_back(std::make_unique<Solver::Problem>());
    test::CopyTo(qp, pool.problems.back().get());
  }
  return pool;
}

// Solves the pool round-robin; besides the mean time per solve, reports iterations and per-solve p50/p99/max
// from a steady clock (QP spikes matter for the RT loop).
void RunPool(benchmark::State& state, const Pool& pool, bool warm) {
  QpSolverConfig cfg;
  cfg.warm_start = warm;
  auto solver = std::make_unique<Solver>(cfg);
  auto sol = std::make_unique<Solver::Solution>();
  std::vector<double> times_us;
  times_us.reserve(1 << 16);
  std::size_t k = 0;
  double iterations = 0.0;
  std::int64_t failures = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = solver->Solve(*pool.problems[k], sol.get());
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(sol->x.data());
    if (st != Status::kOk) ++failures;
    iterations += sol->iterations;
    if (times_us.size() < times_us.capacity()) {
      times_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    k = (k + 1) % pool.problems.size();
  }
  std::sort(times_us.begin(), times_us.end());
  auto pct = [&times_us](double p) {
    return times_us.empty() ? 0.0 : times_us[static_cast<std::size_t>(p * static_cast<double>(times_us.size() - 1))];
  };
  state.counters["iters"] = iterations / static_cast<double>(state.iterations());
  state.counters["p50_us"] = pct(0.5);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = times_us.empty() ? 0.0 : times_us.back();
  state.counters["failures"] = static_cast<double>(failures);
}

// Random dense problem: args = n, m_eq, m_in. 55/18/100 is the WBC size; 30/0/24 the peers' eiquadprog anchor.
void BM_QpSolve(benchmark::State& state) {
  const Pool pool = MakeDensePool(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  RunPool(state, pool, false);
}
BENCHMARK(BM_QpSolve)->Args({55, 18, 100})->Args({30, 0, 24})->Unit(benchmark::kMicrosecond);

// WBC-structured problem (friction pyramids with swing points at the apex, torque limits), cold.
void BM_QpSolveWbcLike(benchmark::State& state) { RunPool(state, MakeWbcPool(), false); }
BENCHMARK(BM_QpSolveWbcLike)->Unit(benchmark::kMicrosecond);

// Consecutive ticks of a drifting WBC-like problem: arg 0 = cold, 1 = warm start from the previous working set.
void BM_QpSolveWarm(benchmark::State& state) { RunPool(state, MakeWbcSequence(), state.range(0) != 0); }
BENCHMARK(BM_QpSolveWarm)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace strider::wbc
