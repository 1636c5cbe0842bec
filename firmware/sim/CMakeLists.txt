# SPDX-License-Identifier: MIT
# Simulation-only parts of the composition root: the robustness campaign runner (child strider-sim processes).
# Linked by strider-sim only.
strider_add_library(NAME campaign SRCS campaign.cpp DEPS strider::loaders strider::runtime)
