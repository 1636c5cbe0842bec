// SPDX-License-Identifier: MIT
#include "firmware/loaders/urdf_loader.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "control/core/status.hpp"

namespace strider::config {
namespace {

using core::ConfigError;
using core::Mat3;
using core::Transform;
using core::Vec3;

Transform ToTransform(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Transform X;
  X.R = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.p = Vec3(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::string JointList() {
  std::string s;
  for (const auto& n : core::kJointNames) {
    if (!s.empty()) s += ", ";
    s += std::string(n);
  }
  return s;
}

// Where a URDF link sits: the moving body it belongs to and its pose in that body's frame.
struct Placement {
  int body = -1;
  Transform X_BL;
};

class Loader {
 public:
  Loader(urdf::ModelInterfaceSharedPtr model, std::string origin) : model_(std::move(model)), origin_(std::move(origin)) {}

  core::RobotDescription Run() {
    CheckJoints();
    PlaceLinks();
    FillJoints();
    FillBodies();
    FillFrames();
    FillCollisions();
    return desc_;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw ConfigError(origin_ + ": " + what); }

  void CheckJoints() {
    for (int j = 0; j < core::kNumJoints; ++j) {
      const std::string name(core::kJointNames[static_cast<std::size_t>(j)]);
      const auto joint = model_->getJoint(name);
      if (!joint)
        Fail("joint '" + name + "' is missing; the compiled model needs these " + std::to_string(core::kNumJoints) +
             " revolute joints: " + JointList());
      if (joint->type != urdf::Joint::REVOLUTE)
        Fail("joint '" + name + "' must be revolute (with limits)");
      joint_index_[name] = j;
    }
    int movable = 0;
    for (const auto& [name, joint] : model_->joints_) {
      if (joint->type == urdf::Joint::FIXED) continue;
      ++movable;
      if (joint_index_.count(name) == 0)
        Fail("joint '" + name + "' is movable but not in the compiled model (expected exactly " +
             std::to_string(core::kNumJoints) + " revolute joints: " + JointList() + ")");
    }
    if (movable != core::kNumJoints)
      Fail("has " + std::to_string(movable) + " movable joints, the compiled model has " +
           std::to_string(core::kNumJoints));
  }

  // Walks the tree from the root: a revolute joint starts a new body, a fixed joint keeps the parent's body.
  void PlaceLinks() {
    const auto root = model_->getRoot();
    if (!root) Fail("has no root link");
    root_name_ = root->name;
    Place(root, Placement{0, Transform{}});
  }

  void Place(const urdf::LinkConstSharedPtr& link, const Placement& here) {
    placement_[link->name] = here;
    for (const auto& child : link->child_links) {
      const auto& joint = child->parent_joint;
      const Transform X_PJ = here.X_BL * ToTransform(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        Place(child, Placement{here.body, X_PJ});
      } else {
        const int j = joint_index_.at(joint->name);
        if (here.body >= j + 1)
          Fail("joint '" + joint->name + "' hangs from link '" + link->name +
               "', which is moved by a joint that comes later in the compiled joint order");
        parent_body_[j] = here.body;
        X_PJ_[j] = X_PJ;
        Place(child, Placement{j + 1, Transform{}});
      }
    }
  }

  void FillJoints() {
    for (int j = 0; j < core::kNumJoints; ++j) {
      const auto& name = core::kJointNames[static_cast<std::size_t>(j)];
      const auto joint = model_->getJoint(std::string(name));
      auto& d = desc_.joints[static_cast<std::size_t>(j)];
      d.name.Set(name);
      d.parent_body = parent_body_[j];
      d.X_PJ = X_PJ_[j];
      const Vec3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (!(axis.norm() > 1e-9)) Fail("joint '" + std::string(name) + "' has a zero axis");
      d.axis = axis.normalized();
      if (!joint->limits) Fail("joint '" + std::string(name) + "' has no <limit>");
      d.lower = joint->limits->lower;
      d.upper = joint->limits->upper;
      d.velocity = joint->limits->velocity;
      d.effort = joint->limits->effort;
      const std::string n(name);
      if (!(std::isfinite(d.lower) && std::isfinite(d.upper) && d.lower < d.upper))
        Fail("joint '" + n + "': limit lower (" + std::to_string(d.lower) + ") must be finite and below upper (" +
             std::to_string(d.upper) + ")");
      if (!(d.velocity > 0.0))
        Fail("joint '" + n + "': velocity limit must be > 0 rad/s (got " + std::to_string(d.velocity) + ")");
      const bool actuated = core::kJointToActuated[static_cast<std::size_t>(j)] >= 0;
      if (actuated && !(d.effort > 0.0))
        Fail("joint '" + n + "' is actuated: effort limit must be > 0 N m (got " + std::to_string(d.effort) + ")");
      if (!actuated && d.effort < 0.0) Fail("joint '" + n + "': effort must be >= 0 (got " + std::to_string(d.effort) + ")");
    }
  }

  // Composite rigid body of every link placed in each body (exact parallel-axis sums).
  void FillBodies() {
    std::array<double, core::kNumBodies> mass{};
    std::array<Vec3, core::kNumBodies> first_moment;
    std::array<Mat3, core::kNumBodies> inertia_origin;  // about the body origin
    first_moment.fill(Vec3::Zero());
    inertia_origin.fill(Mat3::Zero());
    for (const auto& [name, link] : model_->links_) {
      const auto it = placement_.find(name);
      if (it == placement_.end()) Fail("link '" + name + "' is not connected to the root '" + root_name_ + "'");
      const Placement& pl = it->second;
      const bool starts_body = pl.body > 0 && link->parent_joint && link->parent_joint->type != urdf::Joint::FIXED;
      if (!link->inertial) {
        if (starts_body || (pl.body == 0 && name == root_name_))
          Fail("link '" + name + "' is moved by a joint (or is the root) but has no <inertial>");
        continue;  // pure frame on a fixed joint
      }
      const auto& in = *link->inertial;
      if (!(in.mass > 0.0) || !std::isfinite(in.mass))
        Fail("link '" + name + "': mass must be > 0 kg (got " + std::to_string(in.mass) + ")");
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (!I.allFinite()) Fail("link '" + name + "': inertia has non-finite entries");
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(I);
      if (!(eig.eigenvalues().minCoeff() > 0.0)) {
        std::ostringstream os;
        os << "link '" << name << "': inertia is not positive definite (eigenvalues " << eig.eigenvalues().transpose()
           << " kg m^2)";
        Fail(os.str());
      }
      const Transform X_BI = pl.X_BL * ToTransform(in.origin);  // inertial frame in the body
      const Mat3 I_B = X_BI.R * I * X_BI.R.transpose();          // about the link CoM, body axes
      const Vec3& c = X_BI.p;
      const auto b = static_cast<std::size_t>(pl.body);
      mass[b] += in.mass;
      first_moment[b] += in.mass * c;
      inertia_origin[b] += I_B + in.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    }
    for (std::size_t b = 0; b < desc_.bodies.size(); ++b) {
      auto& body = desc_.bodies[b];
      body.name.Set(b == 0 ? root_name_ : std::string(model_->getJoint(std::string(core::kJointNames[b - 1]))->child_link_name));
      if (!(mass[b] > 0.0)) Fail("body of link '" + std::string(body.name.view()) + "' has no mass");
      body.mass = mass[b];
      body.com = first_moment[b] / mass[b];
      const Vec3& c = body.com;
      body.inertia = inertia_origin[b] - mass[b] * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    }
  }

  void FillFrames() {
    for (const auto& [name, pl] : placement_) {
      if (desc_.num_frames >= core::kMaxFrames)
        Fail("has more than " + std::to_string(core::kMaxFrames) + " links (frame capacity)");
      auto& f = desc_.frames[static_cast<std::size_t>(desc_.num_frames++)];
      f.name.Set(name);
      f.body = pl.body;
      f.X_BF = pl.X_BL;
    }
  }

  void FillCollisions() {
    for (const auto& [name, link] : model_->links_) {
      const Placement& pl = placement_.at(name);
      for (const auto& col : link->collision_array) {
        if (!col || !col->geometry) continue;
        if (desc_.num_collisions >= core::kMaxCollisions)
          Fail("has more than " + std::to_string(core::kMaxCollisions) + " collision primitives");
        core::CollisionDesc c;
        c.body = pl.body;
        c.X_BG = pl.X_BL * ToTransform(col->origin);
        switch (col->geometry->type) {
          case urdf::Geometry::SPHERE: {
            const auto& s = static_cast<const urdf::Sphere&>(*col->geometry);
            c.type = core::ShapeType::kSphere;
            c.size = Vec3(s.radius, 0, 0);
            break;
          }
          case urdf::Geometry::CYLINDER: {
            const auto& s = static_cast<const urdf::Cylinder&>(*col->geometry);
            c.type = core::ShapeType::kCylinder;
            c.size = Vec3(s.radius, s.length, 0);
            break;
          }
          case urdf::Geometry::BOX: {
            const auto& s = static_cast<const urdf::Box&>(*col->geometry);
            c.type = core::ShapeType::kBox;
            c.size = Vec3(s.dim.x, s.dim.y, s.dim.z);
            break;
          }
          default:
            Fail("link '" + name + "': only sphere, cylinder and box collision geometry is supported (no meshes)");
        }
        if (!(c.size.maxCoeff() > 0.0) || (c.size.array() < 0.0).any())
          Fail("link '" + name + "': collision geometry sizes must be positive");
        desc_.collisions[static_cast<std::size_t>(desc_.num_collisions++)] = c;
      }
    }
  }

  urdf::ModelInterfaceSharedPtr model_;
  std::string origin_;
  std::string root_name_;
  std::map<std::string, int> joint_index_;
  std::map<std::string, Placement> placement_;
  std::array<int, core::kNumJoints> parent_body_{};
  std::array<Transform, core::kNumJoints> X_PJ_{};
  core::RobotDescription desc_{};
};

}  // namespace

core::RobotDescription ParseUrdf(const std::string& xml, const std::string& origin) {
  const auto model = urdf::parseURDF(xml);
  if (!model) throw ConfigError(origin + ": not a valid URDF document (urdfdom could not parse it)");
  return Loader(model, origin).Run();
}

core::RobotDescription LoadUrdf(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot open model file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseUrdf(ss.str(), path);
}

}  // namespace strider::config
