# SPDX-License-Identifier: MIT
# Scenario acceptance tests (label sim): strider-sim runs in lockstep and its summary.json is checked.
# They run serially (RUN_SERIAL) so that the wall-clock figures (MPC deadline) are not distorted by each other.
set(SIM $<TARGET_FILE:strider-sim>)
set(CHECK /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_scenario.py)
set(OUT ${CMAKE_CURRENT_BINARY_DIR})
set(COMMON_EXPECT fell=false collisions=0 rt_heap_allocations=0)
# The MPC deadline is a wall-clock figure; sanitizer builds run 2-5x slower, so they check behaviour only.
if(NOT STRIDER_SANITIZE)
  list(APPEND COMMON_EXPECT mpc.deadline_misses=0)
endif()

add_test(NAME scenario_stand_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/stand stand --expect ${COMMON_EXPECT} --max max_estimation_error_m=0.01)
add_test(NAME scenario_walk_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/walk walk --expect ${COMMON_EXPECT} goal_reached=true
          --max max_estimation_error_m=0.05)
add_test(NAME scenario_push_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/push push --expect ${COMMON_EXPECT})
add_test(NAME scenario_obstacle_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/obstacle obstacle --expect ${COMMON_EXPECT} goal_reached=true
          --min min_obstacle_clearance_m=0.0)
# Goal form of walk (walk: {goal: [x, y, yaw]}): goal_reached means the true base within 0.05 m / 0.1 rad of it.
add_test(NAME scenario_goal_turn_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_turn ${CMAKE_CURRENT_SOURCE_DIR}/goal_turn.yaml --expect ${COMMON_EXPECT}
          goal_reached=true goal_unreachable=false --max goal_error_m=0.05)
# The sphere stands on the way: the footsteps follow the detour route around it (the planner alone kept 0.17 m).
add_test(NAME scenario_goal_obstacle_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_obstacle ${CMAKE_CURRENT_SOURCE_DIR}/goal_obstacle.yaml --expect
          ${COMMON_EXPECT} goal_reached=true --max goal_error_m=0.05 detour.side_switches=0
          --min min_obstacle_clearance_m=0.3 detour.routes=1)
# A slow sphere crosses the way and stops on it: the wait steps in place while it moves, then the detour; without
# the wait (wait_off.yaml) this scene falls at 11.3 s.
add_test(NAME scenario_goal_wait_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_wait ${CMAKE_CURRENT_SOURCE_DIR}/goal_wait.yaml --expect
          ${COMMON_EXPECT} goal_reached=true --max goal_error_m=0.05 --min wait.steps=1 detour.routes=1
          min_obstacle_clearance_m=0.1)
# A crossing sphere changes the plan while the MPC fails: the swing feet ignore the re-published plan's footholds,
# which were solved for the old targets; without that check this scene falls at 6.1 s.
add_test(NAME scenario_stale_foothold_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/stale_foothold ${CMAKE_CURRENT_SOURCE_DIR}/stale_foothold.yaml --expect
          ${COMMON_EXPECT} goal_reached=true --max goal_error_m=0.05 --min swing.mpc_footholds_ignored=1
          min_obstacle_clearance_m=0.1)
# A fast sphere makes the planner retreat while the CoM still moves forward: the next foothold follows the DCM
# (capture.viability); with the rule off (viability_off.yaml) this scene falls at 4.5 s, before any contact.
add_test(NAME scenario_dcm_viability_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/dcm_viability ${CMAKE_CURRENT_SOURCE_DIR}/dcm_viability.yaml --expect
          ${COMMON_EXPECT} goal_reached=true --max goal_error_m=0.05 --min capture.viability_moves=1
          min_obstacle_clearance_m=0.1)
# A fast sphere stops where the robot is about to stand: with the wait's retreat (retreat_on.yaml; off by default)
# the wait starts mid-swing and steps back out of its predicted sweep; stepping in place (the default) the sphere
# hits the robot at 5.86 s.
add_test(NAME scenario_goal_retreat_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_retreat ${CMAKE_CURRENT_SOURCE_DIR}/goal_retreat.yaml
          --args "--config ${CMAKE_CURRENT_SOURCE_DIR}/retreat_on.yaml" --expect ${COMMON_EXPECT} goal_reached=true
          --max goal_error_m=0.05 --min wait.retreats=1 min_obstacle_clearance_m=0.1)
# A goal given up at its step limit ends standing with goal_unreachable (not a fall).
add_test(NAME scenario_goal_unreachable_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_unreachable ${CMAKE_CURRENT_SOURCE_DIR}/goal_unreachable.yaml --expect
          ${COMMON_EXPECT} goal_reached=false goal_unreachable=true --max steps_taken=6)
# A goal during a goal walk replaces it (operator commands, lockstep).
add_test(NAME scenario_goal_redirect_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_redirect ${CMAKE_CURRENT_SOURCE_DIR}/goal_redirect.yaml --expect
          ${COMMON_EXPECT} operator.applied=2 operator.refused=0 operator.goals_reached=1
          operator.walk_goal_reached=true --max operator.walk_goal_distance_m=0.05)
# The estimator's optional stance-foot trust (estimator.load_trust): the trailing foot slides 6-12 mm in each double
# stance; trusting it, leg odometry drifts 3.4 cm over this walk (README), with the trust the estimate stays within
# 1 cm (measured 0.46 cm).
add_test(NAME scenario_goal_turn_load_trust_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/goal_turn_trust ${CMAKE_CURRENT_SOURCE_DIR}/goal_turn.yaml
          --args "--config ${CMAKE_CURRENT_SOURCE_DIR}/load_trust.yaml" --expect ${COMMON_EXPECT} goal_reached=true
          --max max_estimation_error_m=0.01 goal_error_m=0.05)
add_test(NAME scenario_walk_800hz_sim_test
  COMMAND ${CHECK} ${SIM} ${OUT}/walk800 walk --args "--config ${CMAKE_CURRENT_SOURCE_DIR}/rate_800hz.yaml"
          --expect ${COMMON_EXPECT} goal_reached=true)
add_test(NAME scenario_determinism_sim_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_determinism.py ${SIM} ${OUT}/determinism push 4
          --imu-noise)
set_tests_properties(scenario_stand_sim_test scenario_walk_sim_test scenario_push_sim_test scenario_obstacle_sim_test
                     scenario_goal_turn_sim_test scenario_goal_obstacle_sim_test scenario_goal_wait_sim_test
                     scenario_stale_foothold_sim_test scenario_dcm_viability_sim_test scenario_goal_retreat_sim_test
                     scenario_goal_redirect_sim_test
                     scenario_goal_unreachable_sim_test scenario_goal_turn_load_trust_sim_test
                     scenario_walk_800hz_sim_test scenario_determinism_sim_test
                     PROPERTIES LABELS sim RUN_SERIAL TRUE TIMEOUT 900)

# Real time, nothing paused (README "Allocation"): the obstacle walk paced by the wall clock with the MPC and the
# footstep planner in their own threads; the RT thread's counter excludes nothing (the ODE plant stepped in the
# tick is counted too), so rt_heap_allocations must be 0. Whether the robot stays up depends on this machine's load
# (wall-clock MPC), so a fault is allowed; the threads must have worked (solves) for the count to mean something.
if(NOT STRIDER_SANITIZE)
  add_test(NAME realtime_no_alloc_test
    COMMAND ${CHECK} ${SIM} ${OUT}/realtime_obstacle obstacle --args "--realtime --duration 10" --any-exit-code
            --expect rt_heap_allocations=0 --min mpc.solves=40 planner.solves=100)
  set_tests_properties(realtime_no_alloc_test PROPERTIES LABELS "no_alloc;sim" RUN_SERIAL TRUE TIMEOUT 120)
endif()

# Short campaigns (issue 9), seeded and lockstep, so their outcome is deterministic. Bounds: the obstacle campaign's
# success rate is checked against a floor below the full campaign's rate (README), the push map's forward cells
# against the paper's 97.5 N x 0.1 s. The stance width at every touchdown of the runs that did not fall is checked
# against the planner's 0.16 m bound less 1 cm of tracking (with the old 0.12 m bound every run but one had
# touchdowns 0.125-0.147 m wide).
set(CHECK_CAMPAIGN /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_campaign.py ${SIM})
add_test(NAME campaign_obstacles_short_sim_test
  COMMAND ${CHECK_CAMPAIGN} ${PROJECT_SOURCE_DIR}/firmware/campaigns/obstacles_short.yaml ${OUT}/campaign_obstacles
          obstacles --min-success-rate 0.6 --min-stance-width 0.15)
add_test(NAME campaign_push_short_sim_test
  COMMAND ${CHECK_CAMPAIGN} ${PROJECT_SOURCE_DIR}/firmware/campaigns/push_short.yaml ${OUT}/campaign_push
          push --min-forward-impulse 9.75)
set_tests_properties(campaign_obstacles_short_sim_test campaign_push_short_sim_test
                     PROPERTIES LABELS "sim;campaign" RUN_SERIAL TRUE TIMEOUT 1200)

# Sharded campaigns ([robust]): a tiny campaign unsharded and as 2 shards + --campaign-merge give the same
# campaign.json (per-run results and totals, apart from wall-clock figures); bad --shard / --campaign-merge input
# exits 2 naming the flag or field. About 35 s each on 2 cores.
set(CHECK_SHARDS /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_campaign_shards.py ${SIM})
add_test(NAME campaign_shard_merge_obstacles_test COMMAND ${CHECK_SHARDS} ${OUT}/campaign_shards_obstacles obstacles)
add_test(NAME campaign_shard_merge_push_test COMMAND ${CHECK_SHARDS} ${OUT}/campaign_shards_push push)
set_tests_properties(campaign_shard_merge_obstacles_test campaign_shard_merge_push_test
                     PROPERTIES LABELS "sim;campaign" RUN_SERIAL TRUE TIMEOUT 90)
