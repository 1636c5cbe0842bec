# Walk 12 steps forward (0.2 m steps, 0.75 s per step as in the paper's Fig. 4 gait).
name: walk
duration_s: 12
walk: {steps: 12, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
goal_x_m: 2.0
