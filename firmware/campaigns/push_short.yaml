# Short push campaign (the sim-labelled test): forward pushes at two phases of the gait cycle (start of a left and
# of a right step), coarse bisection (about 10 runs in all).
name: push_short
kind: push_map
seed: 1
base: walk
push:
  phases: 2
  directions: 1
  duration_s: 0.1
  impulse_ns: [0.0, 32.0]
  tolerance_ns: 4.0
  first_push_step: 3
  settle_s: 2.5
