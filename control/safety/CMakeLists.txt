# SPDX-License-Identifier: MIT
# control/safety: filled in by its issue.
