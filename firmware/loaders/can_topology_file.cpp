// SPDX-License-Identifier: MIT
// Topology YAML reader (schema in hal/socketcan/PROTOCOL.md §6 and the shipped files).
#include "firmware/loaders/can_topology_file.hpp"

#include <fstream>
#include <map>
#include <sstream>

#include "control/core/status.hpp"
#include "firmware/loaders/yaml_fields.hpp"

namespace strider::firmware {
namespace {

namespace sc = hal::socketcan;

sc::Range ReadRange(config::YamlMap& m, const char* key, const char* unit) {
  const std::vector<double> v = m.Doubles(key, 2, -1e6, 1e6, unit);
  return sc::Range{v[0], v[1]};
}

struct Profile {
  sc::DriverRanges ranges;
  double damping_kd = 1.0;
};

Profile ReadProfile(config::YamlMap& m) {
  Profile p;
  p.ranges.q = ReadRange(m, "q", "rad");
  p.ranges.qd = ReadRange(m, "qd", "rad/s");
  p.ranges.kp = ReadRange(m, "kp", "N m/rad");
  p.ranges.kd = ReadRange(m, "kd", "N m s/rad");
  p.ranges.tau = ReadRange(m, "tau", "N m");
  p.damping_kd = m.Double("damping_kd", 1e-6, 1e4, "N m s/rad");
  return p;
}

int ActuatedIndex(const std::string& name) {
  for (int a = 0; a < core::kNumActuated; ++a)
    if (core::kJointNames[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])] == name)
      return a;
  return -1;
}

}  // namespace

hal::socketcan::Topology ParseTopologyYaml(const std::string& yaml, const std::string& origin) {
  config::YamlMap root = config::YamlMap::LoadString(yaml, origin);
  sc::Topology t;
  t.origin = origin;
  t.command_timeout_ms = root.Double("command_timeout_ms", 1.0, 1000.0, "ms", 20.0);

  std::map<std::string, Profile> profiles;
  for (config::YamlMap& p : root.Maps("profiles", true)) {
    const std::string name = p.String("name");
    if (profiles.count(name) != 0) throw core::ConfigError(p.Where("name") + " = '" + name + "' is defined twice");
    profiles[name] = ReadProfile(p);
    p.Finish();
  }

  std::string imu_bus;
  {
    config::YamlMap imu = root.Map("imu");
    imu_bus = imu.String("bus");
    t.imu.base_id = static_cast<std::uint32_t>(imu.Int("id", 0x180, 0x7FD, static_cast<int>(sc::kDefaultImuBaseId)));
    t.imu.ranges.rate_rad_s = imu.Double("rate_range_rad_s", 0.1, 100.0, "rad/s", 34.9);
    t.imu.ranges.accel_m_s2 = imu.Double("accel_range_m_s2", 1.0, 2000.0, "m/s^2", 156.9);
    imu.Finish();
  }

  for (config::YamlMap& b : root.Maps("buses", true)) {
    sc::BusSpec bus;
    bus.interface = b.String("interface");
    bus.bitrate = b.Double("bitrate", 1e4, 1e6, "bit/s");
    bus.fd = b.Bool("fd");
    bus.data_bitrate = b.Double("data_bitrate", 1e4, 1.2e7, "bit/s", bus.bitrate);
    for (config::YamlMap& j : b.Maps("joints", true)) {
      sc::JointSpec js;
      js.name = j.String("name");
      js.actuated = ActuatedIndex(js.name);
      js.node = static_cast<std::uint32_t>(j.Int("id", 1, static_cast<int>(sc::kMaxNode)));
      js.ratio = j.Double("ratio", 0.01, 100.0, "", 1.0);
      const std::string prof = j.String("profile");
      const auto it = profiles.find(prof);
      if (it == profiles.end()) throw core::ConfigError(j.Where("profile") + " = '" + prof + "' is not a profile");
      js.ranges = it->second.ranges;
      js.damping_kd = it->second.damping_kd;
      j.Finish();
      bus.joints.push_back(js);  // an unknown name is reported by ValidateTopology with the list of valid ones
    }
    b.Finish();
    t.buses.push_back(bus);
  }
  root.Finish();
  t.imu.bus = sc::FindBus(t, imu_bus);
  if (t.imu.bus < 0) throw core::ConfigError(origin + ": imu.bus = '" + imu_bus + "' is not one of the buses");
  sc::ValidateTopology(t);
  return t;
}

hal::socketcan::Topology LoadTopologyFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::ConfigError("--topology: cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseTopologyYaml(ss.str(), path);
}

void RenameInterfaces(const std::string& comma_list, hal::socketcan::Topology* t) {
  std::vector<std::string> names;
  std::stringstream ss(comma_list);
  std::string item;
  while (std::getline(ss, item, ',')) names.push_back(item);
  if (names.size() != t->buses.size())
    throw core::ConfigError("--interfaces: " + std::to_string(names.size()) + " names given, the topology has " +
                            std::to_string(t->buses.size()) + " buses");
  for (std::size_t b = 0; b < names.size(); ++b) t->buses[b].interface = names[b];
  sc::ValidateTopology(*t);
}

std::vector<int> ParseBusFds(const std::string& list, std::size_t expected) {
  std::vector<int> fds;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int fd = -1;
    try {
      fd = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || fd < 0) throw core::ConfigError("--bus-fds: '" + item + "' is not a file descriptor");
    fds.push_back(fd);
  }
  if (fds.size() != expected)
    throw core::ConfigError("--bus-fds: " + std::to_string(fds.size()) + " descriptors given, the topology has " +
                            std::to_string(expected) + " buses");
  return fds;
}

}  // namespace strider::firmware
