# SPDX-License-Identifier: MIT
# control/estimation: filled in by its issue.
