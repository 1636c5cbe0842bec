# SPDX-License-Identifier: MIT
# control/locomotion: the per-tick walking pipeline (estimator -> footstep planner -> MPC snapshot / newest plan ->
# reference -> whole-body QP -> joint command) as pure control code (std + Eigen; time and measurements as arguments).
strider_add_library(NAME locomotion
  SRCS controller.cpp planner_client.cpp standing_configuration.cpp swing_tracker.cpp
  DEPS strider::core strider::model strider::estimation strider::footstep strider::mpc strider::wbc)
