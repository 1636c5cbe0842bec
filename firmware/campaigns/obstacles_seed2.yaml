# Held-out check of obstacles.yaml: the same campaign with seed 2 (never tuned on).
# Run: strider-sim --campaign firmware/campaigns/obstacles_seed2.yaml --out out/obstacles_seed2
name: obstacles_seed2
extends: obstacles.yaml  # its base and every obstacle range; only the seed differs
seed: 2
