# Goal form of walk: a goal behind and to the left, facing backwards. The robot turns on the way (the sequence is
# generated from the goal pose, not from a step count) and ends standing within 0.05 m / 0.1 rad of the goal.
name: goal_turn
duration_s: 18
walk: {goal: [-1.0, 0.5, 3.0], step_time_s: 0.75, start_s: 1.0}
