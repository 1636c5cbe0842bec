# Obstacle campaign (issue 9): 100 walks past one or two spheres (radius 0.2-0.4 m) that enter from either side at
# a random time (1-6 s), at up to 0.6 m/s, and stop on or near the path. Success: no fall, no robot-obstacle
# contact, goal reached. Run: strider-sim --campaign firmware/campaigns/obstacles.yaml --out out/obstacles
name: obstacles
kind: obstacles
seed: 1
base: obstacle            # the walk (duration, steps, goal) of the built-in obstacle scenario
obstacles:
  runs: 100
  count: [1, 2]
  radius_m: [0.2, 0.4]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.6]
  stop_x_m: [1.0, 2.2]
  stop_offset_m: [-0.15, 0.15]
  start_distance_m: [1.2, 2.0]
