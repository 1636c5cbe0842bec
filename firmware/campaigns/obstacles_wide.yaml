# Widened obstacle campaign ([robust]): one to three spheres of radius 0.2-0.45 m, entering from either side at 1-6 s
# at up to 0.8 m/s and stopping within +-0.2 m of the path, on the goal walk of obstacles.yaml. Not tuned on.
# Run: strider-sim --campaign firmware/campaigns/obstacles_wide.yaml --out out/obstacles_wide
name: obstacles_wide
kind: obstacles
seed: 1
base: obstacle_goal.yaml  # walk to a goal 3.2 m ahead (goal form; success = standing at the goal)
obstacles:
  runs: 100
  count: [1, 3]
  radius_m: [0.2, 0.45]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.8]
  stop_x_m: [0.8, 2.4]
  stop_offset_m: [-0.2, 0.2]
  start_distance_m: [1.2, 2.0]
