# Goal walk ([robust] reference set: goals 4 m away in 8 directions, and goals with obstacles on the way).
name: g1
duration_s: 45
walk: {goal: [2.828, 2.828, 1.000], step_time_s: 0.75, start_s: 1.0}
