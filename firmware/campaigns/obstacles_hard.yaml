# Hard planner scenes (issue 13, BM_FootstepPlanHard fixtures): 10 walks past two or three spheres (radius
# 0.2-0.45 m) entering from either side at up to 0.8 m/s and stopping on or near the path, so that several
# obstacles are near the feet at once. Run: strider-sim --campaign firmware/campaigns/obstacles_hard.yaml --out DIR
name: obstacles_hard
kind: obstacles
seed: 13
base: obstacle
jobs: 1
obstacles:
  runs: 10
  count: [2, 3]
  radius_m: [0.2, 0.45]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.8]
  stop_x_m: [1.0, 2.2]
  stop_offset_m: [-0.15, 0.15]
  start_distance_m: [1.2, 2.0]
