// SPDX-License-Identifier: MIT
// Paths of repository files used by tests (the model file, scenarios, configs).
#pragma once

#include <string>

namespace strider::test {

inline std::string SourcePath(const std::string& relative) { return std::string(STRIDER_SOURCE_DIR) + "/" + relative; }
inline std::string ModelPath() { return SourcePath("firmware/robot/draco3.urdf"); }

}  // namespace strider::test
