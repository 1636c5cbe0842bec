# SPDX-License-Identifier: MIT
add_subdirectory(config)
