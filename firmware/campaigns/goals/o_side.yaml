# Goal walk ([robust] reference set: goals 4 m away in 8 directions, and goals with obstacles on the way).
name: o_side
duration_s: 45
walk: {goal: [1.000, 3.500, 1.200], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: cylinder, radius_m: 0.25, height_m: 1.0, start_xyz: [0.5, 1.7, 0.5]}
