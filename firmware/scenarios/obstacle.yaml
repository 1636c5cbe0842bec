# Paper Sec. VI: a 0.3 m sphere starts moving at t = 2 s, moves for 2 s and stops on the nominal path; the robot
# walks around it and reaches goal_x_m beyond it.
name: obstacle
duration_s: 16
walk: {steps: 18, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.3, start_xyz: [1.3, 1.5, 0.3], stop_xyz: [1.3, 0.0, 0.3], move_start_s: 2.0, move_duration_s: 2.0}
goal_x_m: 2.0
