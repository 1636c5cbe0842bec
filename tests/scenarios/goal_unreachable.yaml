# A goal the walk may not reach within its step limit: after 4 steps the controller gives up, stands at the next
# touchdown and reports goal_unreachable (not a fall, not reached).
name: goal_unreachable
duration_s: 8
walk: {goal: [2.0, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0, max_steps: 4}
