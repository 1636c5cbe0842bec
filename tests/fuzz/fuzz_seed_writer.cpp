// SPDX-License-Identifier: MIT
// Writes the seed corpora of the operator-link fuzz targets: valid messages of every kind (signed with each target's
// key), so that mutation starts from the decoders' accepted paths. Usage: fuzz_seed_writer COMMANDS OBSTACLES ROBOT
#include <cstdio>
#include <string>
#include <vector>

#include "hal/lcm/protocol.hpp"
#include "strider_lcm/event_t.hpp"
#include "strider_lcm/telemetry_t.hpp"
#include "tests/fuzz/fuzz_link_support.hpp"

namespace lcmp = strider::hal::lcm;

namespace {

void Write(const std::string& path, const std::uint8_t* data, std::size_t n) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(data, 1, n, f) != n) std::perror(path.c_str());
  if (f != nullptr) std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fuzz_seed_writer COMMAND_DIR OBSTACLE_DIR ROBOT_DIR\n");
    return 2;
  }
  std::uint8_t buf[lcmp::kMaxSignedBytes];
  const std::int64_t stamp = 1'800'000'000'000'000;
  for (int k = 1; k <= 6; ++k) {
    strider::core::OperatorCommand c;
    c.kind = static_cast<strider::core::OperatorCommandKind>(k);
    c.sender = 42;
    c.seq = static_cast<std::uint64_t>(k);
    c.stamp_us = stamp;
    if (k == 1) c.goal_x_m = 1.5, c.goal_y_m = 0.3, c.goal_yaw_rad = 0.5;
    if (k == 2) c.vx_mps = 0.2, c.wz_radps = 0.1;
    Write(std::string(argv[1]) + "/kind" + std::to_string(k), buf, lcmp::EncodeCommand(c, strider::fuzz::CommandKey(), buf, sizeof buf));
  }
  lcmp::ObstacleMessage m;
  m.sender = 7;
  m.seq = 1;
  m.stamp_us = stamp;
  for (int n = 0; n <= 3; ++n) {
    m.set.count = n;
    for (int i = 0; i < n; ++i) {
      auto& o = m.set.obstacle[static_cast<std::size_t>(i)];
      o.id = static_cast<std::uint8_t>(i);
      o.shape = static_cast<strider::core::ShapeType>(i);
      o.p_WO = strider::core::Vec3(1.0 + i, -0.5, 0.3);
      o.v_WO = strider::core::Vec3(0, 0.4, 0);
      o.size = i == 0 ? strider::core::Vec3(0.3, 0, 0)
                      : (i == 1 ? strider::core::Vec3(0.2, 1.0, 0) : strider::core::Vec3(0.2, 0.3, 0.4));
    }
    Write(std::string(argv[2]) + "/count" + std::to_string(n), buf, lcmp::EncodeObstacles(m, strider::fuzz::ObstacleKey(), buf, sizeof buf));
  }
  std::vector<std::uint8_t> big(4096);
  strider_lcm::telemetry_t t{};
  t.mode = 3;
  t.goal_active = 1;
  t.fault_mask = 1 << 15;
  int n = t.encode(big.data(), 0, static_cast<int>(big.size()));
  Write(std::string(argv[3]) + "/telemetry", big.data(), static_cast<std::size_t>(n));
  strider_lcm::event_t e{};
  e.kind = 4;
  e.code = 3;
  n = e.encode(big.data(), 0, static_cast<int>(big.size()));
  Write(std::string(argv[3]) + "/event", big.data(), static_cast<std::size_t>(n));
  return 0;
}
