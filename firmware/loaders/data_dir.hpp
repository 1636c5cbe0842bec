// SPDX-License-Identifier: MIT
// Where the firmware's data (model file, parameters, scenarios) lives: $STRIDER_DATA_DIR, else
// <executable>/../share/strider (installed image), else the source tree's firmware/ folder.
#pragma once

#include <string>

namespace strider::config {

/// @rt init-only
std::string DataDir();

}  // namespace strider::config
