# Goal form of walk with a slow sphere (0.19 m/s) crossing the way to the goal ahead of the robot and stopping on
# it: the planner finds no safe plan along the way while it moves, so the robot steps in place (wait) until it has
# stopped, then walks around it (detour). Obstacle campaign seed 1 run 35's scene, rounded; before the wait the
# robot evaded sideways and backwards for 3 s, and fell when the sphere stopped and the plan changed at once.
name: goal_wait
duration_s: 30
walk: {goal: [3.2, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.36, start_xyz: [1.37, 1.33, 0.36], stop_xyz: [1.46, -0.09, 0.36], move_start_s: 2.72, move_duration_s: 7.7}
end_when_settled_s: 2
