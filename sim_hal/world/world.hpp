// SPDX-License-Identifier: MIT
// The simulated DRACO3: an ODE world built from a RobotDescription, with DRACO3-like joint drivers, a torso IMU,
// pushes and moving obstacles. Knows nothing about hal/ (sim_hal/*.cpp adapts it to the HAL interfaces).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "control/core/messages/joint_io.hpp"
#include "control/core/messages/obstacle.hpp"
#include "control/core/robot_description.hpp"
#include "control/core/robot_dims.hpp"
#include "control/core/status.hpp"
#include "sim_hal/world/world_config.hpp"

namespace strider::sim {

/// Exact state of the simulated robot, read from ODE. Same conventions as the controller (core/frames.hpp).
struct GroundTruth {
  double t = 0.0;  ///< world time [s]
  /// (dim kNq) p_WB, quat_WB (x y z w), the 27 joint angles as ODE measures them (jp is NOT forced to jd here).
  core::ConfigVector q = core::ConfigVector::Zero();
  /// (dim kNv) v_B (velocity of B's origin in B), w_B (in B), the 27 joint rates.
  core::VelocityVector v = core::VelocityVector::Zero();
  std::array<double, core::kNumFeet> knee_jp{};  ///< knee_fe_jp angle, left/right [rad]
  std::array<double, core::kNumFeet> knee_jd{};  ///< knee_fe_jd angle, left/right [rad]
  /// Sum of the contact forces the ground (and obstacles) exert on each foot box in the last physics step [N], world.
  std::array<core::Vec3, core::kNumFeet> foot_force_W{core::Vec3::Zero(), core::Vec3::Zero()};
  core::Vec3 com_W = core::Vec3::Zero();              ///< centre of mass of the robot [m], world
  core::Vec3 com_velocity_W = core::Vec3::Zero();     ///< [m/s], world
  core::Vec3 linear_momentum_W = core::Vec3::Zero();  ///< sum of m_i v_i [N s], world
  double base_height = 0.0;                           ///< z of the torso_link origin (p_WB.z) [m]
  double torso_tilt = 0.0;                            ///< angle between the torso z axis and world z [rad], in [0, pi]
  int num_obstacles = 0;
  std::array<core::Vec3, core::kMaxObstacles> obstacle_p_W{};  ///< obstacle centres as ODE holds them [m], world
};

/// ODE world of one robot.
///
/// Bodies: one ODE body per description body, placed at its centre of mass with the link's axes (ODE wants the
/// body frame at the CoM); hinges attached as (child, parent) and created at the zero pose; each knee's rolling
/// contact is a transmission joint (parallel axes, ratio 1) between the thigh and the shank, anchored on the jp and
/// jd axes, so q_jp = q_jd is a constraint of the dynamics. Contacts: robot geoms against the ground plane and the
/// obstacles only (no self-contacts), dContactApprox1, soft normal (spring-damper per point).
///
/// Drivers (25 actuated joints, actuated order, knee = jd): tau = tau_ff + kp (q_des - q) + kd (qd_des - qd),
/// saturated at the joint's effort limit E, evaluated every physics step with the held (zero-order hold) command.
/// With kd >= kMinImplicitKd the whole law is ONE implicit constraint row (an ODE angular motor on the joint axis):
/// target velocity qd* = qd_des + (tau_ff + kp (q_des - q)) / kd, CFM = 1 / kd, force cap E. ODE then applies
/// lambda = kd (qd* - qd+) = tau_ff + kp (q_des - q) + kd (qd_des - qd+) clamped to [-E, E], where qd+ is the
/// joint rate at the end of the physics step: the damping is implicit (no chatter on light links), the stiffness and
/// feed-forward use q at the start of the step, and the saturation applies to the sum exactly. With
/// kd < kMinImplicitKd the law is an explicit torque clamp(tau_ff + kp (q_des - q) + kd (qd_des - qd), -E, E).
/// The passive knee_fe_jp has no driver.
class World {
 public:
  /// Below this kd [N m s/rad] the driver law is applied as an explicit torque (see class comment).
  static constexpr double kMinImplicitKd = 1e-6;

  /// Builds the world and puts the robot at the zero joint configuration, base upright, feet on the ground
  /// (PlaceOnGround), at rest; the held command is all zeros (limp).
  /// @throws core::ConfigError from ValidateConfig, or when the description has no torso_imu frame or foot boxes.
  /// @rt init-only
  World(const core::RobotDescription& desc, const WorldConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Places the robot (Pinocchio convention, core/frames.hpp). The passive jp entries of q and v are IGNORED and
  /// replaced by the jd entries (the rolling constraint is re-anchored at this configuration). With fixed_base the
  /// torso is welded at this pose and its velocity entries are ignored (zero). Does not change time, commands or
  /// counters; the IMU's finite difference restarts.
  /// @param q (dim kNq) quaternion of unit norm (normalised when within 1e-6 of 1); @param v (dim kNv).
  /// @return kInvalidInput (see last_error()) for non-finite entries or a quaternion norm off by more than 1e-6.
  /// @rt init-only
  core::Status SetState(const core::ConfigVector& q, const core::VelocityVector& v) noexcept;

  /// Holds this command from now until the next call (zero-order hold). Rejects the whole set, keeping the previous
  /// one, when a value is not finite or kp / kd is negative (last_error() names the joint and field).
  /// @rt safe
  core::Status SetCommand(const core::JointCommandSet& cmd) noexcept;

  /// Advances one control step (step_s, in `substeps` physics steps), then updates the measurements, the IMU,
  /// contact counters and clearance. kSolverFailure when the state became non-finite (the world is then unusable).
  /// @rt safe (ODE's stepper allocates from its own arena)
  core::Status Step() noexcept;

  double time() const noexcept;              ///< world time [s]
  std::int64_t time_ns() const noexcept;     ///< world time [ns] = step_count() * step_ns()
  std::int64_t step_ns() const noexcept;     ///< control step [ns]
  std::int64_t step_count() const noexcept;  ///< Step() calls so far

  /// Exact state, read from ODE now. @rt safe
  GroundTruth ground_truth() const noexcept;
  /// Driver measurements after the last Step()/SetState(): q, qd, applied torque (from ODE's joint feedback of the
  /// last physics step, plus the explicit part), temperature 0, no error flags; actuated order, knee = jd. @rt safe
  const core::JointSample& joints() const noexcept;
  /// Torso IMU (frame torso_imu) after the last Step()/SetState(): quat_WI, w_I, specific force a_I from the finite
  /// difference of the IMU point's velocity over the control step minus gravity, in I; noise if configured. @rt safe
  const core::ImuSample& imu() const noexcept;
  /// The held command. @rt safe
  const core::JointCommandSet& command() const noexcept;

  /// Obstacle centres and velocities at time t [s] from their specified motion (exact, any t). @rt safe
  core::ObstacleSet obstacle_states(double t) const noexcept;
  /// Robot-obstacle contact EVENTS: a (robot collision primitive, obstacle) pair that touches in a physics step and
  /// did not in the previous one.
  int collision_count() const noexcept;
  /// Control steps in which any robot primitive touched any obstacle.
  std::int64_t contact_ticks() const noexcept;
  /// Control steps after which the two feet's collision boxes overlap. The model has no contacts between the robot's
  /// own links, so feet can pass through each other here and not on the robot: this counts it (0 expected).
  std::int64_t foot_overlap_ticks() const noexcept;
  /// Minimum over the control steps so far (sampled after each Step() and SetState()) of the distance between any
  /// robot collision primitive and any obstacle [m]; 0 once they touched; +infinity without obstacles.
  double min_clearance() const noexcept;
  /// Contacts dropped because the fixed contact buffer was full (should stay 0).
  int contact_overflows() const noexcept;

  /// Sum of the ODE body masses [kg].
  double total_mass() const noexcept;
  /// Link frame of a body (0 = torso), from the ODE body pose and the description's CoM offset.
  /// @pre 0 <= body < kNumBodies
  core::Transform body_pose(int body) const noexcept;

  const core::RobotDescription& description() const noexcept;
  const WorldConfig& config() const noexcept;
  /// Why the last SetState()/SetCommand() returned kInvalidInput (empty if it did not).
  std::string_view last_error() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strider::sim
