# Obstacle campaign (issue 9): 100 walks past one or two spheres (radius 0.2-0.4 m) that enter from either side at
# a random time (1-6 s), at up to 0.6 m/s, and stop on or near the path. Success: no fall, no robot-obstacle
# contact, standing within 0.05 m / 0.1 rad of the goal pose.
# Run: strider-sim --campaign firmware/campaigns/obstacles.yaml --out out/obstacles
name: obstacles
kind: obstacles
seed: 1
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
