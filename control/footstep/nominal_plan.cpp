// SPDX-License-Identifier: MIT
// Nominal straight-line contact sequence with the MPC's gait timing (paper Fig. 4).
#include "control/footstep/nominal_plan.hpp"

#include <cmath>
#include <limits>

namespace strider::footstep {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

core::Status ValidateNominalParams(const NominalParams& p) noexcept {
  if (!Finite(p.start_x_m) || !Finite(p.start_y_m) || !Finite(p.start_yaw_rad) || !Finite(p.ground_z_m) ||
      !Finite(p.step_length_m) || !Finite(p.step_width_m) || !Finite(p.step_time_s) ||
      !Finite(p.double_stance_s) || !Finite(p.start_s) || !Finite(p.swing_height_m))
    return core::Status::kInvalidInput;
  if (p.steps < 0) return core::Status::kInvalidInput;
  if (p.steps + 2 > core::kMaxContacts) return core::Status::kCapacityExceeded;
  if (std::abs(p.step_length_m) > 1.0) return core::Status::kInvalidInput;
  if (!(p.step_width_m > 0.0) || p.step_width_m > 1.0) return core::Status::kInvalidInput;
  if (!(p.step_time_s > 0.0)) return core::Status::kInvalidInput;
  if (p.double_stance_s < 0.0 || !(p.double_stance_s < p.step_time_s)) return core::Status::kInvalidInput;
  if (p.swing_height_m < 0.0) return core::Status::kInvalidInput;
  return core::Status::kOk;
}

core::Status GenerateNominalPlan(const NominalParams& p, core::ContactPlan* out) noexcept {
  if (out == nullptr) return core::Status::kInvalidInput;
  const core::Status st = ValidateNominalParams(p);
  if (st != core::Status::kOk) return st;

  const double c = std::cos(p.start_yaw_rad);
  const double s = std::sin(p.start_yaw_rad);
  const double inf = std::numeric_limits<double>::infinity();
  const double T = p.step_time_s;
  const int n = p.steps + 2;

  // Contact index i: 0 = initial left, 1 = initial right, i >= 2 is footstep k = i - 1.
  for (int i = 0; i < n; ++i) {
    const int k = i < 2 ? 0 : i - 1;
    const std::uint8_t foot = (i < 2) ? static_cast<std::uint8_t>(i)
                                      : static_cast<std::uint8_t>(k % 2 == 1 ? core::kLeft : core::kRight);
    const double along = p.step_length_m * static_cast<double>(k);
    const double across = (foot == core::kLeft ? 0.5 : -0.5) * p.step_width_m;
    core::Contact& ct = out->contact[static_cast<std::size_t>(i)];
    ct.foot = foot;
    ct.p_WS = core::Vec3(p.start_x_m + c * along - s * across, p.start_y_m + s * along + c * across, p.ground_z_m);
    ct.yaw = p.start_yaw_rad;
    ct.t_touchdown = (i < 2) ? -inf : p.start_s + static_cast<double>(k) * T;
    // The foot swings again in step k + 2 (initial left: step 1, initial right: step 2), after its double stance.
    const int next_swing_step = (i < 2) ? i + 1 : k + 2;
    ct.t_liftoff = (i + 2 < n) ? p.start_s + static_cast<double>(next_swing_step - 1) * T + p.double_stance_s : inf;
  }
  // Unused slots are reset so that stale data never looks like a contact.
  for (int i = n; i < core::kMaxContacts; ++i) out->contact[static_cast<std::size_t>(i)] = core::Contact{};
  out->count = n;
  out->swing_height = p.swing_height_m;
  return core::Status::kOk;
}

double HeadingToGoal(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                     double fallback_yaw_rad) noexcept {
  const double dx = goal_x_m - start_x_m;
  const double dy = goal_y_m - start_y_m;
  if (!(std::hypot(dx, dy) > 1e-9)) return fallback_yaw_rad;
  return std::atan2(dy, dx);
}

int StepsToGoal(double distance_m, double step_length_m) noexcept {
  if (!Finite(distance_m) || !Finite(step_length_m) || !(distance_m > 0.0) || !(step_length_m > 0.0)) return -1;
  const double steps = std::ceil(distance_m / step_length_m + 0.5 - 1e-12);
  if (steps > static_cast<double>(core::kMaxContacts)) return core::kMaxContacts;
  return static_cast<int>(steps);
}

}  // namespace strider::footstep
