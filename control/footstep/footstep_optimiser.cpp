// SPDX-License-Identifier: MIT
// Config validation and the explicit instantiations of the footstep optimiser.
#include "control/footstep/footstep_optimiser.hpp"

#include <cmath>

namespace strider::footstep {
namespace {

bool Pos(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNeg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

bool ValidateConfig(const FootstepConfig& c) noexcept {
  if (!std::isfinite(c.rd_x_min_m) || !std::isfinite(c.rd_x_max_m)) return false;
  if (!NonNeg(c.rd_y_min_m) || !Pos(c.rd_y_max_m)) return false;
  if (!NonNeg(c.rd_margin_m)) return false;
  // The margin-shrunk intervals must stay non-empty.
  if (!(c.rd_x_max_m - c.rd_x_min_m > 2.0 * c.rd_margin_m)) return false;
  if (!(c.rd_y_max_m - c.rd_y_min_m > 2.0 * c.rd_margin_m)) return false;
  if (!Pos(c.rd_sharpness_per_m) || c.rd_sharpness_per_m > 1000.0 || !Pos(c.rd_sigma_m)) return false;
  if (!NonNeg(c.d_th_m) || !NonNeg(c.collision_margin_m) || !Pos(c.collision_sigma_m)) return false;
  if (!Pos(c.prior_sigma_along_m) || !Pos(c.prior_sigma_across_m)) return false;
  const BodyModel& b = c.body;
  if (!NonNeg(b.foot_half_length_m) || !NonNeg(b.foot_radius_m) || !NonNeg(b.swing_radius_m) ||
      !NonNeg(b.leg_height_m) || !NonNeg(b.body_radius_m) || !NonNeg(b.upper_radius_m) ||
      !NonNeg(b.upper_z_lo_m) || !(b.upper_z_hi_m >= b.upper_z_lo_m) || !std::isfinite(b.upper_z_hi_m))
    return false;
  if (!NonNeg(c.prediction_horizon_s) || !NonNeg(c.freeze_margin_s)) return false;
  if (c.max_iterations < 1 || c.max_iterations > 1000) return false;
  if (!NonNeg(c.function_tolerance) || !NonNeg(c.gradient_tolerance) || !NonNeg(c.parameter_tolerance)) return false;
  if (!Pos(c.initial_trust_radius)) return false;
  if (!NonNeg(c.lookahead_m)) return false;
  if (c.max_inner_iterations < 1 || c.max_inner_iterations > 100) return false;
  return true;
}

template class FootstepOptimiser<16, 8>;
template class FootstepOptimiser<core::kMaxContacts, core::kMaxObstacles>;

}  // namespace strider::footstep
