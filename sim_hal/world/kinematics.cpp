// SPDX-License-Identifier: MIT
// Forward kinematics over a RobotDescription (parent-before-child order of the joint table).
#include "sim_hal/world/kinematics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::sim {

using core::Mat3;
using core::Vec3;

void ComputeLinkStates(const core::RobotDescription& desc, const core::ConfigVector& q, const core::VelocityVector& v,
                       LinkStates* out) noexcept {
  LinkStates& s = *out;
  // Base: quaternion stored (x y z w); v_B, w_B are expressed in B.
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  s[0].X_WL.R = quat.toRotationMatrix();
  s[0].X_WL.p = q.head<3>();
  s[0].v_W = s[0].X_WL.R * v.segment<3>(0);
  s[0].w_W = s[0].X_WL.R * v.segment<3>(3);
  for (int j = 0; j < core::kNumJoints; ++j) {
    const auto& jd = desc.joints[static_cast<std::size_t>(j)];
    const LinkState& parent = s[static_cast<std::size_t>(jd.parent_body)];
    LinkState& child = s[static_cast<std::size_t>(j + 1)];
    const core::Transform X_WJ = parent.X_WL * jd.X_PJ;
    const double qj = q[7 + j];
    child.X_WL.R = X_WJ.R * Eigen::AngleAxisd(qj, jd.axis).toRotationMatrix();
    child.X_WL.p = X_WJ.p;
    // A revolute joint adds its rate about the world axis; the child's origin is on the joint axis.
    child.w_W = parent.w_W + X_WJ.R * jd.axis * v[6 + j];
    child.v_W = parent.v_W + parent.w_W.cross(child.X_WL.p - parent.X_WL.p);
  }
}

std::array<int, core::kNumFeet> FindFootBoxes(const core::RobotDescription& desc) noexcept {
  constexpr std::array<core::JointId, core::kNumFeet> kFootJoint = {core::JointId::kLAnkleIe, core::JointId::kRAnkleIe};
  std::array<int, core::kNumFeet> out = {-1, -1};
  for (int f = 0; f < core::kNumFeet; ++f) {
    const int body = core::JointIndex(kFootJoint[static_cast<std::size_t>(f)]) + 1;
    for (int c = 0; c < desc.num_collisions; ++c) {
      const auto& col = desc.collisions[static_cast<std::size_t>(c)];
      if (col.body == body && col.type == core::ShapeType::kBox) {
        out[static_cast<std::size_t>(f)] = c;
        break;
      }
    }
  }
  return out;
}

core::ConfigVector PlaceOnGround(const core::RobotDescription& desc, const core::JointVector& joints, double x,
                                 double y) noexcept {
  core::ConfigVector q = core::ConfigVector::Zero();
  q[6] = 1.0;
  q.segment<core::kNumJoints>(7) = joints;
  for (int k = 0; k < 2; ++k)
    q[7 + core::kKneeJp[static_cast<std::size_t>(k)]] = joints[core::kKneeJd[static_cast<std::size_t>(k)]];
  LinkStates s;
  ComputeLinkStates(desc, q, core::VelocityVector::Zero(), &s);
  const auto feet = FindFootBoxes(desc);
  double zmin = std::numeric_limits<double>::infinity();
  for (const int c : feet) {
    if (c < 0) continue;
    const auto& col = desc.collisions[static_cast<std::size_t>(c)];
    const core::Transform X_WG = s[static_cast<std::size_t>(col.body)].X_WL * col.X_BG;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p_G(((corner & 1) ? 0.5 : -0.5) * col.size.x(), ((corner & 2) ? 0.5 : -0.5) * col.size.y(),
                     ((corner & 4) ? 0.5 : -0.5) * col.size.z());
      zmin = std::min(zmin, (X_WG * p_G).z());
    }
  }
  q[0] = x;
  q[1] = y;
  q[2] = std::isfinite(zmin) && feet[0] >= 0 && feet[1] >= 0 ? -zmin : 1.0;
  return q;
}

core::JointVector NominalStanceJoints() noexcept {
  using core::JointId;
  using core::JointIndex;
  core::JointVector j = core::JointVector::Zero();
  for (const auto [hip, jp, jd, ankle] :
       {std::array<JointId, 4>{JointId::kLHipFe, JointId::kLKneeFeJp, JointId::kLKneeFeJd, JointId::kLAnkleFe},
        std::array<JointId, 4>{JointId::kRHipFe, JointId::kRKneeFeJp, JointId::kRKneeFeJd, JointId::kRAnkleFe}}) {
    j[JointIndex(hip)] = -0.565;
    j[JointIndex(jp)] = 0.565;
    j[JointIndex(jd)] = 0.565;
    j[JointIndex(ankle)] = -0.565;
  }
  j[JointIndex(JointId::kLShoulderAa)] = 0.523;
  j[JointIndex(JointId::kRShoulderAa)] = -0.523;
  j[JointIndex(JointId::kLElbowFe)] = -1.57;
  j[JointIndex(JointId::kRElbowFe)] = -1.57;
  return j;
}

}  // namespace strider::sim
