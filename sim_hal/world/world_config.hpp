// SPDX-License-Identifier: MIT
// Configuration of the simulated world (step, contacts, solver, IMU noise, pushes, moving obstacles) and its
// validation.
#pragma once

#include <array>
#include <cstdint>

#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"

namespace strider::sim {

inline constexpr int kMaxPushes = 8;  ///< pushes in one schedule

/// Which ODE stepper advances the world.
enum class Stepper : std::uint8_t {
  kWorldStep = 0,  ///< dWorldStep (Dantzig LCP): bit-identical, feet do not creep (default)
  /// dWorldQuickStep (projected Gauss-Seidel): ~3x faster, but the feet creep (DESIGN.md §8) and it does not
  /// converge on stiff implicit driver rows: with leg kd ~ 100 N m s/rad (CFM = 1/kd) DRACO3 falls even at 200
  /// iterations, while with leg kd <= 6 it stands (CoM creep ~5 mm in 25 s). Deterministic per world (its dRand
  /// state is saved and restored around every step).
  kQuickStep = 1,
};

/// Seeded IMU noise. Gyro/accelerometer biases are drawn once at construction, white noise every control step.
struct ImuNoiseConfig {
  bool enabled = false;
  double gyro_noise_std = 0.005;         ///< white noise per axis per sample [rad/s], >= 0
  double gyro_bias_std = 0.002;          ///< constant bias per axis [rad/s], >= 0
  double accel_noise_std = 0.05;         ///< white noise per axis per sample [m/s^2], >= 0
  double accel_bias_std = 0.02;          ///< constant bias per axis [m/s^2], >= 0
  double orientation_noise_std = 0.002;  ///< small-angle rotation noise per axis per sample [rad], >= 0
};

/// A force on the torso, world frame, applied at the torso centre of mass during [t_start_s, t_start_s + duration_s).
/// Partially covered physics steps get the force weighted by the covered fraction, so the impulse is exactly
/// force_W * duration_s.
struct PushSpec {
  double t_start_s = 0.0;                   ///< [s] world time, >= 0
  double duration_s = 0.0;                  ///< [s], > 0
  core::Vec3 force_W = core::Vec3::Zero();  ///< [N], world frame, finite
};

/// A moving obstacle: a kinematic ODE body that collides with the robot (never with the ground or other obstacles).
/// It rests at start_W until move_start_s, moves in a straight line at constant velocity to stop_W during
/// move_duration_s, then rests at stop_W.
struct ObstacleSpec {
  core::ShapeType shape = core::ShapeType::kSphere;  ///< sphere, vertical cylinder (axis = world z) or axis-aligned box
  /// Same convention as core::ObstacleState::size: sphere (r, -, -); cylinder (r, height, -); box half extents
  /// (x, y, z) [m]; every used entry > 0.
  core::Vec3 size = core::Vec3(0.3, 0.0, 0.0);
  core::Vec3 start_W = core::Vec3::Zero();  ///< centre at rest before the motion [m], world
  core::Vec3 stop_W = core::Vec3::Zero();   ///< centre after the motion [m], world
  double move_start_s = 0.0;                ///< [s], >= 0
  double move_duration_s = 0.0;             ///< [s], >= 0 (0 = jump at move_start_s)
};

/// Everything that defines a simulated world apart from the robot description. Defaults are the DESIGN.md §8
/// figures measured with DRACO3.
struct WorldConfig {
  double step_s = 0.001;  ///< control step advanced by World::Step() [s]; in [1e-4, 1e-2], a whole number of ns
  int substeps = 1;       ///< physics steps per control step, in [1, 100]; the driver law is re-evaluated each one
  core::Vec3 gravity_W = core::Vec3(0.0, 0.0, -9.81);  ///< [m/s^2], finite
  bool fixed_base = false;  ///< weld the torso to the world at the pose given to SetState() (hanging robot)

  Stepper stepper = Stepper::kWorldStep;
  int quickstep_iterations = 50;  ///< dWorldQuickStep iterations, in [1, 1000]
  double world_erp = 0.2;         ///< joint error reduction per step, in (0, 1]
  double world_cfm = 1e-9;        ///< joint constraint force mixing [m/N or rad/(N m) per step], in [0, 1e-3]

  // Contacts: dContactApprox1 friction pyramid (mu scales with the normal force), soft normal as a spring-damper
  // per contact point (ERP/CFM derived from these and the physics step).
  double ground_mu = 0.5;          ///< Coulomb friction robot-ground and robot-obstacle, in [0, 10]
  double contact_stiffness = 2e5;  ///< per contact point [N/m], in (0, 1e9]
  double contact_damping = 2e3;    ///< per contact point [N s/m], in [0, 1e7]
  int max_contacts_per_pair = 4;   ///< contact points per geom pair (4 = corners of a flat foot box), in [1, 8]

  // Rolling-knee transmission (dJointCreateTransmission, parallel axes, ratio 1).
  double knee_erp = 0.2;   ///< phase error reduction per step, in (0, 1]
  double knee_cfm = 1e-9;  ///< constraint force mixing, in [0, 1e-3]

  std::uint64_t seed = 1;  ///< seeds the IMU noise and dRand (QuickStep's row shuffling)
  ImuNoiseConfig imu;

  std::array<PushSpec, kMaxPushes> pushes{};
  int num_pushes = 0;  ///< in [0, kMaxPushes]
  std::array<ObstacleSpec, core::kMaxObstacles> obstacles{};
  int num_obstacles = 0;  ///< in [0, core::kMaxObstacles]
};

/// Checks every field of `config`.
/// @throws core::ConfigError naming the field (e.g. "obstacles[1].size.x (radius)") and its allowed range.
/// @rt init-only
void ValidateConfig(const WorldConfig& config);

}  // namespace strider::sim
