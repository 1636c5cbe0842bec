# Held-out check of obstacles.yaml: the same campaign with seed 2 (never tuned on).
# Run: strider-sim --campaign firmware/campaigns/obstacles_seed2.yaml --out out/obstacles_seed2
name: obstacles_seed2
kind: obstacles
seed: 2
base: obstacle_goal.yaml  # walk to a goal 3.2 m ahead (goal form; success = standing at the goal)
obstacles:
  runs: 100
  count: [1, 2]
  radius_m: [0.2, 0.4]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.6]
  stop_x_m: [1.0, 2.2]
  stop_offset_m: [-0.15, 0.15]
  start_distance_m: [1.2, 2.0]
