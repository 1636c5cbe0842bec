// SPDX-License-Identifier: MIT
// strider-ctl's text views of the robot: the one-line status and the `watch` screen. Pure functions of a decoded
// telemetry_t (any field values, NaN included: the robot is not trusted to send sane ones).
#pragma once

#include <deque>
#include <string>

#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"
#include "tools/ctl/operator_client.hpp"

namespace strider::tools::ctl {

/// Names of the latched faults in fault_mask ("none" when empty), comma-separated.
std::string FaultNames(std::int64_t fault_mask);
/// The mode's name ("?" for an unknown number).
std::string ModeName(std::int8_t mode);
/// One line: mode, pose, goal and distance, faults, heartbeat, link.
std::string FormatStatus(const strider_lcm::telemetry_t& s, const LinkHealth& h);
/// What an event says, from its kind and code.
std::string EventText(const strider_lcm::event_t& e);
/// One line for an event: loop time, text, the command's seq.
std::string FormatEvent(const strider_lcm::event_t& e);
/// The watch screen (plain text, lines separated by '\n', at most 80 columns), newest events last.
std::string RenderWatch(const strider_lcm::telemetry_t* s, const LinkHealth& h, const std::deque<std::string>& events,
                        const std::string& url);

}  // namespace strider::tools::ctl
