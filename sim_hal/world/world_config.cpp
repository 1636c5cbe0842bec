// SPDX-License-Identifier: MIT
// Validation of WorldConfig: every field is checked before any ODE object exists.
#include "sim_hal/world/world_config.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "control/core/status.hpp"

namespace strider::sim {
namespace {

[[noreturn]] void Fail(const std::string& field, double value, const std::string& range) {
  std::ostringstream os;
  os.precision(17);
  os << "world config: " << field << " = " << value << " is out of range; allowed: " << range;
  throw core::ConfigError(os.str());
}

void CheckRange(const std::string& field, double value, double lo, double hi, bool lo_open, const char* unit) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    std::ostringstream range;
    range.precision(17);
    range << (lo_open ? "(" : "[") << lo << ", " << hi << "] " << unit;
    Fail(field, value, range.str());
  }
}

void CheckFinite(const std::string& field, const core::Vec3& v, const char* unit) {
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v[i])) Fail(field + "." + kAxis[i], v[i], std::string("finite ") + unit);
}

}  // namespace

void ValidateConfig(const WorldConfig& c) {
  CheckRange("step_s", c.step_s, 1e-4, 1e-2, false, "s");
  const double step_ns = c.step_s * 1e9;
  if (std::fabs(step_ns - std::round(step_ns)) > 1e-6)
    Fail("step_s", c.step_s, "a whole number of nanoseconds in [1e-4, 1e-2] s");
  if (c.substeps < 1 || c.substeps > 100) Fail("substeps", c.substeps, "integer in [1, 100]");
  CheckFinite("gravity_W", c.gravity_W, "m/s^2");
  if (c.stepper != Stepper::kWorldStep && c.stepper != Stepper::kQuickStep)
    Fail("stepper", static_cast<double>(c.stepper), "0 (kWorldStep) or 1 (kQuickStep)");
  if (c.quickstep_iterations < 1 || c.quickstep_iterations > 1000)
    Fail("quickstep_iterations", c.quickstep_iterations, "integer in [1, 1000]");
  CheckRange("world_erp", c.world_erp, 0.0, 1.0, true, "");
  CheckRange("world_cfm", c.world_cfm, 0.0, 1e-3, false, "");
  CheckRange("ground_mu", c.ground_mu, 0.0, 10.0, false, "");
  CheckRange("contact_stiffness", c.contact_stiffness, 0.0, 1e9, true, "N/m");
  CheckRange("contact_damping", c.contact_damping, 0.0, 1e7, false, "N s/m");
  if (c.max_contacts_per_pair < 1 || c.max_contacts_per_pair > 8)
    Fail("max_contacts_per_pair", c.max_contacts_per_pair, "integer in [1, 8]");
  CheckRange("knee_erp", c.knee_erp, 0.0, 1.0, true, "");
  CheckRange("knee_cfm", c.knee_cfm, 0.0, 1e-3, false, "");

  CheckRange("imu.gyro_noise_std", c.imu.gyro_noise_std, 0.0, 10.0, false, "rad/s");
  CheckRange("imu.gyro_bias_std", c.imu.gyro_bias_std, 0.0, 10.0, false, "rad/s");
  CheckRange("imu.accel_noise_std", c.imu.accel_noise_std, 0.0, 100.0, false, "m/s^2");
  CheckRange("imu.accel_bias_std", c.imu.accel_bias_std, 0.0, 100.0, false, "m/s^2");
  CheckRange("imu.orientation_noise_std", c.imu.orientation_noise_std, 0.0, 1.0, false, "rad");

  if (c.num_pushes < 0 || c.num_pushes > kMaxPushes)
    Fail("num_pushes", c.num_pushes, "integer in [0, " + std::to_string(kMaxPushes) + "]");
  for (int i = 0; i < c.num_pushes; ++i) {
    const auto& p = c.pushes[static_cast<std::size_t>(i)];
    const std::string f = "pushes[" + std::to_string(i) + "]";
    CheckRange(f + ".t_start_s", p.t_start_s, 0.0, 1e6, false, "s");
    CheckRange(f + ".duration_s", p.duration_s, 0.0, 1e6, true, "s");
    CheckFinite(f + ".force_W", p.force_W, "N");
  }

  if (c.num_obstacles < 0 || c.num_obstacles > core::kMaxObstacles)
    Fail("num_obstacles", c.num_obstacles, "integer in [0, " + std::to_string(core::kMaxObstacles) + "]");
  for (int i = 0; i < c.num_obstacles; ++i) {
    const auto& o = c.obstacles[static_cast<std::size_t>(i)];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    switch (o.shape) {
      case core::ShapeType::kSphere:
        CheckRange(f + ".size.x (sphere radius)", o.size.x(), 0.0, 100.0, true, "m");
        break;
      case core::ShapeType::kCylinder:
        CheckRange(f + ".size.x (cylinder radius)", o.size.x(), 0.0, 100.0, true, "m");
        CheckRange(f + ".size.y (cylinder height)", o.size.y(), 0.0, 100.0, true, "m");
        break;
      case core::ShapeType::kBox:
        CheckRange(f + ".size.x (box half extent)", o.size.x(), 0.0, 100.0, true, "m");
        CheckRange(f + ".size.y (box half extent)", o.size.y(), 0.0, 100.0, true, "m");
        CheckRange(f + ".size.z (box half extent)", o.size.z(), 0.0, 100.0, true, "m");
        break;
      default:
        Fail(f + ".shape", static_cast<double>(o.shape), "0 (sphere), 1 (vertical cylinder) or 2 (axis-aligned box)");
    }
    CheckFinite(f + ".start_W", o.start_W, "m");
    CheckFinite(f + ".stop_W", o.stop_W, "m");
    CheckRange(f + ".move_start_s", o.move_start_s, 0.0, 1e6, false, "s");
    CheckRange(f + ".move_duration_s", o.move_duration_s, 0.0, 1e6, false, "s");
  }
}

}  // namespace strider::sim
