# Goal form of walk past two large spheres, the first fast (widened campaign, seed 1, run 93's scene, rounded). The
# first comes at the robot from the right at 0.7 m/s and the planner's steps retreat while the CoM still moves
# forward: the next foothold must follow the DCM (capture.viability). With the rule off (viability_off.yaml) this
# scene falls at 4.5 s, before any contact.
name: dcm_viability
duration_s: 31.5
walk: {goal: [3.55, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0, max_step_length_m: 0.2}
obstacles:
  - {shape: sphere, radius_m: 0.41, start_xyz: [1.85, -1.55, 0.41], stop_xyz: [1.36, 0.11, 0.41], move_start_s: 3.79, move_duration_s: 2.25}
  - {shape: sphere, radius_m: 0.44, start_xyz: [2.17, 1.66, 0.44], stop_xyz: [2.31, -0.14, 0.44], move_start_s: 5.05, move_duration_s: 6.67}
end_when_settled_s: 2
