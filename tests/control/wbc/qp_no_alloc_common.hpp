// SPDX-License-Identifier: MIT
// The allocation guard shared by the QP solver's no-alloc tests: a pool of problems (cold, warm, infeasible, invalid)
// solved many times under the allocation counter.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "control/wbc/qp_solver_impl.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc::test {

template <class Solver>
struct Pool {
  std::vector<std::unique_ptr<typename Solver::Problem>> problems;
  std::vector<Status> expected;
  void Add(const test::DenseQp& qp, Status st) {
    problems.push_back(std::make_unique<typename Solver::Problem>());
    ASSERT_TRUE(test::CopyTo(qp, problems.back().get()));
    expected.push_back(st);
  }
};

// Cold and warm solves of WBC-sized dense and structured problems, small ones, an infeasible one, a non-PD one.
template <class Solver>
Pool<Solver> MakePool(int n_max) {
  test::QpGenerator gen(123);
  Pool<Solver> pool;
  const int n = std::min(55, n_max);
  for (int k = 0; k < 4; ++k) {
    test::QpGenerator::DenseOptions o;
    o.bounds = k % 2 == 0;
    pool.Add(gen.Dense(n, 18, 100, o), Status::kOk);
  }
  if (n_max >= 55) {
    pool.Add(gen.WbcLike(4), Status::kOk);
    pool.Add(gen.WbcLike(8), Status::kOk);
  }
  pool.Add(gen.Dense(12, 3, 20, {}), Status::kOk);
  test::DenseQp infeasible = gen.Dense(n, 18, 100, {});
  infeasible.A_in.row(7) = -infeasible.A_in.row(3);
  infeasible.lower[3] = 1.0;
  infeasible.upper[3] = test::kInf;
  infeasible.lower[7] = -0.5;
  infeasible.upper[7] = test::kInf;
  pool.Add(infeasible, Status::kInfeasible);
  test::DenseQp not_pd = gen.Dense(n, 18, 100, {});
  not_pd.H(0, 0) = -1.0;
  pool.Add(not_pd, Status::kInvalidInput);
  return pool;
}

template <class Solver>
void ExpectNoAllocations(int rounds) {
  Pool<Solver> pool = MakePool<Solver>(Solver::Problem::HessianMatrix::MaxRowsAtCompileTime);
  for (bool warm : {false, true}) {
    QpSolverConfig cfg;
    cfg.warm_start = warm;
    auto solver = std::make_unique<Solver>(cfg);
    auto sol = std::make_unique<typename Solver::Solution>();
    std::size_t mismatches = 0;
    int solves = 0;
    firmware::ScopedAllocCount count;
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
    for (int r = 0; r < rounds; ++r) {
      for (std::size_t k = 0; k < pool.problems.size(); ++k) {
        mismatches += solver->Solve(*pool.problems[k], sol.get()) != pool.expected[k] ? 1u : 0u;
        ++solves;
      }
    }
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
    const std::uint64_t allocations = count.Stop();
    EXPECT_EQ(allocations, 0u) << (warm ? "warm" : "cold") << ", " << solves << " solves";
    EXPECT_EQ(mismatches, 0u);
  }
}

}  // namespace strider::wbc::test
