// SPDX-License-Identifier: MIT
// Reads the CAN bus topology YAML (firmware/params/can_topology*.yaml) into hal::socketcan::Topology with
// validated fields: unknown keys, missing fields and out-of-range values are ConfigErrors naming the field.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hal/socketcan/topology.hpp"

namespace strider::firmware {

/// Parses topology YAML text; `origin` names it in messages. Runs hal::socketcan::ValidateTopology.
/// @throws core::ConfigError. @rt init-only
hal::socketcan::Topology ParseTopologyYaml(const std::string& yaml, const std::string& origin);

/// Loads a topology file. @throws core::ConfigError. @rt init-only
hal::socketcan::Topology LoadTopologyFile(const std::string& path);

/// Replaces the interface names in bus order by a comma-separated list ("vcan0,vcan1,..."), e.g. to run the robot
/// topology on virtual CAN. @throws core::ConfigError when the count differs. @rt init-only
void RenameInterfaces(const std::string& comma_list, hal::socketcan::Topology* t);

/// Parses --bus-fds: a comma-separated list of inherited descriptors, one per bus of the topology, in bus order.
/// @throws core::ConfigError naming the bad item, or the count when it differs from `expected`. @rt init-only
std::vector<int> ParseBusFds(const std::string& list, std::size_t expected);

}  // namespace strider::firmware
