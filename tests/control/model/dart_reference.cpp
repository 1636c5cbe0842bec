// SPDX-License-Identifier: MIT
// DartReference: the only translation unit that includes DART.
#include "tests/control/model/dart_reference.hpp"

#include <array>
#include <dart/dart.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#include <stdexcept>

namespace strider::model::test {

struct DartReference::Impl {
  dart::dynamics::SkeletonPtr skel;
  std::array<Eigen::Index, core::kNv> dof{};  // DART dof index of each of our velocity coordinates
  std::size_t root_pos = 0;                   // first dof of the FreeJoint
  Eigen::VectorXd accelerations;              // last accelerations set (DART order)

  Eigen::VectorXd ToDart(const core::VelocityVector& x) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(skel->getNumDofs()));
    for (int i = 0; i < core::kNv; ++i) out(dof[static_cast<std::size_t>(i)]) = x(i);
    return out;
  }
  core::VelocityVector FromDart(const Eigen::VectorXd& x) const {
    core::VelocityVector out;
    for (int i = 0; i < core::kNv; ++i) out(i) = x(dof[static_cast<std::size_t>(i)]);
    return out;
  }
  dart::dynamics::BodyNode* Body(std::string_view link) const {
    auto* bn = skel->getBodyNode(std::string(link));
    if (bn == nullptr) throw std::runtime_error("DART skeleton has no body '" + std::string(link) + "'");
    return bn;
  }
  // Columns of a DART Jacobian (any row count) in our order.
  template <typename Dst, typename Src>
  void MapColumns(const Src& src, Dst* dst) const {
    for (int i = 0; i < core::kNv; ++i) dst->col(i) = src.col(dof[static_cast<std::size_t>(i)]);
  }
};

DartReference::DartReference(const std::string& urdf_path) : impl_(std::make_unique<Impl>()) {
  dart::utils::DartLoader loader;
  impl_->skel = loader.parseSkeleton(dart::common::Uri::createFromPath(urdf_path));
  if (!impl_->skel) throw std::runtime_error("DART could not load '" + urdf_path + "'");
  auto& skel = impl_->skel;
  skel->setGravity(Eigen::Vector3d(0.0, 0.0, -kGravity));
  auto* root = skel->getRootJoint();
  if (dynamic_cast<dart::dynamics::FreeJoint*>(root) == nullptr)
    throw std::runtime_error("DART root joint is not a FreeJoint but " + root->getType());
  impl_->root_pos = root->getIndexInSkeleton(0);
  const auto r = static_cast<Eigen::Index>(impl_->root_pos);
  for (int k = 0; k < 3; ++k) {
    impl_->dof[static_cast<std::size_t>(k)] = r + 3 + k;  // v_B <- DART translation rates
    impl_->dof[static_cast<std::size_t>(3 + k)] = r + k;  // w_B <- DART rotation rates
  }
  for (int j = 0; j < core::kNumJoints; ++j) {
    const std::string name(core::kJointNames[static_cast<std::size_t>(j)]);
    auto* joint = skel->getJoint(name);
    if (joint == nullptr || joint->getNumDofs() != 1)
      throw std::runtime_error("DART skeleton has no 1-dof joint '" + name + "'");
    impl_->dof[static_cast<std::size_t>(core::kNumBaseDofs + j)] =
        static_cast<Eigen::Index>(joint->getIndexInSkeleton(0));
  }
  if (skel->getNumDofs() != static_cast<std::size_t>(core::kNv))
    throw std::runtime_error("DART skeleton has " + std::to_string(skel->getNumDofs()) + " dofs");
  impl_->accelerations = Eigen::VectorXd::Zero(core::kNv);
}

DartReference::~DartReference() = default;

Eigen::VectorXd DartReference::DartPositions(const core::ConfigVector& q) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = core::Quat(q(6), q(3), q(4), q(5)).normalized().toRotationMatrix();
  X.translation() = q.head<3>();
  Eigen::VectorXd pos = Eigen::VectorXd::Zero(core::kNv);
  pos.segment<6>(static_cast<Eigen::Index>(impl_->root_pos)) = dart::dynamics::FreeJoint::convertToPositions(X);
  for (int j = 0; j < core::kNumJoints; ++j)
    pos(impl_->dof[static_cast<std::size_t>(core::kNumBaseDofs + j)]) = q(7 + j);
  return pos;
}

void DartReference::SetState(const core::ConfigVector& q, const core::VelocityVector& v,
                             const core::VelocityVector& a) {
  impl_->skel->setPositions(DartPositions(q));
  impl_->skel->setVelocities(impl_->ToDart(v));
  impl_->accelerations = impl_->ToDart(a);
  impl_->skel->setAccelerations(impl_->accelerations);
}

MatrixNv DartReference::MassMatrix() const {
  const Eigen::MatrixXd& Md = impl_->skel->getMassMatrix();
  MatrixNv M;
  for (int r = 0; r < core::kNv; ++r)
    for (int c = 0; c < core::kNv; ++c)
      M(r, c) = Md(impl_->dof[static_cast<std::size_t>(r)], impl_->dof[static_cast<std::size_t>(c)]);
  return M;
}

core::VelocityVector DartReference::CoriolisAndGravity() const {
  return impl_->FromDart(impl_->skel->getCoriolisAndGravityForces());
}

core::VelocityVector DartReference::Gravity() const { return impl_->FromDart(impl_->skel->getGravityForces()); }

core::VelocityVector DartReference::InverseDynamics() {
  impl_->skel->computeInverseDynamics(false, false, false);
  return impl_->FromDart(impl_->skel->getForces());
}

core::Transform DartReference::LinkPose(std::string_view link) const {
  const Eigen::Isometry3d X = impl_->Body(link)->getWorldTransform();
  return core::Transform{X.linear(), X.translation()};
}

Matrix6xNv DartReference::PointJacobian(std::string_view link, const Vec3& p_LP) const {
  const dart::math::Jacobian Jd = impl_->skel->getWorldJacobian(impl_->Body(link), p_LP);  // [angular; linear]
  Eigen::MatrixXd swapped(6, Jd.cols());
  swapped.topRows<3>() = Jd.bottomRows<3>();
  swapped.bottomRows<3>() = Jd.topRows<3>();
  Matrix6xNv J;
  impl_->MapColumns(swapped, &J);
  return J;
}

Vec6 DartReference::PointVelocity(std::string_view link, const Vec3& p_LP) const {
  const auto* bn = impl_->Body(link);
  Vec6 out;
  out.head<3>() = bn->getLinearVelocity(p_LP, dart::dynamics::Frame::World(), dart::dynamics::Frame::World());
  out.tail<3>() = bn->getAngularVelocity(dart::dynamics::Frame::World(), dart::dynamics::Frame::World());
  return out;
}

Vec6 DartReference::PointBias(std::string_view link, const Vec3& p_LP) {
  impl_->skel->setAccelerations(Eigen::VectorXd::Zero(core::kNv));
  const auto* bn = impl_->Body(link);
  Vec6 out;
  out.head<3>() = bn->getLinearAcceleration(p_LP, dart::dynamics::Frame::World(), dart::dynamics::Frame::World());
  out.tail<3>() = bn->getAngularAcceleration(dart::dynamics::Frame::World(), dart::dynamics::Frame::World());
  impl_->skel->setAccelerations(impl_->accelerations);
  return out;
}

double DartReference::TotalMass() const { return impl_->skel->getMass(); }

Vec3 DartReference::Com() const { return impl_->skel->getCOM(); }

Vec3 DartReference::ComVelocity() const { return impl_->skel->getCOMLinearVelocity(); }

Matrix3xNv DartReference::ComJacobian() const {
  const dart::math::LinearJacobian Jd = impl_->skel->getCOMLinearJacobian();
  Matrix3xNv J;
  impl_->MapColumns(Jd, &J);
  return J;
}

Vec3 DartReference::ComBias() {
  impl_->skel->setAccelerations(Eigen::VectorXd::Zero(core::kNv));
  const Vec3 out = impl_->skel->getCOMLinearAcceleration();
  impl_->skel->setAccelerations(impl_->accelerations);
  return out;
}

const Eigen::MatrixXd& DartReference::SetPositionsAndGetMassMatrix(const Eigen::VectorXd& positions) {
  impl_->skel->setPositions(positions);
  return impl_->skel->getMassMatrix();
}

int DartReference::num_dofs() const { return static_cast<int>(impl_->skel->getNumDofs()); }
int DartReference::num_bodies() const { return static_cast<int>(impl_->skel->getNumBodyNodes()); }

}  // namespace strider::model::test
