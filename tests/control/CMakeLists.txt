# SPDX-License-Identifier: MIT
add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(estimation)
add_subdirectory(footstep)
add_subdirectory(mpc)
add_subdirectory(wbc)
add_subdirectory(safety)
add_subdirectory(locomotion)
