// SPDX-License-Identifier: MIT
// ops_inject: publishes the bad commands of strider-ctl's end-to-end test on STRIDER_COMMAND: a replay (one signed
// stand, its bytes sent twice: the first is valid and taken, the second rejected), malformed bytes (too short, too
// long), a stale and an out-of-range command.
#include <lcm/lcm-cpp.hpp>

#include <string>
#include <vector>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "hal/lcm/protocol.hpp"

namespace strider::hal::lcm {
namespace {

int Main(int argc, char** argv) {
  firmware::Cli cli("ops_inject", "Publishes bad operator commands (tests).");
  cli.AddString("--lcm-url", "URL", "LCM provider", kDefaultUrl);
  cli.AddString("--key", "FILE", "the key to sign with");
  cli.AddChoice("--what", {"replay", "malformed", "stale", "out_of_range"}, "what to send", "replay");
  if (!cli.Parse(argc, argv, "ops_inject\n")) return 0;
  if (!cli.given("--key")) throw firmware::UsageError{"ops_inject: --key FILE is required"};
  const Key key = LoadKeyFile(cli.str("--key"));
  ::lcm::LCM lcm(cli.str("--lcm-url"));
  if (!lcm.good()) throw core::ConfigError("--lcm-url: LCM cannot open it");
  const std::string what = cli.str("--what");
  core::OperatorCommand c;
  // One sender per kind of injection (0x1a2b3c40 + 0..3), so that each run starts its own sequence.
  c.sender = 0x1a2b3c40 + (what == "replay" ? 0 : what == "malformed" ? 1 : what == "stale" ? 2 : 3);
  c.seq = 1;
  c.stamp_us = RealtimeNowUs();
  c.kind = core::OperatorCommandKind::kStand;
  std::vector<std::uint8_t> b(kMaxSignedBytes);
  if (what == "stale") c.stamp_us -= 2'000'000;
  if (what == "out_of_range") {
    c.kind = core::OperatorCommandKind::kWalkToGoal;
    c.goal_x_m = 100.0;
  }
  b.resize(EncodeCommand(c, key, b.data(), b.size()));
  if (what == "malformed") {
    lcm.publish(kCommandChannel, b.data(), static_cast<unsigned>(b.size() - 1));
    b.push_back(0);
    lcm.publish(kCommandChannel, b.data(), static_cast<unsigned>(b.size()));
    return 0;
  }
  lcm.publish(kCommandChannel, b.data(), static_cast<unsigned>(b.size()));
  if (what == "replay") lcm.publish(kCommandChannel, b.data(), static_cast<unsigned>(b.size()));
  return 0;
}

}  // namespace
}  // namespace strider::hal::lcm

int main(int argc, char** argv) { return strider::firmware::RunMain("ops_inject", &strider::hal::lcm::Main, argc, argv); }
