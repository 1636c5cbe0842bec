// SPDX-License-Identifier: MIT
// The planner-request fixtures of BM_FootstepPlanHard: the reader round-trips the writer strider-sim uses, rejects
// malformed documents with a message naming the line, and every stored fixture loads and our planner, cold, returns
// a safe plan on it.
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <string>

#include "control/footstep/footstep_optimiser.hpp"
#include "firmware/runtime/planner_request_text.hpp"
#include "tests/bench/planner_fixture.hpp"
#include "tests/control/footstep/footstep_test_scenes.hpp"

namespace strider::testing {
namespace {

locomotion::PlannerRequest Sample() {
  locomotion::PlannerRequest rq;
  rq.id = 4242;
  rq.walk_seq = 3;
  rq.t = 4.123456789012345;
  rq.nominal = footstep::testing::PaperWalk(10);
  rq.nominal.seq = 17;
  rq.nominal.swing_height = 0.0812345678;
  rq.nominal.contact[3].yaw = 0.1 / 3.0;
  rq.nominal.contact[5].p_WS.z() = 1e-17;
  rq.obstacles = footstep::testing::Obstacles(
      {footstep::testing::Sphere(3, 1.1, 0.05, 0.3, 0.0, -0.4), footstep::testing::Cylinder(9, 2.0, -0.2, 0.2, 1.0),
       footstep::testing::Box(250, 2.7, 0.1, 0.2, 0.25, 0.3)},
      4.12);
  return rq;
}

void ExpectSame(const locomotion::PlannerRequest& a, const locomotion::PlannerRequest& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.walk_seq, b.walk_seq);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.nominal.seq, b.nominal.seq);
  EXPECT_EQ(a.nominal.swing_height, b.nominal.swing_height);
  ASSERT_EQ(a.nominal.count, b.nominal.count);
  for (int i = 0; i < a.nominal.count; ++i) {
    const auto& x = a.nominal.contact[static_cast<std::size_t>(i)];
    const auto& y = b.nominal.contact[static_cast<std::size_t>(i)];
    EXPECT_EQ(x.foot, y.foot) << i;
    EXPECT_EQ(x.p_WS, y.p_WS) << i;  // bit for bit (17 digits)
    EXPECT_EQ(x.yaw, y.yaw) << i;
    EXPECT_EQ(x.t_touchdown, y.t_touchdown) << i;
    EXPECT_EQ(x.t_liftoff, y.t_liftoff) << i;
  }
  EXPECT_EQ(a.obstacles.t, b.obstacles.t);
  ASSERT_EQ(a.obstacles.count, b.obstacles.count);
  for (int i = 0; i < a.obstacles.count; ++i) {
    const auto& x = a.obstacles.obstacle[static_cast<std::size_t>(i)];
    const auto& y = b.obstacles.obstacle[static_cast<std::size_t>(i)];
    EXPECT_EQ(x.id, y.id) << i;
    EXPECT_EQ(x.shape, y.shape) << i;
    EXPECT_EQ(x.p_WO, y.p_WO) << i;
    EXPECT_EQ(x.v_WO, y.v_WO) << i;
    EXPECT_EQ(x.size, y.size) << i;
  }
}

TEST(PlannerFixtureTest, WriterAndReaderRoundTrip) {
  const locomotion::PlannerRequest rq = Sample();
  ASSERT_TRUE(std::isinf(rq.nominal.contact[0].t_touchdown));  // the initial stance: -inf, written as -.inf
  const firmware::PlannerRequestSolveInfo info{14, 37, 1080.5, 310.25, false};
  const std::string text = "---\n" + firmware::PlannerRequestToText(rq, &info, "round trip") + "---\n" +
                           firmware::PlannerRequestToText(rq, nullptr);
  const auto fx = ParsePlannerFixtures(text, "mem");
  ASSERT_EQ(fx.size(), 2U);
  ExpectSame(rq, fx[0].request);
  ExpectSame(rq, fx[1].request);
  EXPECT_TRUE(fx[0].has_solve);
  EXPECT_FALSE(fx[1].has_solve);
  EXPECT_EQ(fx[0].solve.iterations, 14);
  EXPECT_EQ(fx[0].solve.inner_iterations, 37);
  EXPECT_EQ(fx[0].solve.modelled_us, 1080.5);
  EXPECT_FALSE(fx[0].solve.safe);
  EXPECT_EQ(fx[0].name, "mem#1");
  // Written again, the text is identical.
  EXPECT_EQ(firmware::PlannerRequestToText(fx[1].request, nullptr), firmware::PlannerRequestToText(rq, nullptr));
}

void ExpectError(const std::string& text, const std::string& what) {
  try {
    (void)ParsePlannerFixtures(text, "bad.yaml");
    ADD_FAILURE() << "accepted a malformed fixture (" << what << ")";
  } catch (const FixtureError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.yaml", 0), 0U) << e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  if (k != std::string::npos) s.replace(k, from.size(), to);
  return s;
}

TEST(PlannerFixtureTest, MalformedFixturesAreRejectedWithTheLine) {
  const std::string good = firmware::PlannerRequestToText(Sample(), nullptr);
  ASSERT_NO_THROW((void)ParsePlannerFixtures(good, "good.yaml"));
  ExpectError("", "no planner request");
  ExpectError(Replace(good, "planner_request: 1", "planner_request: 2"), "unsupported version");
  ExpectError(Replace(good, "walk_seq: 3\n", ""), "missing key 'walk_seq'");
  ExpectError(Replace(good, "  count: 12", "  count: 11"), "nominal.count 11 but 12");
  ExpectError(Replace(good, "  count: 3", "  count: 4"), "obstacles.count 4 but 3");
  ExpectError(Replace(good, "sphere", "cone"), "shape: 'cone'");
  ExpectError(Replace(good, "- [0, ", "- [0, x"), "not a finite number");
  ExpectError(Replace(good, "- [0, ", "- [2, "), "out of [0, 1]");
  ExpectError(Replace(good, "- [0, ", "- [0, 1, "), "8 fields, expected 7");
  ExpectError(Replace(good, "id: 4242", "id: 4242\nid: 1"), "duplicate key 'id'");
  ExpectError(Replace(good, "t: 4.1", "tt: 4.1"), "unknown key 'tt'");
  ExpectError(Replace(good, "  seq: 17", "   seq: 17"), ":6: indentation");
}

// Expected cold outcome of our planner on each stored fixture. hard_0..5 are the requests of their runs with the
// longest modelled latency (fixtures/README.md): each is one where the run's planner (warm, side memory) used all
// three candidates x 30 iterations and found NO safe plan (solve: safe: 0 in the file) - that is why they are the
// slowest. Cold, ours agrees: not safe, and it says so (status infeasible or iteration limit, never kOk); the
// firmware keeps its previous plan then. hard_6 is the hardest request its run did solve safely: cold, safe and kOk.
// A planner change that alters any of these fails here: update the table and fixtures/README.md.
struct Expected {
  const char* file;
  bool safe;
};
constexpr Expected kExpected[] = {{"hard_0.yaml", false}, {"hard_1.yaml", false}, {"hard_2.yaml", false},
                                  {"hard_3.yaml", false}, {"hard_4.yaml", false}, {"hard_5.yaml", false},
                                  {"hard_6.yaml", true}};

TEST(PlannerFixtureTest, EveryStoredFixtureLoadsAndOurPlannerGivesItsDocumentedOutcome) {
  const auto paths = HardFixturePaths();
  ASSERT_EQ(paths.size(), std::size(kExpected)) << "tests/bench/fixtures/hard_*.yaml vs the table above";
  using Optimiser = footstep::FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;
  auto opt = std::make_unique<Optimiser>();
  const footstep::FootstepConfig cfg;
  ASSERT_EQ(opt->Init(cfg), core::Status::kOk);
  for (std::size_t k = 0; k < paths.size(); ++k) {
    SCOPED_TRACE(paths[k]);
    ASSERT_NE(paths[k].find(kExpected[k].file), std::string::npos);
    const auto fx = LoadPlannerFixtures(paths[k]);
    ASSERT_EQ(fx.size(), 1U);
    const locomotion::PlannerRequest& rq = fx[0].request;
    EXPECT_GE(rq.obstacles.count, 2);  // the hard scenes: several obstacles
    ASSERT_TRUE(fx[0].has_solve);
    EXPECT_EQ(fx[0].solve.safe, kExpected[k].safe);  // what the run's planner found
    opt->Reset();                                     // cold, as BM_FootstepPlanHard
    core::ContactPlan out;
    const footstep::FootstepResult r = opt->Solve(rq.nominal, rq.t, rq.obstacles, &out);
    EXPECT_EQ(r.safe, kExpected[k].safe)
        << "clearance " << r.min_clearance_m << " m, status " << core::ToString(r.status);
    EXPECT_EQ(out.count, rq.nominal.count);
    if (kExpected[k].safe) {
      EXPECT_EQ(r.status, core::Status::kOk) << core::ToString(r.status);
      EXPECT_GE(r.min_clearance_m, cfg.d_th_m);
    } else {
      // Unsafe is reported, never passed off as success.
      EXPECT_NE(r.status, core::Status::kOk) << core::ToString(r.status);
      EXPECT_TRUE(r.min_clearance_m < cfg.d_th_m || r.max_bound_violation_m > 1e-9);
    }
  }
}

}  // namespace
}  // namespace strider::testing
