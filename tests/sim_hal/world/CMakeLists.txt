# SPDX-License-Identifier: MIT
# Tests of sim_hal/world.
