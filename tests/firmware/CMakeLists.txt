# SPDX-License-Identifier: MIT
add_subdirectory(loaders)  # URDF, scenario and parameter files
add_subdirectory(fw)       # [can] (issue 7): strider-fw against strider-busim
add_subdirectory(runtime)  # [rt] (issue 6): RT loop, hand-off, allocation, callgrind and jitter tests
add_subdirectory(sim)      # campaign files (extends)
