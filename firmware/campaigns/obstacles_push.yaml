# Pushes among obstacles: the first 40 scenes of obstacles.yaml (seed 1; the push is drawn after the obstacles, so
# run i has run i's obstacles), each with one push of 2-6 N s for 0.1 s in a random direction around the walking
# direction at 2-10 s (walking, waiting or detouring), where the footstep planner owns the footholds and the
# open-floor capture rules are off.
# Run: strider-sim --campaign firmware/campaigns/obstacles_push.yaml --out out/obstacles_push
name: obstacles_push
extends: obstacles.yaml
obstacles:
  runs: 40
  push_impulse_ns: [2.0, 6.0]
  push_time_s: [2.0, 10.0]
