# SPDX-License-Identifier: MIT
# Offline tools (plots, CAN-side simulator, jitter tool).
