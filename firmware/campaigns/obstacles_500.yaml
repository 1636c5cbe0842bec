# Reference campaign: obstacles.yaml with 500 runs and seed 3 (never tuned on), one run at a time per process so
# that two shards use the two cores.
# Run (README, obstacle campaign):
#   strider-sim --campaign firmware/campaigns/obstacles_500.yaml --shard 1/2 --out out/o500_1 &
#   strider-sim --campaign firmware/campaigns/obstacles_500.yaml --shard 2/2 --out out/o500_2; wait
#   strider-sim --campaign-merge out/o500_1 out/o500_2 --out out/obstacles_500
name: obstacles_500
kind: obstacles
seed: 3
jobs: 1
base: obstacle_goal.yaml  # walk to a goal 3.2 m ahead (goal form; success = standing at the goal)
obstacles:
  runs: 500
  count: [1, 2]
  radius_m: [0.2, 0.4]
  entry_time_s: [1.0, 6.0]
  speed_mps: [0.1, 0.6]
  stop_x_m: [1.0, 2.2]
  stop_offset_m: [-0.15, 0.15]
  start_distance_m: [1.2, 2.0]
