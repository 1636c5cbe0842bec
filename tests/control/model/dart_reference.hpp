// SPDX-License-Identifier: MIT
// DART 6.12 reference of the same URDF, with every quantity mapped to the model's coordinates (tests and bench).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

#include "control/core/robot_description.hpp"
#include "control/model/robot_model.hpp"

namespace strider::model::test {

/// DART skeleton loaded with dart::utils::DartLoader (FreeJoint root), gravity (0, 0, -9.81).
///
/// Coordinate map: DART's FreeJoint positions are [rotation vector, translation] and its velocities
/// [w_B; v_B] in the base frame; ours are [p_WB, quat] and [v_B; w_B]. Joint dofs are matched by joint name.
/// Velocities, accelerations and generalised forces then differ only by a permutation P (v_dart = P v), so
/// M = P^T M_dart P, h = P^T h_dart, J = J_dart P (rows reordered to [linear; angular]).
/// Keeps DART's heavy headers in one translation unit. Not real-time.
class DartReference {
 public:
  /// @throws std::runtime_error when the file does not load or the root joint is not a FreeJoint.
  explicit DartReference(const std::string& urdf_path);
  ~DartReference();
  DartReference(const DartReference&) = delete;
  DartReference& operator=(const DartReference&) = delete;

  /// Sets positions, velocities and accelerations (our coordinates).
  void SetState(const core::ConfigVector& q, const core::VelocityVector& v, const core::VelocityVector& a);

  MatrixNv MassMatrix() const;
  core::VelocityVector CoriolisAndGravity() const;
  core::VelocityVector Gravity() const;
  /// tau = M a + h for the state's a (no external, damping or spring forces).
  core::VelocityVector InverseDynamics();

  /// World pose of a link (= our frame of the same name).
  core::Transform LinkPose(std::string_view link) const;
  /// World-aligned Jacobian of the point at p_LP (link frame): rows [linear; angular], our columns.
  Matrix6xNv PointJacobian(std::string_view link, const Vec3& p_LP) const;
  /// [linear velocity of the point; angular velocity] in W.
  Vec6 PointVelocity(std::string_view link, const Vec3& p_LP) const;
  /// [classical acceleration of the point; angular acceleration] in W with zero generalised accelerations.
  Vec6 PointBias(std::string_view link, const Vec3& p_LP);

  double TotalMass() const;
  Vec3 Com() const;
  Vec3 ComVelocity() const;
  Matrix3xNv ComJacobian() const;
  /// CoM acceleration with zero generalised accelerations (gravity excluded).
  Vec3 ComBias();

  /// DART positions vector for q (for the benchmark).
  Eigen::VectorXd DartPositions(const core::ConfigVector& q) const;
  /// skeleton->setPositions(positions); return skeleton->getMassMatrix() (DART's own dof order).
  const Eigen::MatrixXd& SetPositionsAndGetMassMatrix(const Eigen::VectorXd& positions);
  int num_dofs() const;
  int num_bodies() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strider::model::test
