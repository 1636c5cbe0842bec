# SPDX-License-Identifier: MIT
# hal/null: a HAL without a robot (fixed joints, IMU at rest, no obstacles, a manual clock). Header-only.
strider_add_library(NAME hal_null DEPS strider::hal)
