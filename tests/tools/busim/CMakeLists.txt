# SPDX-License-Identifier: MIT
# strider-busim's parts: the emulated driver and the fault plan.
strider_add_test(NAME driver_emulator_test SRCS driver_emulator_test.cpp LABELS unit DEPS strider::busim_driver)
if(STRIDER_WITH_ODE)
  strider_add_test(NAME fault_plan_test SRCS fault_plan_test.cpp LABELS unit
    DEPS strider::busim strider::loaders)
endif()
