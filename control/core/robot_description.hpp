// SPDX-License-Identifier: MIT
// Plain description of the robot (masses, frames, joints, limits, collision primitives) as read from the model file.
// Filled by the URDF loader at start-up (firmware/config), consumed by control/model and by the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "control/core/robot_dims.hpp"

namespace strider::core {

inline constexpr int kNameCapacity = 40;
inline constexpr int kMaxFrames = 48;      ///< named frames (every URDF link becomes one)
inline constexpr int kMaxCollisions = 48;  ///< collision primitives

/// Fixed-size, NUL-terminated name.
struct Name {
  std::array<char, kNameCapacity> chars{};
  Name() = default;
  explicit Name(std::string_view s) { Set(s); }
  void Set(std::string_view s) {
    chars.fill('\0');
    const std::size_t n = s.size() < chars.size() - 1 ? s.size() : chars.size() - 1;
    std::memcpy(chars.data(), s.data(), n);
  }
  std::string_view view() const { return std::string_view(chars.data()); }
  bool operator==(std::string_view s) const { return view() == s; }
};

/// Rigid transform X_AB: rotation R_AB and translation p_AB.
struct Transform {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Vec3 operator*(const Vec3& x) const { return R * x + p; }
  Transform operator*(const Transform& o) const { return Transform{R * o.R, R * o.p + p}; }
  Transform inverse() const { return Transform{R.transpose(), -(R.transpose() * p)}; }
};

/// Rigid body after fixed links were merged into it. Body 0 is the floating base; body j+1 is moved by joint j.
/// The body frame is the URDF link frame of the moving link (= the joint frame).
struct BodyDesc {
  Name name;                        ///< URDF link moved by the joint (or the root link)
  double mass = 0.0;                ///< [kg], > 0
  Vec3 com = Vec3::Zero();          ///< centre of mass in the body frame [m]
  Mat3 inertia = Mat3::Identity();  ///< rotational inertia about the CoM, body axes [kg m^2], positive definite
};

struct JointDesc {
  Name name;
  int parent_body = 0;         ///< body index of the parent (0 = base); always < own body index (j + 1)
  Transform X_PJ;              ///< joint frame in the parent body frame, at q = 0 (includes merged fixed links)
  Vec3 axis = Vec3::UnitY();   ///< unit rotation axis in the joint frame
  double lower = 0.0;          ///< position limit [rad]
  double upper = 0.0;          ///< position limit [rad]
  double velocity = 0.0;       ///< velocity limit [rad/s]
  double effort = 0.0;         ///< torque limit [N m]; 0 for the passive knee_fe_jp
};

struct FrameDesc {
  Name name;
  int body = 0;      ///< body the frame is attached to
  Transform X_BF;    ///< frame pose in the body frame
};

enum class ShapeType : std::uint8_t { kSphere = 0, kCylinder = 1, kBox = 2 };

struct CollisionDesc {
  int body = 0;
  Transform X_BG;              ///< geometry pose in the body frame (cylinders along local z)
  ShapeType type = ShapeType::kSphere;
  Vec3 size = Vec3::Zero();    ///< sphere: (r, -, -); cylinder: (r, length, -); box: full lengths (x, y, z) [m]
};

struct RobotDescription {
  std::array<BodyDesc, kNumBodies> bodies{};
  std::array<JointDesc, kNumJoints> joints{};  ///< in kJointNames order
  std::array<FrameDesc, kMaxFrames> frames{};
  int num_frames = 0;
  std::array<CollisionDesc, kMaxCollisions> collisions{};
  int num_collisions = 0;

  double total_mass() const {
    double m = 0.0;
    for (const auto& b : bodies) m += b.mass;
    return m;
  }
  /// Index of a named frame or -1.
  int FindFrame(std::string_view name) const {
    for (int i = 0; i < num_frames; ++i)
      if (frames[static_cast<std::size_t>(i)].name == name) return i;
    return -1;
  }
};

}  // namespace strider::core
