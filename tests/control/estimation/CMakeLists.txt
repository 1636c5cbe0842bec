# SPDX-License-Identifier: MIT
# Tests of control/estimation.
