// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary text as a topology file. Either a ConfigError naming the problem, or a topology that
// passed validation and whose bus loads are finite and positive. Anything else (a crash, another exception, a
// sanitizer report) is a bug.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "control/core/status.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "hal/socketcan/topology.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const strider::hal::socketcan::Topology t = strider::firmware::ParseTopologyYaml(text, "fuzz.yaml");
    for (const auto& l : strider::hal::socketcan::ComputeBusLoads(t, 1000.0))
      if (!std::isfinite(l.load) || l.load < 0.0) std::abort();
    try {
      strider::hal::socketcan::CheckBusLoad(t, 1000.0);
    } catch (const strider::core::ConfigError&) {
    }
  } catch (const strider::core::ConfigError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
