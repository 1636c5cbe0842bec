// SPDX-License-Identifier: MIT
// Reader of planner-request fixtures: the YAML documents strider-sim --dump-planner-requests writes
// (firmware/runtime/planner_request_text.hpp), used by BM_FootstepPlanHard and its test. Strict: every malformed or
// missing field is an error naming the file and line.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "control/locomotion/planner_client.hpp"
#include "firmware/runtime/planner_request_text.hpp"

namespace strider::testing {

struct FixtureError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PlannerFixture {
  locomotion::PlannerRequest request{};
  bool has_solve = false;                    ///< the document had a "solve:" line
  firmware::PlannerRequestSolveInfo solve{};  ///< what the run's solve did (informative)
  std::string name;                          ///< "file[#document]"
};

/// All documents of `text` ("---" separates them; the first may omit it). `name` prefixes the errors.
/// @throws FixtureError on a malformed document.
std::vector<PlannerFixture> ParsePlannerFixtures(const std::string& text, const std::string& name);

/// All documents of the file at `path`. @throws FixtureError (also when it cannot be read or holds none).
std::vector<PlannerFixture> LoadPlannerFixtures(const std::string& path);

/// The fixtures of BM_FootstepPlanHard: tests/bench/fixtures/hard_*.yaml, sorted by name, one document each.
std::vector<std::string> HardFixturePaths();

}  // namespace strider::testing
