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
  /// Goal-form base: the goal is moved forward along the walking direction until the robot standing there is at
  /// least this far from every obstacle's surface at rest (its torso disk 0.38 m + the planner's 0.2 m activation
  /// distance + 0.22 m to approach), so that a sphere stopping on the goal does not make the run unreachable by
  /// construction; the duration grows by the steps the longer walk needs. 0: the goal stays where the base has it.
  double goal_clearance_m = 0.8;
  /// A push per run while walking among the obstacles (0 0: none): impulse drawn from push_impulse_ns, start from
  /// push_time_s, direction uniform around the walking direction, on the torso for push_duration_s. Drawn after the
  /// obstacles, so a campaign with pushes has the scenes of the same campaign without.
  Range push_impulse_ns{0.0, 0.0};
  Range push_time_s{2.0, 8.0};
  double push_duration_s = 0.1;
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

/// A deterministic subset of a campaign: run (push map: cell) indices i with i % n == k - 1. {1, 1} = all.
struct Shard {
  int k = 1;
  int n = 1;
  bool given = false;  ///< --shard was given: campaign.json records "shard" (even 1/1)
  bool Has(int i) const { return i % n == k - 1; }
};

/// Parses "K/N". @throws core::ConfigError "--shard: expected K/N with 1 <= K <= N <= 1000, got '...'"
Shard ParseShard(const std::string& text);

/// Failure taxonomy of one obstacle run (campaign.json runs[].outcome), rules applied in this order:
///   crashed        no summary.json, or a nonzero exit without a latched fault (signal, exception, ...)
///   contact        a robot-obstacle contact (collisions > 0), unless the fall provably came first
///                  (fall time known, contact time known, fall earlier): a fall after a contact is "contact"
///   fall           the robot fell (summary fell = true, or a latched `fall` fault)
///   unreachable    the controller latched `goal_unreachable` (ended standing, the goal could not be reached safely)
///   short_of_goal  the base scenario has a goal and summary goal_reached = false
///   success        none of the above (success = true exactly for this class)
/// The contact time is the first log.csv row whose running minimum clearance is 0 (the simulator sets it to 0 on
/// contact); the fall time is the `fall` fault's time, else the first log.csv row with the base below 0.5 m.
inline constexpr const char* kOutcomes[] = {"success", "fall", "contact", "short_of_goal", "unreachable", "crashed"};

/// Runs the campaign (or the shard of it) with `sim_exe` as the per-run executable, writing DIR/campaign.json,
/// DIR/runs/<i>/ and DIR/failures/<i>.yaml (+ .cmd) for every failed run. Returns 0 (campaign completed; the
/// success rate is a result, not an error) or 1 when a run could not be started.
int RunCampaign(const CampaignSpec& spec, const std::string& sim_exe, const std::string& out_dir, bool quiet,
                const Shard& shard = Shard{});

/// Merges the campaign.json of shard output directories into out_dir/campaign.json, exactly as the unsharded
/// campaign writes it (same run/cell order and per-run text, totals recomputed), and copies (hard-links when it
/// can) their runs/ and failures/. @throws core::ConfigError naming the shard directory when the shards come
/// from different campaigns (name, kind, seed, config, campaign_digest), overlap, or miss runs (named).
int MergeCampaign(const std::vector<std::string>& shard_dirs, const std::string& out_dir, bool quiet);

/// strider-sim --campaign-merge DIR... --out DIR [--quiet]: parses its own arguments (a variable number of
/// directories), merges, draws the plots. Bad input: UsageError / ConfigError (exit 2).
int CampaignMergeMain(int argc, char** argv);

/// tools/plot_campaign.py DIR when it and /usr/bin/python3 are there (outcome.png / push_map.png).
void RunCampaignPlots(const std::string& out_dir, bool quiet);

}  // namespace strider::firmware
