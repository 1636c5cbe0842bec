# Goal form of walk with a sphere standing on the straight way to the goal: the planner detours, and the sequence,
# regenerated at every touchdown, grows by the steps the detour costs.
name: goal_obstacle
duration_s: 18
walk: {goal: [3.0, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.25, start_xyz: [1.5, 0.02, 0.25]}
