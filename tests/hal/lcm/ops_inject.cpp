// SPDX-License-Identifier: MIT
// ops_inject: publishes the bad commands of strider-ctl's end-to-end test on STRIDER_COMMAND: a replay (one signed
// stand, its bytes sent twice: the first is valid and taken, the second rejected), malformed bytes (too short, too
// long), a stale and an out-of-range command; and, as perception would, on STRIDER_OBSTACLES: signed obstacle sets
// at a rate for a while (--what obstacles), or one out-of-range set and one malformed message (--what bad_obstacles).
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "hal/lcm/protocol.hpp"

namespace strider::hal::lcm {
namespace {

// --what obstacles: one vertical cylinder (x, y, radius; 1 m tall) re-published with a fresh stamp at `rate_hz`
// for `duration_s`, as a perception process does; bad_obstacles: the same set with x = 100 m (out_of_range), then
// the bytes of a valid message cut short by one (malformed).
int Obstacles(::lcm::LCM& lcm, const Key& key, bool bad, const std::vector<double>& xyr, double rate_hz,
              double duration_s) {
  ObstacleMessage m;
  m.sender = bad ? 0x1a2b3c51 : 0x1a2b3c50;
  m.set.count = 1;
  core::ObstacleState& o = m.set.obstacle[0];
  o.id = 1;
  o.shape = core::ShapeType::kCylinder;
  o.p_WO = core::Vec3(xyr[0], xyr[1], 0.5);
  o.size = core::Vec3(xyr[2], 1.0, 0.0);
  std::vector<std::uint8_t> b(kMaxSignedBytes);
  const auto t0 = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  for (int i = 0;; ++i) {
    m.seq = static_cast<std::uint64_t>(i + 1);
    m.stamp_us = RealtimeNowUs();
    if (bad) o.p_WO.x() = 100.0;
    const std::size_t n = EncodeObstacles(m, key, b.data(), b.size());
    if (n == 0) throw core::ConfigError("ops_inject: cannot encode the obstacle set");
    lcm.publish(kObstacleChannel, b.data(), static_cast<unsigned>(n));
    if (bad) {
      lcm.publish(kObstacleChannel, b.data(), static_cast<unsigned>(n - 1));
      return 0;
    }
    const auto next = t0 + (i + 1) * period;
    if (std::chrono::duration<double>(next - t0).count() > duration_s) return 0;
    std::this_thread::sleep_until(next);  // the publisher's own rate
  }
}

int Main(int argc, char** argv) {
  firmware::Cli cli("ops_inject", "Publishes bad operator commands (tests).");
  cli.AddString("--lcm-url", "URL", "LCM provider", kDefaultUrl);
  cli.AddString("--key", "FILE", "the key to sign with");
  cli.AddChoice("--what", {"replay", "malformed", "stale", "out_of_range", "obstacles", "bad_obstacles"},
                "what to send", "replay");
  cli.AddString("--obstacle", "X,Y,R", "obstacles: a vertical cylinder at (X, Y) [m] of radius R [m]", "1,0,0.1");
  cli.AddDouble("--rate", 1.0, 200.0, "obstacles: sets per second", 20.0);
  cli.AddDouble("--duration", 0.0, 600.0, "obstacles: publish this long [s]", 1.0);
  if (!cli.Parse(argc, argv, "ops_inject\n")) return 0;
  if (!cli.given("--key")) throw firmware::UsageError{"ops_inject: --key FILE is required"};
  const Key key = LoadKeyFile(cli.str("--key"));
  ::lcm::LCM lcm(cli.str("--lcm-url"));
  if (!lcm.good()) throw core::ConfigError("--lcm-url: LCM cannot open it");
  const std::string what = cli.str("--what");
  if (what == "obstacles" || what == "bad_obstacles") {
    std::vector<double> xyr;
    std::string spec = cli.str("--obstacle");
    for (std::size_t pos = 0; pos <= spec.size();) {
      const std::size_t comma = std::min(spec.find(',', pos), spec.size());
      try {
        xyr.push_back(std::stod(spec.substr(pos, comma - pos)));
      } catch (const std::exception&) {
        throw firmware::UsageError{"ops_inject: --obstacle X,Y,R: '" + spec + "' is not three numbers"};
      }
      pos = comma + 1;
    }
    if (xyr.size() != 3) throw firmware::UsageError{"ops_inject: --obstacle X,Y,R: '" + spec + "' is not three numbers"};
    return Obstacles(lcm, key, what == "bad_obstacles", xyr, cli.num("--rate"), cli.num("--duration"));
  }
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
