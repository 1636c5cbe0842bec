# Goal form of walk with a 0.59 m/s sphere crossing the way and stopping where the robot is about to stand, while a
# second one, crossed earlier, stops on the way ahead: the planner finds no safe plan, and the stance stands in the
# first sphere's predicted sweep, so with the wait's retreat (retreat_on.yaml) the wait starts mid-swing and its
# quicker steps go back out of the sweep, then the walk goes on around both. obstacles_wide_tune (the tuning
# campaign) run 20's scene, rounded; stepping in place (the default) the sphere hits the robot at 5.86 s (6 contacts
# in all; the campaign's run fell after them).
name: goal_retreat
duration_s: 30
walk: {goal: [3.2, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.206, start_xyz: [0.41, -1.371, 0.206], stop_xyz: [0.88, 0.178, 0.206], move_start_s: 4.557, move_duration_s: 2.76}
  - {shape: sphere, radius_m: 0.242, start_xyz: [1.878, -1.309, 0.242], stop_xyz: [1.428, -0.025, 0.242], move_start_s: 3.434, move_duration_s: 2.617}
end_when_settled_s: 2
