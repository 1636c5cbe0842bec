# Goal form of walk with a sphere that crosses in front of the robot and stops on its way (obstacle campaign seed 2
# run 47's scene, rounded). When the planner's plan changes under it, the MPC fails a solve and re-publishes its
# previous plan, whose footholds were solved for the old targets: the swing feet must keep to the planner's new
# targets (gait.swing_mpc_foothold_check). With the check off (the former rule) this scene falls at 6.1 s
# (6.4 s with the wait off as well).
name: stale_foothold
duration_s: 30
walk: {goal: [3.2, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0, max_step_length_m: 0.2}
obstacles:
  - {shape: sphere, radius_m: 0.31, start_xyz: [1.66, -1.37, 0.31], stop_xyz: [1.27, 0.04, 0.31], move_start_s: 5.12, move_duration_s: 2.52}
end_when_settled_s: 2
