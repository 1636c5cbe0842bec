# Held-out push-recovery map: push_map.yaml with 7 phases x 7 directions instead of 8 x 8, so that no cell but
# phase 0 / 0 deg lies on the tuning map's grid (phases k/7 of the cycle, directions k x 51.4 deg). Tune on
# push_map.yaml, check here.
# Run: strider-sim --campaign firmware/campaigns/push_map_7x7.yaml --out out/push_map_7x7
name: push_map_7x7
extends: push_map.yaml
push:
  phases: 7
  directions: 7
