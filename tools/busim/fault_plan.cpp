// SPDX-License-Identifier: MIT
// Fault plan parsing (flags and YAML) and resolution against the topology.
#include "tools/busim/fault_plan.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "control/core/status.hpp"
#include "firmware/loaders/yaml_fields.hpp"

namespace strider::busim {
namespace {

constexpr const char* kKinds[] = {"drop", "delay", "silent", "driver_error", "bus_off", "error_passive", "corrupt",
                                  "out_of_range"};

FaultKind KindFrom(const std::string& s, const std::string& where) {
  for (int i = 0; i < 8; ++i)
    if (s == kKinds[i]) return static_cast<FaultKind>(i);
  throw core::ConfigError(where + ": unknown fault kind '" + s +
                          "' (one of: drop, delay, silent, driver_error, bus_off, error_passive, corrupt, "
                          "out_of_range)");
}

Direction DirFrom(const std::string& s, const std::string& where) {
  if (s == "both") return Direction::kBoth;
  if (s == "rx") return Direction::kRx;
  if (s == "tx") return Direction::kTx;
  throw core::ConfigError(where + ": direction '" + s + "' is not one of: rx, tx, both");
}
CorruptMode ModeFrom(const std::string& s, const std::string& where) {
  if (s == "node") return CorruptMode::kNode;
  if (s == "length") return CorruptMode::kLength;
  if (s == "random") return CorruptMode::kRandom;
  throw core::ConfigError(where + ": mode '" + s + "' is not one of: node, length, random");
}
Field FieldFrom(const std::string& s, const std::string& where) {
  if (s == "position") return Field::kPosition;
  if (s == "velocity") return Field::kVelocity;
  if (s == "torque") return Field::kTorque;
  throw core::ConfigError(where + ": field '" + s + "' is not one of: position, velocity, torque");
}

double Number(const std::string& s, const std::string& where, double min, double max) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v) || v < min || v > max) {
    std::ostringstream os;
    os << where << ": '" << s << "' must be a number in [" << min << ", " << max << "]";
    throw core::ConfigError(os.str());
  }
  return v;
}

void CheckSpec(const FaultSpec& f, const std::string& where) {
  if (!(f.fraction > 0.0 && f.fraction <= 1.0)) throw core::ConfigError(where + ": fraction must be in (0, 1]");
  if (f.cycles < 1 || f.cycles > 1000) throw core::ConfigError(where + ": cycles must be in [1, 1000]");
  if (f.kind == FaultKind::kDriverError && f.flags == 0) throw core::ConfigError(where + ": flags must not be 0");
  if (f.target.empty()) throw core::ConfigError(where + ": the target (joint or bus) is missing");
}

}  // namespace

const char* ToString(FaultKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < 8 ? kKinds[i] : "unknown";
}

std::vector<FaultSpec> ParseFaultFlags(const std::string& all) {
  std::vector<FaultSpec> out;
  std::stringstream ss(all);
  std::string spec;
  while (std::getline(ss, spec, ';')) {
    if (spec.empty()) continue;
    const std::string where = "--fault '" + spec + "'";
    FaultSpec f;
    const auto colon = spec.find(':');
    const auto at = spec.find('@');
    if (colon == std::string::npos || at == std::string::npos || at < colon)
      throw core::ConfigError(where + ": expected KIND:TARGET@START_S[+DURATION_S][,key=value...]");
    f.kind = KindFrom(spec.substr(0, colon), where);
    f.target = spec.substr(colon + 1, at - colon - 1);
    std::string rest = spec.substr(at + 1);
    std::string timing = rest.substr(0, rest.find(','));
    const auto plus = timing.find('+');
    f.start_s = Number(timing.substr(0, plus), where + " start", 0.0, 1e6);
    if (plus != std::string::npos) f.duration_s = Number(timing.substr(plus + 1), where + " duration", 0.0, 1e6);
    std::size_t pos = rest.find(',');
    while (pos != std::string::npos) {
      const std::size_t next = rest.find(',', pos + 1);
      const std::string kv = rest.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw core::ConfigError(where + ": '" + kv + "' is not key=value");
      const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
      if (k == "fraction") f.fraction = Number(v, where + " fraction", 0.0, 1.0);
      else if (k == "dir") f.direction = DirFrom(v, where);
      else if (k == "cycles") f.cycles = static_cast<int>(Number(v, where + " cycles", 1, 1000));
      else if (k == "flags") f.flags = static_cast<std::uint8_t>(std::stoul(v, nullptr, 0) & 0xFFU);
      else if (k == "mode") f.mode = ModeFrom(v, where);
      else if (k == "field") f.field = FieldFrom(v, where);
      else throw core::ConfigError(where + ": unknown key '" + k + "' (fraction, dir, cycles, flags, mode, field)");
      pos = next;
    }
    CheckSpec(f, where);
    out.push_back(f);
  }
  return out;
}

std::vector<FaultSpec> ParseFaultYaml(const std::string& yaml, const std::string& origin) {
  config::YamlMap root = config::YamlMap::LoadString(yaml, origin);
  std::vector<FaultSpec> out;
  for (config::YamlMap& m : root.Maps("faults", true)) {
    FaultSpec f;
    f.kind = KindFrom(m.String("kind"), m.Where("kind"));
    f.target = m.String("target");
    f.start_s = m.Double("start_s", 0.0, 1e6, "s");
    f.duration_s = m.Double("duration_s", 0.0, 1e6, "s", std::numeric_limits<double>::infinity());
    f.fraction = m.Double("fraction", 1e-9, 1.0, "", 1.0);
    f.direction = DirFrom(m.Choice("direction", {"both", "rx", "tx"}, std::string("both")), m.Where("direction"));
    f.cycles = m.Int("cycles", 1, 1000, 5);
    f.flags = static_cast<std::uint8_t>(m.Int("flags", 1, 255, 0x02));
    f.mode = ModeFrom(m.Choice("mode", {"node", "length", "random"}, std::string("node")), m.Where("mode"));
    f.field = FieldFrom(m.Choice("field", {"position", "velocity", "torque"}, std::string("position")),
                        m.Where("field"));
    m.Finish();
    CheckSpec(f, m.Where("target"));
    out.push_back(f);
  }
  root.Finish();
  return out;
}

std::vector<FaultSpec> LoadFaultFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::ConfigError("--faults: cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseFaultYaml(ss.str(), path);
}

void ResolveFaults(const hal::socketcan::Topology& t, double step_s, std::vector<FaultSpec>* faults) {
  for (FaultSpec& f : *faults) {
    const std::string where = std::string("fault ") + ToString(f.kind) + ":" + f.target;
    f.bus = hal::socketcan::FindBus(t, f.target);
    f.actuated = -1;
    if (f.bus < 0) {
      for (std::size_t b = 0; b < t.buses.size(); ++b)
        for (const auto& j : t.buses[b].joints)
          if (j.name == f.target) {
            f.bus = static_cast<int>(b);
            f.actuated = j.actuated;
          }
      if (f.bus < 0) throw core::ConfigError(where + ": '" + f.target + "' is neither a bus nor a joint of the topology");
    }
    const bool bus_kind = f.kind == FaultKind::kBusOff || f.kind == FaultKind::kErrorPassive;
    const bool joint_kind = !bus_kind && f.kind != FaultKind::kDrop;
    if (bus_kind && f.actuated >= 0) throw core::ConfigError(where + ": this fault needs a bus interface as target");
    if (joint_kind && f.actuated < 0) throw core::ConfigError(where + ": this fault needs a joint name as target");
    // Steps are counted from 1 (the first command set); a fault starting at t is active from the step ending at t.
    f.start_step = static_cast<std::int64_t>(std::llround(f.start_s / step_s));
    if (f.start_step < 1) f.start_step = 1;
    if (std::isfinite(f.duration_s)) f.end_step = f.start_step + static_cast<std::int64_t>(std::llround(f.duration_s / step_s));
  }
}

}  // namespace strider::busim
