# SPDX-License-Identifier: MIT
# control/mpc: filled in by its issue.
