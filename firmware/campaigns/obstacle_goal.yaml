# Base scenario of the obstacle campaigns: walk to a goal pose 3.2 m ahead (goal form: the footsteps are generated
# from the goal and regenerated at every touchdown, so a detour adds the steps it needs). Success: standing within
# 0.05 m / 0.1 rad of the goal (true base), no fall, no contact. 30 s leaves time for a detour around two spheres
# stopping on the path (the straight walk takes 13 s).
name: obstacle_goal
duration_s: 30
walk: {goal: [3.2, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0}
