# SPDX-License-Identifier: MIT
strider_add_test(NAME campaign_spec_test SRCS campaign_spec_test.cpp LABELS unit DEPS strider::campaign)
