// SPDX-License-Identifier: MIT
#include "control/locomotion/standing_configuration.hpp"

#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"

namespace strider::locomotion {

core::ConfigVector NominalStandingConfiguration(const model::RobotModel& model, const core::ActuatedVector& posture) {
  const int left = model.FrameIndex("l_foot_contact"), right = model.FrameIndex("r_foot_contact");
  if (!model.initialised() || left < 0 || right < 0)
    throw core::ConfigError("robot model: needs to be initialised, with frames l_foot_contact and r_foot_contact");
  model::ReducedConfigVector qr = model::ReducedConfigVector::Zero();
  qr(6) = 1.0;  // identity base orientation (x y z w)
  qr.tail<core::kNumActuated>() = posture;
  core::ConfigVector q = model::ExpandConfiguration(qr);
  model::RobotData data(model);
  (void)data.Update(q);
  const core::Vec3 mid = 0.5 * (data.FramePose(left).p + data.FramePose(right).p);
  q.head<3>() = -mid;
  return q;
}

}  // namespace strider::locomotion
