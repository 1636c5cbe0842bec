// SPDX-License-Identifier: MIT
// Behaviour of the contact-space local planner: nominal kept without obstacles, whole-body clearance around
// spheres, cylinders, boxes and several obstacles, predicted motion, side choice, warm start, freeze margin, time
// budget and bad input.
#include "control/footstep/footstep_optimiser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "tests/control/footstep/footstep_test_scenes.hpp"

namespace strider::footstep {
namespace {

using testing::Box;
using testing::Cylinder;
using testing::Obstacles;
using testing::PaperWalk;
using testing::PlanBoundViolation;
using testing::SampledPlanClearance;
using testing::Sphere;

using Optimiser = FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;
using SmallOptimiser = FootstepOptimiser<16, 8>;

constexpr double kSampleTol = 2e-3;  // the sampled oracle over-estimates the distance by at most ~1 mm

template <class Opt = Optimiser>
std::unique_ptr<Opt> Make(const FootstepConfig& cfg = FootstepConfig{}) {
  auto opt = std::make_unique<Opt>();
  EXPECT_EQ(opt->Init(cfg), core::Status::kOk);
  return opt;
}

// Everything the planner must not change: count, feet, yaw, timing, heights, and the fixed contacts.
void ExpectOnlyFreePositionsChanged(const core::ContactPlan& in, const core::ContactPlan& out, int first_free) {
  ASSERT_EQ(in.count, out.count);
  EXPECT_EQ(in.seq, out.seq);
  for (int j = 0; j < in.count; ++j) {
    const core::Contact &a = in.contact[static_cast<std::size_t>(j)], &b = out.contact[static_cast<std::size_t>(j)];
    EXPECT_EQ(a.foot, b.foot);
    EXPECT_EQ(a.yaw, b.yaw);
    EXPECT_EQ(a.t_touchdown, b.t_touchdown);
    EXPECT_EQ(a.t_liftoff, b.t_liftoff);
    EXPECT_EQ(a.p_WS.z(), b.p_WS.z()) << "contact " << j << " left its support plane (eq. 7)";
    if (j < first_free) {
      EXPECT_EQ(a.p_WS, b.p_WS) << "fixed contact " << j << " moved";
    }
  }
}

// The acceptance checks for a plan around obstacles: reported and independently sampled whole-body clearance
// >= d_th, hard relative-distance bounds, support plane.
void ExpectSafePlan(const FootstepResult& r, const core::ContactPlan& in, const core::ContactPlan& out,
                    const core::ObstacleSet& obs, double t_now, const FootstepConfig& cfg = FootstepConfig{}) {
  EXPECT_EQ(r.status, core::Status::kOk) << core::ToString(r.status);
  EXPECT_TRUE(r.safe);
  EXPECT_GE(r.min_clearance_m, cfg.d_th_m);
  EXPECT_GE(SampledPlanClearance(cfg, out, obs, t_now), cfg.d_th_m - kSampleTol);
  EXPECT_LE(r.max_bound_violation_m, 1e-9);
  EXPECT_LE(PlanBoundViolation(cfg, out, t_now), 1e-9);
  EXPECT_EQ(r.max_height_error_m, 0.0);
  EXPECT_EQ(r.cost.height, 0.0);
  ExpectOnlyFreePositionsChanged(in, out, 2);
}

TEST(FootstepOptimiserTest, WithoutObstaclesTheNominalPlanIsReturnedUnchanged) {
  for (int steps : {1, 8, 14}) {
    const core::ContactPlan nominal = PaperWalk(steps);
    auto opt = Make();
    core::ContactPlan out;
    const FootstepResult r = opt->Solve(nominal, 0.0, core::ObstacleSet{}, &out);
    EXPECT_EQ(r.status, core::Status::kOk);
    EXPECT_TRUE(r.safe);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.final_cost, 0.0);
    for (int j = 0; j < nominal.count; ++j)
      EXPECT_LE((out.contact[static_cast<std::size_t>(j)].p_WS - nominal.contact[static_cast<std::size_t>(j)].p_WS)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
    ExpectOnlyFreePositionsChanged(nominal, out, 2);
  }
}

TEST(FootstepOptimiserTest, ObstaclesAwayFromThePathLeaveTheNominalUnchanged) {
  const core::ContactPlan nominal = PaperWalk(12);
  auto opt = Make<SmallOptimiser>();
  core::ContactPlan out;
  const auto obs = Obstacles({Sphere(1, 1.3, 1.5, 0.3), Box(2, 0.5, -1.2, 0.2, 0.2, 0.5)});
  const FootstepResult r = opt->Solve(nominal, 0.0, obs, &out);
  EXPECT_EQ(r.status, core::Status::kOk);
  EXPECT_EQ(r.iterations, 0);
  for (int j = 0; j < nominal.count; ++j)
    EXPECT_EQ(out.contact[static_cast<std::size_t>(j)].p_WS, nominal.contact[static_cast<std::size_t>(j)].p_WS);
}

TEST(FootstepOptimiserTest, ClearsASphereRestingOnThePathWithTheWholeBody) {
  // The paper's scene: a 0.3 m sphere stopped in the middle of the nominal sequence.
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  for (int capacity : {16, 32}) {
    core::ContactPlan out;
    FootstepResult r;
    if (capacity == 16) {
      r = Make<SmallOptimiser>()->Solve(nominal, 0.0, obs, &out);
    } else {
      r = Make()->Solve(nominal, 0.0, obs, &out);
    }
    ExpectSafePlan(r, nominal, out, obs, 0.0);
    // It is a real detour: the feet beside the sphere are ~0.6 m off the path.
    double max_offset = 0.0;
    for (int j = 2; j < out.count; ++j) max_offset = std::max(max_offset, std::abs(out.contact[j].p_WS.y()));
    EXPECT_GT(max_offset, 0.5);
  }
}

TEST(FootstepOptimiserTest, ClearsAVerticalCylinderIncludingTheArms) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Cylinder(1, 1.3, 0.05, 0.25, 1.2)});  // taller than the arms
  auto opt = Make();
  core::ContactPlan out;
  ExpectSafePlan(opt->Solve(nominal, 0.0, obs, &out), nominal, out, obs, 0.0);
}

TEST(FootstepOptimiserTest, ClearsABox) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Box(1, 1.3, 0.0, 0.2, 0.25, 0.3)});
  auto opt = Make();
  core::ContactPlan out;
  ExpectSafePlan(opt->Solve(nominal, 0.0, obs, &out), nominal, out, obs, 0.0);
}

TEST(FootstepOptimiserTest, ClearsThreeObstaclesOfDifferentShapesAtOnce) {
  const core::ContactPlan nominal = PaperWalk(20);
  const auto obs = Obstacles(
      {Sphere(1, 1.0, 0.05, 0.25), Cylinder(2, 2.2, -0.1, 0.2, 1.0), Box(3, 3.2, 0.0, 0.2, 0.2, 0.25)});
  auto opt = Make();
  core::ContactPlan out;
  ExpectSafePlan(opt->Solve(nominal, 0.0, obs, &out), nominal, out, obs, 0.0);
}

TEST(FootstepOptimiserTest, HandlesEightObstacles) {
  const core::ContactPlan nominal = PaperWalk(26);
  core::ObstacleSet obs;
  for (int i = 0; i < 8; ++i) {
    const double x = 0.8 + 0.5 * i, y = (i % 2 ? 1.0 : -1.0) * 0.95;
    const auto id = static_cast<std::uint8_t>(i);
    obs.obstacle[static_cast<std::size_t>(i)] =
        i % 3 == 0 ? Sphere(id, x, y, 0.2) : (i % 3 == 1 ? Cylinder(id, x, y, 0.15, 1.0) : Box(id, x, y, 0.15, 0.15, 0.3));
  }
  obs.obstacle[3] = Sphere(3, 2.3, 0.0, 0.25);  // one of them on the path
  obs.count = 8;
  auto opt = Make();
  core::ContactPlan out;
  ExpectSafePlan(opt->Solve(nominal, 0.0, obs, &out), nominal, out, obs, 0.0);
}

TEST(FootstepOptimiserTest, WorksAtAnyHeading) {
  const double yaw = 2.0;
  const core::ContactPlan nominal = PaperWalk(12, yaw, 1.0, 1.0);
  const auto obs = Obstacles({Sphere(1, 1.0 + 1.3 * std::cos(yaw), 1.0 + 1.3 * std::sin(yaw), 0.3)});
  auto opt = Make();
  core::ContactPlan out;
  const FootstepResult r = opt->Solve(nominal, 0.0, obs, &out);
  ExpectSafePlan(r, nominal, out, obs, 0.0);
  // Same problem as heading 0 rotated: the same cost, to the stopping rule's relative accuracy.
  core::ContactPlan out0;
  const FootstepResult r0 = Make()->Solve(PaperWalk(12), 0.0, Obstacles({Sphere(1, 1.3, 0.0, 0.3)}), &out0);
  EXPECT_NEAR(r.final_cost, r0.final_cost, FootstepConfig{}.function_tolerance * r0.final_cost);
}

TEST(FootstepOptimiserTest, KeepsContactsOnARaisedSupportPlane) {
  NominalParams p;
  p.ground_z_m = 0.15;
  core::ContactPlan nominal;
  ASSERT_EQ(GenerateNominalPlan(p, &nominal), core::Status::kOk);
  auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  obs.obstacle[0].p_WO.z() = 0.45;  // resting on the same platform
  auto opt = Make();
  core::ContactPlan out;
  const FootstepResult r = opt->Solve(nominal, 0.0, obs, &out);
  ExpectSafePlan(r, nominal, out, obs, 0.0);
  for (int j = 0; j < out.count; ++j) EXPECT_EQ(out.contact[static_cast<std::size_t>(j)].p_WS.z(), 0.15);
}

TEST(FootstepOptimiserTest, PredictingTheObstacleMotionMatters) {
  // At t = 2 s a sphere 1 m to the left of the path moves toward it at 0.3 m/s (it is on the path when the robot
  // gets there). Frozen at its measured position it does not block anything.
  const core::ContactPlan nominal = PaperWalk(12);
  const double t_now = 2.0;
  const auto obs = Obstacles({Sphere(1, 1.3, 1.0, 0.3, 0.0, -0.3)}, t_now);
  const FootstepConfig with;  // predict_motion = true
  FootstepConfig without;
  without.predict_motion = false;

  core::ContactPlan out_with, out_without;
  const FootstepResult r_with = Make(with)->Solve(nominal, t_now, obs, &out_with);
  const FootstepResult r_without = Make(without)->Solve(nominal, t_now, obs, &out_without);
  // Judged against the predicted motion, only the predicting planner is safe.
  EXPECT_TRUE(r_with.safe);
  EXPECT_GE(SampledPlanClearance(with, out_with, obs, t_now), with.d_th_m - kSampleTol);
  EXPECT_TRUE(r_without.safe);  // by its own (frozen) account
  EXPECT_LT(SampledPlanClearance(with, out_without, obs, t_now), 0.0);  // it walks into the sphere
}

TEST(FootstepOptimiserTest, WholeBodyClearanceMatters) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  const FootstepConfig whole;  // whole_body = true
  FootstepConfig point;
  point.whole_body = false;
  core::ContactPlan out_whole, out_point;
  const FootstepResult r_whole = Make(whole)->Solve(nominal, 0.0, obs, &out_whole);
  const FootstepResult r_point = Make(point)->Solve(nominal, 0.0, obs, &out_point);
  EXPECT_TRUE(r_point.safe);  // the contact points clear by d_th ...
  EXPECT_GE(r_point.min_clearance_m, point.d_th_m);
  // ... but the feet, legs and body do not.
  EXPECT_LT(SampledPlanClearance(whole, out_point, obs, 0.0), 0.0);
  EXPECT_TRUE(r_whole.safe);
  EXPECT_GE(SampledPlanClearance(whole, out_whole, obs, 0.0), whole.d_th_m - kSampleTol);
}

// Lateral offsets of the free contacts near x = x0 relative to the obstacle's centre line y0.
int SideOfContactsNear(const core::ContactPlan& plan, double x0, double y0) {
  int left = 0, right = 0;
  for (int j = 2; j < plan.count; ++j) {
    const core::Vec3& p = plan.contact[static_cast<std::size_t>(j)].p_WS;
    if (std::abs(p.x() - x0) > 0.5) continue;
    (p.y() > y0 ? left : right)++;
  }
  return left > 0 && right == 0 ? 1 : (right > 0 && left == 0 ? -1 : 0);
}

TEST(FootstepOptimiserTest, SideChoiceKeepsBothFeetOnOneSideOfACentredObstacle) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  FootstepConfig local;
  local.side_choice = false;
  core::ContactPlan out_local, out;
  const FootstepResult r_local = Make(local)->Solve(nominal, 0.0, obs, &out_local);
  // A plain local solve from the nominal splits the feet around the sphere and cannot clear it.
  EXPECT_FALSE(r_local.safe);
  EXPECT_EQ(SideOfContactsNear(out_local, 1.3, 0.0), 0);
  auto opt = Make();
  const FootstepResult r = opt->Solve(nominal, 0.0, obs, &out);
  ExpectSafePlan(r, nominal, out, obs, 0.0);
  const int side = SideOfContactsNear(out, 1.3, 0.0);
  EXPECT_NE(side, 0);
  EXPECT_EQ(opt->remembered_side(1), side);
  // Deterministic: a fresh optimiser makes the same choice, bit for bit.
  core::ContactPlan again;
  (void)Make()->Solve(nominal, 0.0, obs, &again);
  for (int j = 0; j < out.count; ++j) EXPECT_EQ(again.contact[j].p_WS, out.contact[j].p_WS);
}

TEST(FootstepOptimiserTest, KeepsTheChosenSideWhileTheObstaclePersists) {
  const core::ContactPlan nominal = PaperWalk(12);
  auto opt = Make();
  core::ContactPlan out;
  (void)opt->Solve(nominal, 0.0, Obstacles({Sphere(1, 1.3, 0.0, 0.3)}), &out);
  const int side = opt->remembered_side(1);
  ASSERT_NE(side, 0);
  // The sphere drifts 10 cm toward the chosen side: from scratch the other side is now the better one ...
  const auto moved = Obstacles({Sphere(1, 1.3, 0.10 * side, 0.3)});
  core::ContactPlan fresh;
  (void)Make()->Solve(nominal, 0.0, moved, &fresh);
  EXPECT_EQ(SideOfContactsNear(fresh, 1.3, 0.10 * side), -side);
  // ... but the running planner does not flip while the obstacle persists.
  const FootstepResult r = opt->Solve(nominal, 0.0, moved, &out);
  EXPECT_TRUE(r.safe);
  EXPECT_EQ(SideOfContactsNear(out, 1.3, 0.10 * side), side);
  EXPECT_EQ(opt->remembered_side(1), side);
  // Once the obstacle is gone the side is forgotten; when it reappears it is chosen afresh.
  (void)opt->Solve(nominal, 0.0, core::ObstacleSet{}, &out);
  EXPECT_EQ(opt->remembered_side(1), 0);
  (void)opt->Solve(nominal, 0.0, moved, &out);
  EXPECT_EQ(SideOfContactsNear(out, 1.3, 0.10 * side), -side);
}

TEST(FootstepOptimiserTest, WarmStartReachesTheColdOptimumFaster) {
  const core::ContactPlan nominal = PaperWalk(8);
  auto opt = Make();
  core::ContactPlan out;
  const FootstepResult cold = opt->Solve(nominal, 0.0, Obstacles({Sphere(1, 1.0, 0.0, 0.3)}), &out);
  ASSERT_TRUE(cold.safe);
  const int side = opt->remembered_side(1);
  const auto moved = Obstacles({Sphere(1, 1.0, 0.02 * side, 0.3)});  // 2 cm toward the detour
  const FootstepResult warm = opt->Solve(nominal, 0.0, moved, &out);
  EXPECT_TRUE(warm.warm_started);
  EXPECT_TRUE(warm.safe);
  EXPECT_LT(warm.iterations, cold.iterations);
  // Same optimum as a cold solve of the moved problem.
  core::ContactPlan ref;
  FootstepConfig tight;
  tight.function_tolerance = 1e-10;
  const FootstepResult r_ref = Make(tight)->Solve(nominal, 0.0, moved, &ref);
  EXPECT_NEAR(warm.final_cost, r_ref.final_cost, 1e-4 * r_ref.final_cost);
  // The default stopping rule leaves the contacts within 5 mm of the tightly converged optimum.
  for (int j = 0; j < out.count; ++j) EXPECT_LE((out.contact[j].p_WS - ref.contact[j].p_WS).norm(), 5e-3) << j;
}

TEST(FootstepOptimiserTest, ContactsAboutToLandOrOnTheGroundAreNotMoved) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  auto opt = Make();
  core::ContactPlan first, second;
  ASSERT_TRUE(opt->Solve(nominal, 0.0, obs, &first).safe);
  // Footstep 5 (contact 6) lands at t = 4.75 s; at t = 4.7 s it is within the 0.1 s freeze margin.
  const double t_now = 4.7;
  const auto moved = Obstacles({Sphere(1, 1.3, -0.05, 0.3)});
  const FootstepResult r = opt->Solve(nominal, t_now, moved, &second);
  EXPECT_EQ(r.num_free, nominal.count - 7);
  for (int j = 0; j <= 6; ++j)
    EXPECT_EQ(second.contact[j].p_WS, first.contact[j].p_WS) << "contact " << j << " was moved";
  EXPECT_TRUE(r.safe);
}

double FakeClock(const void* ctx) {
  double* t = static_cast<double*>(const_cast<void*>(ctx));
  *t += 1e-5;  // every reading advances 10 us
  return *t;
}

TEST(FootstepOptimiserTest, StopsAtTheTimeBudgetWithAUsablePlan) {
  const core::ContactPlan nominal = PaperWalk(12);
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  double t = 0.0;
  TimeBudget budget;
  budget.now_s = &FakeClock;
  budget.context = &t;
  budget.deadline_s = 2.5e-5;  // two readings
  auto opt = Make();
  core::ContactPlan out;
  const FootstepResult r = opt->Solve(nominal, 0.0, obs, &out, &budget);
  EXPECT_EQ(r.status, core::Status::kTimeout);
  EXPECT_LE(r.iterations, 3);
  for (int j = 0; j < out.count; ++j) EXPECT_TRUE(out.contact[j].p_WS.allFinite());
  ExpectOnlyFreePositionsChanged(nominal, out, 2);
}

TEST(FootstepOptimiserTest, IterationLimitIsReported) {
  FootstepConfig cfg;
  cfg.max_iterations = 1;
  auto opt = Make(cfg);
  core::ContactPlan out;
  const FootstepResult r = opt->Solve(PaperWalk(12), 0.0, Obstacles({Sphere(1, 1.3, 0.0, 0.3)}), &out);
  EXPECT_EQ(r.status, core::Status::kIterationLimit);
  EXPECT_EQ(r.iterations, 1);
}

TEST(FootstepOptimiserTest, AnalyticGradientOfTheWholeCostMatchesFiniteDifferences) {
  const core::ContactPlan nominal = PaperWalk(10);
  const auto obs = Obstacles({Sphere(1, 1.0, 0.1, 0.3), Box(2, 1.6, 0.5, 0.2, 0.2, 0.4), Cylinder(3, 0.6, -0.3, 0.2, 1.5)});
  auto opt = Make();
  core::ContactPlan out;
  (void)opt->Solve(nominal, 0.0, obs, &out);
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 0.05);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::array<Vec2, core::kMaxContacts> p{}, grad{};
    for (int j = 0; j < out.count; ++j)
      p[static_cast<std::size_t>(j)] = out.contact[j].p_WS.head<2>() + (trial == 0 ? Vec2::Zero() : Vec2(n(rng), n(rng)));
    const double F = opt->CostAndGradientAt(p, &grad);
    EXPECT_NEAR(F, opt->CostAt(p), 1e-12 * (1.0 + F));
    for (int j = opt->first_free(); j < out.count; ++j) {
      for (int a = 0; a < 2; ++a) {
        const double h = 1e-7;
        auto pp = p, pm = p;
        pp[static_cast<std::size_t>(j)][a] += h;
        pm[static_cast<std::size_t>(j)][a] -= h;
        const double fd = (opt->CostAt(pp) - opt->CostAt(pm)) / (2.0 * h);
        EXPECT_NEAR(grad[static_cast<std::size_t>(j)][a], fd, 1e-4 * (1.0 + std::abs(fd))) << trial << " " << j;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(FootstepOptimiserTest, BadInputGivesAClearStatusAndLeavesTheOutputUntouched) {
  auto opt = Make<SmallOptimiser>();
  const core::ContactPlan good = PaperWalk(8);
  const auto obs = Obstacles({Sphere(1, 1.0, 0.0, 0.3)});
  core::ContactPlan out;
  out.count = 99;
  auto expect = [&](const core::ContactPlan& plan, const core::ObstacleSet& o, double t, core::Status st) {
    const FootstepResult r = opt->Solve(plan, t, o, &out);
    EXPECT_EQ(r.status, st) << core::ToString(r.status);
    EXPECT_FALSE(r.safe);
    EXPECT_EQ(out.count, 99);
  };
  core::ContactPlan nan_plan = good;
  nan_plan.contact[5].p_WS.y() = std::nan("");
  expect(nan_plan, obs, 0.0, core::Status::kInvalidInput);
  core::ContactPlan unsorted = good;
  std::swap(unsorted.contact[4].t_touchdown, unsorted.contact[6].t_touchdown);
  expect(unsorted, obs, 0.0, core::Status::kInvalidInput);
  core::ContactPlan same_foot = good;
  same_foot.contact[5].foot = same_foot.contact[4].foot;
  expect(same_foot, obs, 0.0, core::Status::kInvalidInput);
  core::ContactPlan bad_foot = good;
  bad_foot.contact[3].foot = 7;
  expect(bad_foot, obs, 0.0, core::Status::kInvalidInput);
  core::ContactPlan tiny = good;
  tiny.count = 1;
  expect(tiny, obs, 0.0, core::Status::kInvalidInput);
  expect(PaperWalk(20), obs, 0.0, core::Status::kCapacityExceeded);  // 22 contacts > 16
  expect(good, obs, std::nan(""), core::Status::kInvalidInput);
  for (double r : {0.0, -0.3, std::nan("")}) {
    auto o = obs;
    o.obstacle[0].size.x() = r;
    expect(good, o, 0.0, core::Status::kInvalidInput);
  }
  auto nan_obs = obs;
  nan_obs.obstacle[0].v_WO.x() = std::numeric_limits<double>::infinity();
  expect(good, nan_obs, 0.0, core::Status::kInvalidInput);
  auto flat_box = Obstacles({Box(1, 1.0, 0.0, 0.2, 0.0, 0.2)});
  expect(good, flat_box, 0.0, core::Status::kInvalidInput);
  auto bad_shape = obs;
  bad_shape.obstacle[0].shape = static_cast<core::ShapeType>(9);
  expect(good, bad_shape, 0.0, core::Status::kInvalidInput);
  auto too_many = obs;
  too_many.count = core::kMaxObstacles + 1;  // more than the capacity (the array is never read past it)
  expect(good, too_many, 0.0, core::Status::kCapacityExceeded);
  auto negative = obs;
  negative.count = -1;
  expect(good, negative, 0.0, core::Status::kInvalidInput);
  EXPECT_EQ(opt->Solve(good, 0.0, obs, nullptr).status, core::Status::kInvalidInput);
  // A good solve still works afterwards.
  EXPECT_TRUE(opt->Solve(good, 0.0, obs, &out).safe);
}

TEST(FootstepOptimiserTest, RejectsABadConfigAndRefusesToSolveUninitialised) {
  SmallOptimiser opt;
  core::ContactPlan out;
  EXPECT_EQ(opt.Solve(PaperWalk(4), 0.0, core::ObstacleSet{}, &out).status, core::Status::kNotInitialised);
  FootstepConfig bad;
  bad.rd_y_min_m = 0.5;  // above y_max
  EXPECT_EQ(opt.Init(bad), core::Status::kInvalidInput);
  bad = FootstepConfig{};
  bad.max_iterations = 0;
  EXPECT_EQ(opt.Init(bad), core::Status::kInvalidInput);
  bad = FootstepConfig{};
  bad.collision_sigma_m = std::nan("");
  EXPECT_EQ(opt.Init(bad), core::Status::kInvalidInput);
  EXPECT_EQ(opt.Solve(PaperWalk(4), 0.0, core::ObstacleSet{}, &out).status, core::Status::kNotInitialised);
  EXPECT_EQ(opt.Init(FootstepConfig{}), core::Status::kOk);
  EXPECT_EQ(opt.Solve(PaperWalk(4), 0.0, core::ObstacleSet{}, &out).status, core::Status::kOk);
}

TEST(FootstepOptimiserTest, OutputMayAliasTheInput) {
  core::ContactPlan plan = PaperWalk(12);
  const core::ContactPlan copy = plan;
  const auto obs = Obstacles({Sphere(1, 1.3, 0.0, 0.3)});
  core::ContactPlan ref;
  (void)Make()->Solve(copy, 0.0, obs, &ref);
  const FootstepResult r = Make()->Solve(plan, 0.0, obs, &plan);
  EXPECT_TRUE(r.safe);
  for (int j = 0; j < plan.count; ++j) EXPECT_EQ(plan.contact[j].p_WS, ref.contact[j].p_WS);
}

}  // namespace
}  // namespace strider::footstep
