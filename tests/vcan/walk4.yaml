# SPDX-License-Identifier: MIT
# The vcan test's walk: the 1 s stand ramp, then 4 footsteps of 0.2 m (0.75 s each), then a short settle.
name: vcan_walk4
duration_s: 4.5
walk: {steps: 4, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
