# A goal sent while a goal walk is under way replaces it (operator commands, lockstep): the robot heads for 2 m
# ahead, is redirected after 3 s to a goal to its left, facing left, and stands there.
name: goal_redirect
duration_s: 22
commands:
  - {at_s: 2.0, goal: [2.0, 0.0, 0.0]}
  - {at_s: 5.0, goal: [1.0, 1.0, 1.5]}
