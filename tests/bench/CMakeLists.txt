# SPDX-License-Identifier: MIT
# strider-bench: the Google Benchmark binary for the hot paths (names are a contract, ../shared/DESIGN.md §6).
# Each module adds one block: target_sources(strider-bench PRIVATE <module>_bench.cpp) + its link libraries.
add_executable(strider-bench bench_main.cpp)
target_link_libraries(strider-bench PRIVATE strider::warnings strider::test_support benchmark::benchmark)

# control/model: BM_MassMatrix, BM_MassMatrixDart (DART reference, when built), BM_Rnea, BM_FrameJacobians.
target_sources(strider-bench PRIVATE model_bench.cpp)
target_link_libraries(strider-bench PRIVATE strider::model strider::loaders)
if(TARGET strider::model_dart_reference)
  target_link_libraries(strider-bench PRIVATE strider::model_dart_reference)
  set_source_files_properties(model_bench.cpp PROPERTIES COMPILE_DEFINITIONS STRIDER_MODEL_BENCH_DART=1)
endif()

# sim_hal/world: BM_SimStep (+ QuickStep and obstacle variants).
if(STRIDER_WITH_ODE)
  target_sources(strider-bench PRIVATE sim_bench.cpp)
  target_link_libraries(strider-bench PRIVATE strider::sim_world strider::loaders)
endif()

# control/mpc: BM_MpcSolveWarm (closed-loop receding-horizon replay), BM_MpcSolveCold.
if(STRIDER_WITH_IPOPT)
  target_sources(strider-bench PRIVATE mpc_bench.cpp)
  target_link_libraries(strider-bench PRIVATE strider::mpc)
endif()

# Whole-body controller tick (model + dynamics + QP): BM_WbcTick; the QP alone on captured hard ticks: BM_WbcQpHard.
if(TARGET strider::runtime)
  target_sources(strider-bench PRIVATE wbc_bench.cpp wbc_qp_hard_bench.cpp)
  target_link_libraries(strider-bench PRIVATE strider::wbc strider::loaders strider::runtime)
endif()

# control/footstep: BM_FootstepPlan, BM_FootstepPlanWarm (10/1, 16/8), BM_FootstepPlanHard (campaign fixtures,
# fixtures/README.md), and the Ceres pairs at equal accuracy (README.md).
# Planner-request fixtures: the reader of strider-sim --dump-planner-requests' YAML, and its unit test.
add_library(strider_planner_fixture STATIC planner_fixture.cpp)
target_link_libraries(strider_planner_fixture PUBLIC strider::test_support strider::locomotion
                      PRIVATE strider::warnings)
strider_add_test(NAME planner_fixture_test SRCS planner_fixture_test.cpp LABELS unit TIMEOUT 60
  DEPS strider_planner_fixture strider::footstep)
target_sources(strider-bench PRIVATE footstep_bench.cpp)
target_link_libraries(strider-bench PRIVATE strider::footstep strider_planner_fixture)
if(TARGET Ceres::ceres)
  target_link_libraries(strider-bench PRIVATE Ceres::ceres)
  set_source_files_properties(footstep_bench.cpp PROPERTIES COMPILE_DEFINITIONS STRIDER_FOOTSTEP_BENCH_CERES=1)
endif()

# control/wbc QP solver: BM_QpSolve (random 55/18/100 WBC size and the peers' 30/0/24), BM_QpSolveWbcLike,
# BM_QpSolveWarm (drifting WBC-like ticks, 0 = cold, 1 = warm start).
target_sources(strider-bench PRIVATE qp_bench.cpp)
target_link_libraries(strider-bench PRIVATE strider::wbc)

# strider-tick-floor: this machine's timing floor for a fixed ~60 us tick of arithmetic (wall and thread CPU per
# chunk, per block of 16 000: the size of a campaign run), to tell a controller's worst case from the machine's.
add_executable(strider-tick-floor tick_floor_main.cpp)
target_link_libraries(strider-tick-floor PRIVATE strider::warnings)
