# Goal walk ([robust] reference set: goals 4 m away in 8 directions, and goals with obstacles on the way).
name: o_ahead
duration_s: 45
walk: {goal: [4.000, 0.000, 0.000], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.3, start_xyz: [2.0, 0.0, 0.3]}
