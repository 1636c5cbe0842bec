# SPDX-License-Identifier: MIT
# control/footstep: filled in by its issue.
