// SPDX-License-Identifier: MIT
// The footstep planner allocates nothing per solve after Init: cold, warm, moving obstacles, many obstacles,
// time budget and bad input, over 10k solves.
#include "control/footstep/footstep_optimiser.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "firmware/alloc_counter/alloc_counter.hpp"
#include "tests/control/footstep/footstep_test_scenes.hpp"

namespace strider::footstep {
namespace {

using testing::Box;
using testing::Cylinder;
using testing::Obstacles;
using testing::PaperWalk;
using testing::Sphere;

double Clock(const void* ctx) {
  double* t = static_cast<double*>(const_cast<void*>(ctx));
  *t += 1e-6;
  return *t;
}

template <class Opt>
void RunManySolves(Opt* opt) {
  const core::ContactPlan walk = PaperWalk(12);
  const core::ContactPlan big = PaperWalk(opt->kMaxContacts - 2);
  core::ContactPlan bad = walk;
  bad.contact[4].p_WS.x() = std::nan("");
  core::ObstacleSet eight;
  for (int i = 0; i < 8; ++i)
    eight.obstacle[static_cast<std::size_t>(i)] = Sphere(static_cast<std::uint8_t>(i), 0.6 + 0.3 * i, i == 3 ? 0.0 : 1.0, 0.2);
  eight.count = 8;
  core::ContactPlan out;
  double t = 0.0;
  TimeBudget budget;
  budget.now_s = &Clock;
  budget.context = &t;

  firmware::ScopedAllocCount count;
  int safe = 0;
  for (int i = 0; i < 10000; ++i) {
    const double dy = 0.02 * static_cast<double>(i % 5);
    FootstepResult r;
    switch (i % 8) {
      case 0:
        opt->Reset();
        r = opt->Solve(walk, 0.0, Obstacles({Sphere(1, 1.3, dy, 0.3)}), &out);
        break;
      case 1:
        r = opt->Solve(walk, 0.0, Obstacles({Sphere(1, 1.3, dy, 0.3)}), &out);  // warm
        break;
      case 2:
        r = opt->Solve(walk, 2.0, Obstacles({Sphere(1, 1.3, 1.0, 0.3, 0.0, -0.3)}, 2.0), &out);
        break;
      case 3:
        r = opt->Solve(walk, 0.0, Obstacles({Cylinder(2, 1.3, dy, 0.25, 1.2), Box(3, 2.0, -0.6, 0.2, 0.2, 0.3)}), &out);
        break;
      case 4:
        r = opt->Solve(big, 0.0, eight, &out);
        break;
      case 5:
        budget.deadline_s = t + 3e-6;
        r = opt->Solve(walk, 0.0, Obstacles({Sphere(1, 1.3, dy, 0.3)}), &out, &budget);
        break;
      case 6:
        r = opt->Solve(bad, 0.0, Obstacles({Sphere(1, 1.3, 0.0, 0.3)}), &out);
        break;
      default:
        r = opt->Solve(walk, 3.0, core::ObstacleSet{}, &out);
        break;
    }
    safe += r.safe ? 1 : 0;
  }
  EXPECT_EQ(count.Stop(), 0u);
  EXPECT_GT(safe, 5000);
}

TEST(FootstepOptimiserNoAllocTest, TenThousandSolvesAllocateNothing) {
  auto small = std::make_unique<FootstepOptimiser<16, 8>>();
  ASSERT_EQ(small->Init(FootstepConfig{}), core::Status::kOk);
  RunManySolves(small.get());
  auto large = std::make_unique<FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>>();
  ASSERT_EQ(large->Init(FootstepConfig{}), core::Status::kOk);
  RunManySolves(large.get());
}

}  // namespace
}  // namespace strider::footstep
