# SPDX-License-Identifier: MIT
# hal/socketcan: filled in by [can].
