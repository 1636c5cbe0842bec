# obstacles_push.yaml with harder pushes: the same 40 scenes and push times and directions, 4-8 N s.
# Run: strider-sim --campaign firmware/campaigns/obstacles_push_hard.yaml --out out/obstacles_push_hard
name: obstacles_push_hard
extends: obstacles_push.yaml
obstacles:
  push_impulse_ns: [4.0, 8.0]
