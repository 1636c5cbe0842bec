# SPDX-License-Identifier: MIT
# control/wbc: filled in by its issue.
