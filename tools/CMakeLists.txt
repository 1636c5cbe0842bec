# SPDX-License-Identifier: MIT
# Offline tools (plots, CAN-side simulator, jitter tool).

# ---- [can] (issue 7): strider-busim, the CAN-side simulator (tools/busim) ----
add_subdirectory(busim)

# ---- [logs]: strider-log, the flight log reader (tools/log) ----
add_subdirectory(log)
