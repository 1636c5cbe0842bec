# Reference campaign: obstacles.yaml with 500 runs and seed 3 (never tuned on), one run at a time per process so
# that two shards use the two cores.
# Run (README, obstacle campaign):
#   strider-sim --campaign firmware/campaigns/obstacles_500.yaml --shard 1/2 --out out/o500_1 &
#   strider-sim --campaign firmware/campaigns/obstacles_500.yaml --shard 2/2 --out out/o500_2; wait
#   strider-sim --campaign-merge out/o500_1 out/o500_2 --out out/obstacles_500
name: obstacles_500
extends: obstacles.yaml  # its base and every obstacle range
seed: 3
jobs: 1
obstacles:
  runs: 500
