# SPDX-License-Identifier: MIT
# Tests of control/footstep. The Ceres cross-check needs STRIDER_WITH_CERES (Ceres is found by the top level).
strider_add_test(NAME nominal_plan_test SRCS nominal_plan_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME goal_gait_test SRCS goal_gait_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME detour_test SRCS detour_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME capture_step_test SRCS capture_step_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME footstep_terms_test SRCS footstep_terms_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME footstep_optimiser_test SRCS footstep_optimiser_test.cpp LABELS unit DEPS strider::footstep)
strider_add_test(NAME footstep_optimiser_no_alloc_test SRCS footstep_optimiser_no_alloc_test.cpp LABELS unit no_alloc
  DEPS strider::footstep)
if(STRIDER_WITH_CERES AND TARGET Ceres::ceres)
  strider_add_test(NAME footstep_optimiser_ceres_test SRCS footstep_optimiser_ceres_test.cpp LABELS unit
    DEPS strider::footstep Ceres::ceres)
endif()
