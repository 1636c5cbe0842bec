# SPDX-License-Identifier: MIT
# sim_hal/world: ODE world built from the robot description.
