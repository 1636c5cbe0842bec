# SPDX-License-Identifier: MIT
# Offline tools (plots, CAN-side simulator, jitter tool) and strider-ctl, the operator's command line.

# ---- [can] (issue 7): strider-busim, the CAN-side simulator (tools/busim) ----
add_subdirectory(busim)

# ---- [ops]: strider-ctl over LCM (tools/ctl) ----
add_subdirectory(ctl)

# ---- [logs]: strider-log, the flight log reader (tools/log) ----
add_subdirectory(log)

# ---- [viewer]: strider-view --live's bridge from the LCM telemetry to the viewer (tools/viewer/bridge) ----
add_subdirectory(viewer/bridge)
