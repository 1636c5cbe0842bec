// SPDX-License-Identifier: MIT
// Robustness campaigns: many scenarios generated (seeded) from ranges in a YAML file, run in parallel as child
// strider-sim processes, summarised in campaign.json. Two kinds: randomized moving obstacles, and a push-recovery
// map (largest survived impulse per gait phase and direction, by bisection).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/loaders/scenario.hpp"

namespace strider::firmware {

/// A closed interval [lo, hi] read from YAML as a number or a two-element list.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

struct ObstacleCampaign {
  int runs = 100;
  Range count{1, 2};               ///< obstacles per run (integers)
  Range radius_m{0.2, 0.4};
  Range entry_time_s{1.0, 6.0};    ///< when an obstacle starts moving
  Range speed_mps{0.1, 0.6};
  Range stop_x_m{1.0, 2.0};        ///< where along the walking direction it stops
  Range stop_offset_m{-0.15, 0.15};  ///< lateral offset of the stop point from the path ("on or near the path")
  Range start_distance_m{1.2, 2.0};  ///< lateral distance it comes from (either side, chosen at random)
};

struct PushCampaign {
  int phases = 8;            ///< gait phases per step cycle (left + right step)
  int directions = 8;        ///< push directions (0 = forward, counter-clockwise)
  double duration_s = 0.1;   ///< push duration; impulse = force x duration
  Range impulse_ns{0.0, 40.0};  ///< bisection interval of the impulse [N s]
  double tolerance_ns = 1.0;    ///< bisection stops when the interval is this narrow
  int first_push_step = 3;      ///< the push happens during this footstep (after the gait is established)
  double settle_s = 3.0;        ///< the run continues this long after the push
  int max_cells = 0;            ///< 0 = all phases x directions; else only the first N cells (short campaigns)
};

struct CampaignSpec {
  std::string name;
  std::string kind;  ///< "obstacles" | "push_map"
  std::uint64_t seed = 1;
  int jobs = 0;      ///< parallel runs; 0 = number of CPUs
  Scenario base;     ///< the walk every run starts from (duration, walk, goal)
  ObstacleCampaign obstacles;
  PushCampaign push;
  std::string config;  ///< controller parameter file given to every run (strider-sim --config); "" = defaults
};

/// @throws core::ConfigError naming the key and its allowed range. @rt init-only
CampaignSpec LoadCampaign(const std::string& path);

/// The i-th generated obstacle scenario (deterministic in seed and i).
Scenario GenerateObstacleRun(const CampaignSpec& spec, int i);

/// Runs the campaign with `sim_exe` as the per-run executable, writing DIR/campaign.json, DIR/runs/<i>/ and
/// DIR/failures/<i>.yaml (+ .seed) for every failed run. Returns 0 (campaign completed; the success rate is a
/// result, not an error) or 1 when a run could not be started.
int RunCampaign(const CampaignSpec& spec, const std::string& sim_exe, const std::string& out_dir, bool quiet);

}  // namespace strider::firmware
