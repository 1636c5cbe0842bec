# Tuning set of the widened campaign: obstacles_wide.yaml with seed 7. Changes aimed at the wide scenes are chosen on
# this campaign; obstacles_wide.yaml (seed 1) stays the held-out check.
# Run: strider-sim --campaign firmware/campaigns/obstacles_wide_tune.yaml --out out/obstacles_wide_tune
name: obstacles_wide_tune
extends: obstacles_wide.yaml  # its base and every obstacle range; only the seed differs
seed: 7
