# Base scenario of the obstacle campaigns: walk to a goal pose 3.2 m ahead (goal form: the footsteps are generated
# from the goal and regenerated at every touchdown, so a detour adds the steps it needs). Success: standing within
# 0.05 m / 0.1 rad of the goal (true base), no fall, no contact. 30 s leaves time for a detour around two spheres
# stopping on the path (the straight walk takes 13 s). A campaign moves the goal forward when a sphere stops too
# close to it (obstacles.goal_clearance_m, 0.8 m from its surface), and lengthens the run by the added steps.
name: obstacle_goal
duration_s: 30
walk: {goal: [3.2, 0.0, 0.0], step_time_s: 0.75, start_s: 1.0}
# End 2 s after the walk is over with every obstacle at rest (duration_s stays the cap): the standing robot is
# still checked for those 2 s, and a campaign does not simulate minutes of standing.
end_when_settled_s: 2.0
