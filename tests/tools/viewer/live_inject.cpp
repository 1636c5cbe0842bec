// SPDX-License-Identifier: MIT
// live_inject: what viewer_live_test plays into the link besides the robot's telemetry: signed obstacle sets (with
// the robot's key, or another one: a forgery), bytes that are no telemetry_t, a telemetry message captured and
// published again (a replay), and one with a NaN position.
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "control/core/status.hpp"
#include "firmware/loaders/cli.hpp"
#include "hal/lcm/protocol.hpp"
#include "strider_lcm/telemetry_t.hpp"

namespace strider::hal::lcm {
namespace {

struct Capture {
  std::vector<std::uint8_t> bytes;
  void On(const ::lcm::ReceiveBuffer* rb, const std::string&) {
    if (bytes.empty()) bytes.assign(static_cast<const std::uint8_t*>(rb->data),
                                    static_cast<const std::uint8_t*>(rb->data) + rb->data_size);
  }
};

int Main(int argc, char** argv) {
  firmware::Cli cli("live_inject", "Publishes obstacles and bad telemetry for the live viewer's test.");
  cli.AddString("--lcm-url", "URL", "LCM provider", kDefaultUrl);
  cli.AddString("--key", "FILE", "the key to sign obstacle sets with");
  cli.AddChoice("--what", {"obstacles", "garbage_state", "replay_state", "nonfinite_state"}, "what to send",
                "obstacles");
  cli.AddDouble("--x", -50.0, 50.0, "obstacles: the sphere's x [m]", 1.5);
  cli.AddDouble("--duration", 0.0, 60.0, "obstacles: publish at 20 Hz this long [s]", 2.0);
  cli.AddInt("--count", 1, 1000, "garbage/replay/nonfinite: messages to send", 5);
  if (!cli.Parse(argc, argv, "live_inject\n")) return 0;
  ::lcm::LCM lcm(cli.str("--lcm-url"));
  if (!lcm.good()) throw core::ConfigError("--lcm-url: LCM cannot open it");
  const std::string what = cli.str("--what");
  const auto count = static_cast<int>(cli.integer("--count"));
  if (what == "obstacles") {
    if (!cli.given("--key")) throw firmware::UsageError{"live_inject: --key FILE is required"};
    const Key key = LoadKeyFile(cli.str("--key"));
    ObstacleMessage m;
    m.sender = 0x5eed0000u + static_cast<std::uint64_t>(RealtimeNowUs() & 0xffff);  // one per run
    m.set.count = 1;
    m.set.obstacle[0].id = 3;
    m.set.obstacle[0].shape = core::ShapeType::kSphere;
    m.set.obstacle[0].p_WO = core::Vec3(cli.num("--x"), 0.3, 0.3);
    m.set.obstacle[0].size = core::Vec3(0.2, 0.0, 0.0);
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(cli.num("--duration"))) {
      ++m.seq;
      m.stamp_us = RealtimeNowUs();
      std::uint8_t b[kMaxSignedBytes];
      const std::size_t n = EncodeObstacles(m, key, b, sizeof b);
      lcm.publish(kObstacleChannel, b, static_cast<unsigned>(n));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }
  if (what == "garbage_state") {
    std::vector<std::uint8_t> b(100, 0xA5);
    for (int i = 0; i < count; ++i) lcm.publish(kStateChannel, b.data(), static_cast<unsigned>(b.size()));
    return 0;
  }
  Capture cap;
  lcm.subscribe(kStateChannel, &Capture::On, &cap);
  const auto t0 = std::chrono::steady_clock::now();
  while (cap.bytes.empty() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) lcm.handleTimeout(100);
  if (cap.bytes.empty()) throw core::ConfigError("no telemetry to capture within 5 s");
  if (what == "nonfinite_state") {
    strider_lcm::telemetry_t m{};
    m.decode(cap.bytes.data(), 0, static_cast<int>(cap.bytes.size()));
    m.position[0] = std::nan("");
    m.seq += 100000;  // would be new: only the NaN makes it a reject
    cap.bytes.assign(static_cast<std::size_t>(m.getEncodedSize()), 0);
    m.encode(cap.bytes.data(), 0, static_cast<int>(cap.bytes.size()));
  } else {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the robot's seq has moved on: a replay
  }
  for (int i = 0; i < count; ++i) lcm.publish(kStateChannel, cap.bytes.data(), static_cast<unsigned>(cap.bytes.size()));
  return 0;
}

}  // namespace
}  // namespace strider::hal::lcm

int main(int argc, char** argv) {
  return strider::firmware::RunMain("live_inject", &strider::hal::lcm::Main, argc, argv);
}
