# SPDX-License-Identifier: MIT
# control/model: filled in by its issue.
