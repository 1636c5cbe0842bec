// SPDX-License-Identifier: MIT
#include "firmware/loaders/scenario.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "control/core/status.hpp"
#include "firmware/loaders/data_dir.hpp"
#include "firmware/loaders/yaml_fields.hpp"

namespace strider::firmware {
namespace {

using config::YamlMap;

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// One `commands:` entry. @throws core::ConfigError naming commands[i].key and the allowed range.
hal::ScriptStep ReadCommand(YamlMap& m, double duration_s, double previous_at_s) {
  using K = core::OperatorCommandKind;
  const hal::OperatorLimits lim;
  hal::ScriptStep step;
  step.at_s = m.Double("at_s", 0.0, duration_s, "s");
  if (step.at_s < previous_at_s)
    m.Fail("at_s", "= " + Num(step.at_s) + " must not be before the previous command's (" + Num(previous_at_s) +
                       " s): the list is in time order");
  static const char* const kKinds[] = {"goal", "velocity", "stop", "stand", "estop", "link"};
  std::string kind;
  for (const char* k : kKinds) {
    if (!m.Has(k)) continue;
    if (!kind.empty())
      m.Fail(k, "and '" + kind + "' both given: each command has exactly one of goal, velocity, stop, stand, "
                "estop, link");
    kind = k;
  }
  if (kind.empty())
    m.Fail("at_s", "has no command: give exactly one of goal: [x, y, yaw], velocity: [vx, vy, wz], stop: true, "
                   "stand: true, estop: true, link: lost|restored");
  core::OperatorCommand& c = step.command;
  // Each component with its own bound, named.
  const auto component = [&m](const char* key, const char* name, double v, double bound, const char* unit) {
    if (!(std::fabs(v) <= bound))
      m.Fail(key, std::string("component ") + name + " must be in [" + Num(-bound) + ", " + Num(bound) + "] " +
                      unit + " (got " + Num(v) + ")");
  };
  if (kind == "goal") {
    const std::vector<double> g = m.Doubles("goal", 3, -1e9, 1e9, "");
    component("goal", "x", g[0], lim.goal_range_m, "m");
    component("goal", "y", g[1], lim.goal_range_m, "m");
    component("goal", "yaw", g[2], M_PI, "rad");
    c.kind = K::kWalkToGoal;
    c.goal_x_m = g[0];
    c.goal_y_m = g[1];
    c.goal_yaw_rad = g[2];
  } else if (kind == "velocity") {
    const std::vector<double> v = m.Doubles("velocity", 3, -1e9, 1e9, "");
    component("velocity", "vx", v[0], lim.max_vx_mps, "m/s");
    component("velocity", "vy", v[1], lim.max_vy_mps, "m/s");
    component("velocity", "wz", v[2], lim.max_wz_radps, "rad/s");
    c.kind = K::kVelocity;
    c.vx_mps = v[0];
    c.vy_mps = v[1];
    c.wz_radps = v[2];
  } else if (kind == "link") {
    const std::string v = m.Choice("link", {"lost", "restored"});
    step.action = v == "lost" ? hal::ScriptStep::Action::kLinkLost : hal::ScriptStep::Action::kLinkRestored;
  } else {
    if (!m.Bool(kind))
      m.Fail(kind, "must be true (leave the entry out for no command)");
    c.kind = kind == "stop" ? K::kStop : (kind == "stand" ? K::kStand : K::kEstop);
  }
  m.Finish();
  return step;
}

Scenario Read(YamlMap& top) {
  Scenario s;
  s.name = top.String("name");
  if (s.name.empty()) throw core::ConfigError(top.Where("name") + " must not be empty");
  s.duration_s = top.Double("duration_s", 0.1, 600.0, "s");
  if (auto w = top.OptionalMap("walk")) {
    s.walk.enabled = true;
    if (w->Has("goal")) {
      // Goal form: a pose to walk to; the step count follows from the way there.
      for (const char* k : {"steps", "step_length_m", "heading_rad"})
        if (w->Has(k))
          w->Fail(k, "cannot be combined with goal (the goal form derives the steps and the heading from the goal)");
      const std::vector<double> g = w->Doubles("goal", 3, -100.0, 100.0, "");
      if (std::fabs(g[2]) > M_PI + 1e-9) w->Fail("goal", "yaw = " + std::to_string(g[2]) + " is out of range [-pi, pi] rad");
      s.walk.goal = core::Vec3(g[0], g[1], g[2]);
      s.walk.step_time_s = w->Double("step_time_s", 0.45, 2.0, "s", 0.75);
      s.walk.start_s = w->Double("start_s", 0.0, 600.0, "s", 1.0);
      s.walk.max_step_length_m = w->Double("max_step_length_m", 0.05, 0.3, "m", 0.2);
      s.walk.max_steps = w->Int("max_steps", 0, 100000, 0);
      s.walk.timeout_s = w->Double("timeout_s", 0.0, 3600.0, "s", 0.0);
      s.walk.steps = 0;
    } else {
      s.walk.steps = w->Int("steps", 1, core::kMaxContacts - 2);
      s.walk.step_length_m = w->Double("step_length_m", -0.3, 0.4, "m");
      s.walk.step_width_m = w->Double("step_width_m", 0.12, 0.45, "m");
      s.walk.step_time_s = w->Double("step_time_s", 0.45, 2.0, "s");
      s.walk.start_s = w->Double("start_s", 0.0, 600.0, "s");
      s.walk.heading_rad = w->Double("heading_rad", -3.1416, 3.1416, "rad", 0.0);
    }
    w->Finish();
    if (s.walk.start_s >= s.duration_s)
      throw core::ConfigError(w->Where("start_s") + " = " + std::to_string(s.walk.start_s) +
                              " must be before duration_s (" + std::to_string(s.duration_s) + ")");
  }
  for (auto& p : top.Maps("pushes")) {
    PushSpec push;
    push.at_s = p.Double("at_s", 0.0, s.duration_s, "s");
    push.force_n = p.Vector3("force_n", -2000.0, 2000.0, "N");
    push.duration_s = p.Double("duration_s", 0.001, 5.0, "s", 0.1);
    p.Finish();
    s.pushes.push_back(push);
  }
  const auto obstacles = top.Maps("obstacles");
  if (obstacles.size() > static_cast<std::size_t>(core::kMaxObstacles))
    throw core::ConfigError(top.Where("obstacles") + " has " + std::to_string(obstacles.size()) +
                            " entries; at most " + std::to_string(core::kMaxObstacles) + " are supported");
  for (auto o : obstacles) {
    ObstacleSpec ob;
    const std::string shape = o.Choice("shape", {"sphere", "cylinder", "box"});
    if (shape == "sphere") {
      ob.shape = core::ShapeType::kSphere;
      ob.size = core::Vec3(o.Double("radius_m", 0.01, 2.0, "m"), 0, 0);
    } else if (shape == "cylinder") {
      ob.shape = core::ShapeType::kCylinder;
      ob.size = core::Vec3(o.Double("radius_m", 0.01, 2.0, "m"), o.Double("height_m", 0.01, 3.0, "m"), 0);
    } else {
      ob.shape = core::ShapeType::kBox;
      ob.size = o.Vector3("half_extents_m", 0.01, 2.0, "m");
    }
    ob.start_xyz = o.Vector3("start_xyz", -100.0, 100.0, "m");
    ob.stop_xyz = o.Vector3("stop_xyz", -100.0, 100.0, "m", ob.start_xyz);
    ob.move_start_s = o.Double("move_start_s", 0.0, 600.0, "s", 0.0);
    ob.move_duration_s = o.Double("move_duration_s", 0.0, 600.0, "s", 0.0);
    o.Finish();
    s.obstacles.push_back(ob);
  }
  const auto commands = top.Maps("commands");
  if (commands.size() > static_cast<std::size_t>(hal::ScriptedOperatorLink::kMaxSteps))
    throw core::ConfigError(top.Where("commands") + " has " + std::to_string(commands.size()) + " entries; at most " +
                            std::to_string(hal::ScriptedOperatorLink::kMaxSteps) + " are supported");
  for (auto c : commands) s.commands.push_back(ReadCommand(c, s.duration_s, s.commands.empty() ? 0.0 : s.commands.back().at_s));
  if (!s.commands.empty()) {  // the link's own check too (the same bounds): a script it refuses never runs
    hal::ScriptedOperatorLink check;
    core::RejectReason why = core::RejectReason::kNone;
    const int bad = check.Load(s.commands.data(), static_cast<int>(s.commands.size()), hal::OperatorLimits{}, &why);
    if (bad >= 0)
      throw core::ConfigError(top.Where("commands") + "[" + std::to_string(bad) + "] refused by the operator link (" +
                              "reason " + std::to_string(static_cast<int>(why)) + ")");
  }
  if (top.Has("goal_x_m")) s.goal_x_m = top.Double("goal_x_m", -100.0, 100.0, "m");
  else top.Double("goal_x_m", -100.0, 100.0, "m", 0.0);  // marks the key as known
  if (top.Has("end_when_settled_s")) {
    s.end_when_settled_s = top.Double("end_when_settled_s", 0.5, 600.0, "s");
    if (!s.walk.enabled) top.Fail("end_when_settled_s", "needs a walk (it ends the run after the walk is over)");
    if (!s.commands.empty())
      top.Fail("end_when_settled_s", "cannot be combined with commands (an operator may send another walk)");
  } else {
    top.Double("end_when_settled_s", 0.5, 600.0, "s", 1.0);  // marks the key as known
  }
  top.Finish();
  return s;
}

}  // namespace

std::string BuiltinScenarioDir() { return config::DataDir() + "/scenarios"; }

Scenario ParseScenario(const std::string& yaml, const std::string& origin) {
  YamlMap top = YamlMap::LoadString(yaml, origin);
  Scenario s = Read(top);
  s.source = origin;
  return s;
}

Scenario LoadScenario(const std::string& name_or_path) {
  const bool is_name = name_or_path.find('/') == std::string::npos &&
                       name_or_path.find(".yaml") == std::string::npos;
  const std::string path = is_name ? BuiltinScenarioDir() + "/" + name_or_path + ".yaml" : name_or_path;
  std::ifstream in(path);
  if (!in) {
    if (is_name)
      throw core::ConfigError("--scenario: no built-in scenario '" + name_or_path +
                              "' (built-ins: stand, walk, push, obstacle; or give a file path)");
    throw core::ConfigError("--scenario: cannot open '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path);
}

std::string ScenarioToYaml(const Scenario& s) {
  std::ostringstream o;
  o << std::setprecision(17);
  auto v3 = [&o](const core::Vec3& v) { o << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  o << "name: " << s.name << "\n";
  o << "duration_s: " << s.duration_s << "\n";
  if (s.walk.enabled && s.walk.goal) {
    const core::Vec3& g = *s.walk.goal;
    o << "walk: {goal: [" << g.x() << ", " << g.y() << ", " << g.z() << "], step_time_s: " << s.walk.step_time_s
      << ", start_s: " << s.walk.start_s << ", max_step_length_m: " << s.walk.max_step_length_m
      << ", max_steps: " << s.walk.max_steps << ", timeout_s: " << s.walk.timeout_s << "}\n";
  } else if (s.walk.enabled) {
    o << "walk: {steps: " << s.walk.steps << ", step_length_m: " << s.walk.step_length_m
      << ", step_width_m: " << s.walk.step_width_m << ", step_time_s: " << s.walk.step_time_s
      << ", start_s: " << s.walk.start_s << ", heading_rad: " << s.walk.heading_rad << "}\n";
  }
  if (!s.pushes.empty()) {
    o << "pushes:\n";
    for (const auto& p : s.pushes) {
      o << "  - {at_s: " << p.at_s << ", force_n: ";
      v3(p.force_n);
      o << ", duration_s: " << p.duration_s << "}\n";
    }
  }
  if (!s.obstacles.empty()) {
    o << "obstacles:\n";
    for (const auto& ob : s.obstacles) {
      switch (ob.shape) {
        case core::ShapeType::kSphere: o << "  - {shape: sphere, radius_m: " << ob.size.x(); break;
        case core::ShapeType::kCylinder:
          o << "  - {shape: cylinder, radius_m: " << ob.size.x() << ", height_m: " << ob.size.y();
          break;
        case core::ShapeType::kBox:
          o << "  - {shape: box, half_extents_m: ";
          v3(ob.size);
          break;
      }
      o << ", start_xyz: ";
      v3(ob.start_xyz);
      o << ", stop_xyz: ";
      v3(ob.stop_xyz);
      o << ", move_start_s: " << ob.move_start_s << ", move_duration_s: " << ob.move_duration_s << "}\n";
    }
  }
  if (s.goal_x_m) o << "goal_x_m: " << *s.goal_x_m << "\n";
  if (s.end_when_settled_s) o << "end_when_settled_s: " << *s.end_when_settled_s << "\n";
  if (!s.commands.empty()) {
    o << "commands:\n";
    for (const hal::ScriptStep& st : s.commands) {
      const core::OperatorCommand& c = st.command;
      o << "  - {at_s: " << st.at_s << ", ";
      if (st.action == hal::ScriptStep::Action::kLinkLost) o << "link: lost";
      else if (st.action == hal::ScriptStep::Action::kLinkRestored) o << "link: restored";
      else if (c.kind == core::OperatorCommandKind::kWalkToGoal)
        o << "goal: [" << c.goal_x_m << ", " << c.goal_y_m << ", " << c.goal_yaw_rad << "]";
      else if (c.kind == core::OperatorCommandKind::kVelocity)
        o << "velocity: [" << c.vx_mps << ", " << c.vy_mps << ", " << c.wz_radps << "]";
      else if (c.kind == core::OperatorCommandKind::kStop) o << "stop: true";
      else if (c.kind == core::OperatorCommandKind::kStand) o << "stand: true";
      else o << "estop: true";
      o << "}\n";
    }
  }
  return o.str();
}

}  // namespace strider::firmware
