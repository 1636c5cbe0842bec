# SPDX-License-Identifier: MIT
# [rt] (issue 6): RT loop mode machine and overrun policy, hand-off threads (TSan: label `threads`), allocation
# proofs (counter + Eigen's malloc guard), the callgrind tick budget, and the strider-jitter timing check.
strider_add_test(NAME linear_histogram_test SRCS linear_histogram_test.cpp LABELS unit)
strider_add_test(NAME rt_loop_mode_test SRCS rt_loop_mode_test.cpp LABELS unit DEPS strider::runtime)
strider_add_test(NAME rt_loop_obstacle_stale_test SRCS rt_loop_obstacle_stale_test.cpp LABELS unit ops DEPS strider::runtime)
# The log path's threads, built from its sources alone (so the TSan build needs no runtime library).
set(LOG_PATH_SRCS ${PROJECT_SOURCE_DIR}/firmware/runtime/log_sink.cpp ${PROJECT_SOURCE_DIR}/firmware/runtime/flight_recorder.cpp
    ${PROJECT_SOURCE_DIR}/firmware/loaders/flight_log.cpp)
find_package(ZLIB REQUIRED)
strider_add_test(NAME log_sink_threads_test SRCS log_sink_threads_test.cpp ${LOG_PATH_SRCS}
                 LABELS unit threads DEPS strider::core ZLIB::ZLIB)
target_compile_definitions(log_sink_threads_test PRIVATE STRIDER_HAVE_ZLIB=1)
# [timing] The planner runtime: lockstep's modelled planner thread, and the real one (TSan: label threads), built
# from its sources so the TSan build needs no runtime library.
strider_add_test(NAME planner_runtime_test SRCS planner_runtime_test.cpp ${PROJECT_SOURCE_DIR}/firmware/runtime/planner_runtime.cpp
                 LABELS unit threads DEPS strider::footstep strider::core)
# [logs] The flight recorder: format round trip, torn and corrupt blocks, rotation, the budget over a modelled
# 24 h, the free-space guard, write errors, fault windows, run directories (never overwriting).
strider_add_test(NAME flight_recorder_test SRCS flight_recorder_test.cpp LABELS unit DEPS strider::runtime TIMEOUT 300)
if(STRIDER_WITH_IPOPT)
  # [timing] Lockstep's modelled MPC thread: latency from the solve's work, deferral, the newest snapshot wins.
  strider_add_test(NAME mpc_runtime_test SRCS mpc_runtime_test.cpp LABELS unit DEPS strider::runtime)
  strider_add_test(NAME mpc_handoff_test SRCS mpc_handoff_test.cpp LABELS unit threads DEPS strider::mpc TIMEOUT 900)
endif()
if(STRIDER_WITH_ODE AND STRIDER_WITH_IPOPT)
  strider_add_test(NAME rt_loop_alloc_sim_test SRCS rt_loop_alloc_sim_test.cpp LABELS no_alloc sim
                   DEPS strider::runtime strider::sim_hal TIMEOUT 1800)
endif()

# The RT path under Eigen's malloc guard, asserts live: every Eigen-using source of the path is compiled into this
# executable with -UNDEBUG -DEIGEN_RUNTIME_NO_MALLOC (and nothing Eigen-using is linked from a library), so no
# unguarded inline Eigen function can stand in for a guarded one.
set(RT_PATH_SRCS
  control/model/robot_model.cpp control/model/configuration.cpp
  control/estimation/state_estimator.cpp
  control/footstep/nominal_plan.cpp control/footstep/detour.cpp control/footstep/goal_gait.cpp control/footstep/capture_step.cpp control/footstep/footstep_optimiser.cpp
  control/wbc/qp_solver.cpp control/wbc/standing_controller.cpp control/wbc/whole_body_controller.cpp
  control/safety/safety_supervisor.cpp
  control/mpc/mpc_config.cpp control/mpc/contact_schedule.cpp control/mpc/foot_trajectory.cpp
  control/mpc/plan_interpolation.cpp
  control/locomotion/controller.cpp control/locomotion/planner_client.cpp control/locomotion/standing_configuration.cpp
  control/locomotion/swing_tracker.cpp
  firmware/loaders/params.cpp firmware/runtime/rt_loop.cpp firmware/runtime/log_sink.cpp
  firmware/runtime/flight_recorder.cpp firmware/loaders/flight_log.cpp
  firmware/loaders/urdf_loader.cpp firmware/loaders/yaml_fields.cpp firmware/loaders/data_dir.cpp)
list(TRANSFORM RT_PATH_SRCS PREPEND ${PROJECT_SOURCE_DIR}/)
strider_add_test(NAME rt_path_eigen_guard_test LABELS unit no_alloc
  SRCS rt_path_eigen_guard_test.cpp ${RT_PATH_SRCS}
  DEPS strider::core yaml-cpp PkgConfig::URDFDOM ZLIB::ZLIB)
if(TARGET rt_path_eigen_guard_test)  # not in sanitizer builds
  target_compile_options(rt_path_eigen_guard_test PRIVATE -UNDEBUG)
  target_compile_definitions(rt_path_eigen_guard_test PRIVATE EIGEN_RUNTIME_NO_MALLOC STRIDER_HAVE_ZLIB=1
    STRIDER_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/firmware")
endif()

# Compute budget of one tick: instruction count under callgrind (deterministic; loose regression bounds, ~4.5x and
# ~6x the figures measured at the time of writing: 1.08 M per WALK tick, 0.16 M per STAND tick). Not labelled unit:
# the sanitizer builds must not run valgrind.
strider_add_executable(NAME tick_callgrind_driver SRCS tick_callgrind_driver.cpp
  DEPS strider::runtime strider::test_support)
add_test(NAME tick_callgrind_timing_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_callgrind.py
          --driver $<TARGET_FILE:tick_callgrind_driver> --ticks 300 --max-walk 5e6 --max-stand 1e6
          --json ${CMAKE_CURRENT_BINARY_DIR}/callgrind_tick.json)
set_tests_properties(tick_callgrind_timing_test PROPERTIES LABELS timing SKIP_RETURN_CODE 77 TIMEOUT 900)

# strider-jitter on the wall clock: loose bounds only (timing), and --require-rt's refusal without privileges.
if(TARGET strider-jitter)
  set(CHECK_JITTER /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_jitter.py --jitter $<TARGET_FILE:strider-jitter>)
  add_test(NAME jitter_null_timing_test
    COMMAND ${CHECK_JITTER} --mode timing --hal null --duration 2.5 --out ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME jitter_sim_timing_test
    COMMAND ${CHECK_JITTER} --mode timing --hal sim --duration 2 --out ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(jitter_null_timing_test jitter_sim_timing_test PROPERTIES
    LABELS timing RUN_SERIAL TRUE TIMEOUT 300)
  add_test(NAME jitter_require_rt_test COMMAND ${CHECK_JITTER} --mode require-rt)
  set_tests_properties(jitter_require_rt_test PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
