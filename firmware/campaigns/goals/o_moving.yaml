# Goal walk ([robust] reference set: goals 4 m away in 8 directions, and goals with obstacles on the way).
name: o_moving
duration_s: 45
walk: {goal: [3.500, -1.000, -0.300], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.3, start_xyz: [1.8, 1.8, 0.3], stop_xyz: [1.8, -0.5, 0.3], move_start_s: 3.0, move_duration_s: 4.0}
