# Second held-out check of the widened campaign: obstacles_wide.yaml with seed 11. Created when obstacles_wide.yaml
# (seed 1) had been read for a decision (the wait's retreat, README), so that one wide campaign stays never tuned on.
# Run: strider-sim --campaign firmware/campaigns/obstacles_wide_seed11.yaml --out out/obstacles_wide_seed11
name: obstacles_wide_seed11
extends: obstacles_wide.yaml  # its base and every obstacle range; only the seed differs
seed: 11
