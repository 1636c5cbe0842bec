// SPDX-License-Identifier: MIT
// The project's DRACO3 model as the tests load it (through the loaders library: link strider::loaders).
#pragma once

#include "control/core/robot_description.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::test {

/// The project's DRACO3 model (parsed once per process).
inline const core::RobotDescription& Draco3() {
  static const core::RobotDescription desc = config::LoadUrdf(ModelPath());
  return desc;
}

}  // namespace strider::test
