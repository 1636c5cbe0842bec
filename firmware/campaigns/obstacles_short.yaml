# Short obstacle campaign (the sim-labelled test): 10 runs drawn from the same distribution as obstacles.yaml
# (one or two spheres, radius 0.2-0.4 m, entering from either side at 1-6 s, up to 0.6 m/s, stopping on or near
# the path), with another seed.
name: obstacles_short
kind: obstacles
seed: 11
base: obstacle_goal.yaml  # walk to a goal 3.2 m ahead (goal form; success = standing at the goal)
obstacles:
  runs: 10
  count: [1, 2]
  radius_m: [0.2, 0.4]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.6]
  stop_x_m: [1.0, 2.2]
  stop_offset_m: [-0.15, 0.15]
  start_distance_m: [1.2, 2.0]
