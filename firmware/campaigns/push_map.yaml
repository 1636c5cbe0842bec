# Push-recovery map (issue 9): walking forward, a push of impulse F x 0.1 s in 8 directions at 8 phases of the gait
# cycle (left + right step); for each cell the largest survived impulse by bisection (1 N s tolerance).
# The paper's pushes (97.5 N x 0.1 s = 9.75 N s, forward) must be inside the survived region.
# Run: strider-sim --campaign firmware/campaigns/push_map.yaml --out out/push_map
name: push_map
kind: push_map
seed: 1
base: walk
push:
  phases: 8
  directions: 8
  duration_s: 0.1
  impulse_ns: [0.0, 40.0]
  tolerance_ns: 1.0
  first_push_step: 3
  settle_s: 3.0
