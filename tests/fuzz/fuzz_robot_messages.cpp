// SPDX-License-Identifier: MIT
// libFuzzer target: arbitrary bytes on STRIDER_STATE and STRIDER_EVENT, as strider-ctl receives them (the robot is
// not trusted to be sane): the generated telemetry_t / event_t decoders, then everything strider-ctl prints from a
// decoded message (status line, watch screen, event line). Checks: no crash, no sanitizer report, bounded output.
#include <cstdint>
#include <deque>
#include <string>

#include "tests/fuzz/fuzz_link_support.hpp"
#include "tools/ctl/ctl_view.hpp"

namespace {

using strider::fuzz::Require;

// Every formatted piece is at most 255 characters (ctl_view.cpp), a huge number included: the bound of a view.
constexpr std::size_t kMaxView = 64 * 256;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int n = static_cast<int>(size);
  const strider::tools::ctl::LinkHealth health;
  strider_lcm::telemetry_t s;
  if (s.decode(data, 0, n) >= 0) {
    Require(strider::tools::ctl::FormatStatus(s, health).size() < kMaxView);
    Require(strider::tools::ctl::RenderWatch(&s, health, {}, "memq://").size() < kMaxView);
  }
  strider_lcm::event_t e;
  if (e.decode(data, 0, n) >= 0) {
    const std::string line = strider::tools::ctl::FormatEvent(e);
    Require(line.size() < 4 * 256);
    std::deque<std::string> events{line};
    Require(strider::tools::ctl::RenderWatch(nullptr, health, events, "memq://").size() < kMaxView);
  }
  return 0;
}
