// SPDX-License-Identifier: MIT
// ODE implementation of the simulated world: bodies, joints, knee transmissions, drivers, contacts, IMU, pushes,
// obstacles (numbers from DESIGN.md §8).
#include "sim_hal/world/world.hpp"

#include <ode/ode.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <random>
#include <thread>

#include "sim_hal/world/distance.hpp"
#include "sim_hal/world/kinematics.hpp"

namespace strider::sim {
namespace {

using core::Mat3;
using core::Transform;
using core::Vec3;

static_assert(sizeof(dReal) == sizeof(double), "Strider needs ODE built in double precision");

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxContactJoints = 512;  // contact joints per physics step (8 per foot while standing)
constexpr int kMaxPairContacts = 8;     // dCollide output per geom pair (WorldConfig::max_contacts_per_pair <= 8)

// dInitODE2 may be called only once until dCloseODE: reference-count it over all worlds of the process.
std::mutex g_ode_mutex;
int g_ode_users = 0;

void AcquireOde() {
  std::lock_guard<std::mutex> lock(g_ode_mutex);
  if (g_ode_users++ == 0) dInitODE2(0);
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void ReleaseOde() {
  std::lock_guard<std::mutex> lock(g_ode_mutex);
  if (--g_ode_users == 0) dCloseODE();
}

void ToOde(const Mat3& R, dMatrix3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = R(r, c);
    out[4 * r + 3] = 0.0;
  }
}

Mat3 FromOde(const dReal* R) {
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R[4 * r + c];
  return m;
}

Vec3 V3(const dReal* p) { return Vec3(p[0], p[1], p[2]); }

// Standard normal from a 64-bit Mersenne Twister (specified bit-exactly by the C++ standard) via Box-Muller, so the
// noise does not depend on the standard library's distribution implementation.
double Gaussian(std::mt19937_64* rng) {
  const double u1 = (static_cast<double>((*rng)() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>((*rng)() >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

Vec3 Gaussian3(std::mt19937_64* rng, double std_dev) {
  const double x = Gaussian(rng);
  const double y = Gaussian(rng);
  const double z = Gaussian(rng);
  return std_dev * Vec3(x, y, z);
}

// What a geom is, stored as its user data.
struct GeomTag {
  enum class Kind : std::uint8_t { kRobot, kObstacle, kGround } kind = Kind::kRobot;
  int index = 0;  // collision index (robot) or obstacle index
};

}  // namespace

struct World::Impl {
  core::RobotDescription desc;
  WorldConfig cfg;

  dWorldID world = nullptr;
  dSpaceID robot_space = nullptr;
  dSpaceID obstacle_space = nullptr;
  dGeomID ground = nullptr;
  dJointGroupID contact_group = nullptr;

  std::array<dBodyID, core::kNumBodies> body{};
  std::array<double, core::kNumBodies> body_mass{};  // as ODE holds it
  std::array<dJointID, core::kNumJoints> hinge{};
  std::array<dJointID, core::kNumActuated> motor{};  // angular motor on the joint axis (the implicit driver row)
  std::array<dJointFeedback, core::kNumActuated> motor_fb{};
  std::array<double, core::kNumActuated> explicit_tau{};  // explicit driver torque of the last physics step
  std::array<dJointID, core::kNumFeet> knee{};
  std::array<int, core::kNumFeet> thigh_body{};
  std::array<int, core::kNumFeet> shank_body{};
  dJointID base_weld = nullptr;

  std::array<dGeomID, core::kMaxCollisions> geom{};
  std::array<GeomTag, core::kMaxCollisions> geom_tag{};
  std::array<int, core::kMaxCollisions> geom_foot{};  // foot index or -1
  std::array<dBodyID, core::kMaxObstacles> obstacle_body{};
  std::array<dGeomID, core::kMaxObstacles> obstacle_geom{};
  std::array<GeomTag, core::kMaxObstacles> obstacle_tag{};
  GeomTag ground_tag{GeomTag::Kind::kGround, 0};

  // Contacts of the current physics step.
  std::array<dContact, kMaxPairContacts> scratch{};
  std::array<dJointFeedback, kMaxContactJoints> contact_fb{};
  std::array<int, kMaxContactJoints> contact_foot{};
  int num_contacts = 0;
  int contact_overflows = 0;
  dReal contact_erp = 0.0;
  dReal contact_cfm = 0.0;
  std::array<std::array<bool, core::kMaxObstacles>, core::kMaxCollisions> touching_now{};
  std::array<std::array<bool, core::kMaxObstacles>, core::kMaxCollisions> touching_prev{};
  int collision_count = 0;
  std::int64_t contact_ticks = 0;
  std::int64_t foot_overlap_ticks = 0;
  std::array<int, core::kNumFeet> foot_geom{{-1, -1}};  // collision index of each foot's box
  double min_clearance = std::numeric_limits<double>::infinity();
  std::array<Vec3, core::kNumFeet> foot_force{Vec3::Zero(), Vec3::Zero()};

  core::JointCommandSet command{};
  core::JointSample joints{};
  core::ImuSample imu{};

  // Time.
  std::int64_t step_ns = 0;
  std::int64_t steps = 0;
  double dt = 0.0;  // physics step [s]

  // IMU.
  Transform X_BI;  // IMU frame in the torso body frame
  Vec3 prev_v_imu_W = Vec3::Zero();
  std::mt19937_64 rng;
  Vec3 gyro_bias = Vec3::Zero();
  Vec3 accel_bias = Vec3::Zero();

  unsigned long rand_state = 0;  // dRand state of this world (QuickStep shuffles rows with it)
  std::thread::id ode_thread;
  char error[256] = {};

  void Build();
  void PlaceBodies(const LinkStates& s);
  void AnchorKnees();
  void WeldBase();
  void ApplyDrivers();
  void ApplyPushes(double t);
  void MoveObstacles(double t);
  void Collide();
  static void Near(void* data, dGeomID a, dGeomID b);
  void OnNear(dGeomID a, dGeomID b);
  void AfterPhysicsStep();
  void UpdateMeasurements(bool restart_imu);
  void UpdateClearance();
  Vec3 ObstaclePosition(int k, double t) const;
  void SetError(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
};

void World::Impl::SetError(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(error, sizeof(error), fmt, args);
  va_end(args);
}

void World::Impl::Build() {
  world = dWorldCreate();
  dWorldSetGravity(world, cfg.gravity_W.x(), cfg.gravity_W.y(), cfg.gravity_W.z());
  dWorldSetERP(world, cfg.world_erp);
  dWorldSetCFM(world, cfg.world_cfm);
  dWorldSetQuickStepNumIterations(world, cfg.quickstep_iterations);
  dWorldSetAutoDisableFlag(world, 0);
  // ODE sizes its stepping arena at the first step and regrows it when an island needs more (new contacts): reserve
  // enough up front that a walk among obstacles never reallocates inside the control loop (the real-time sim's
  // rt_heap_allocations counts the plant step).
  dWorldStepReserveInfo reserve{};
  reserve.struct_size = sizeof(reserve);
  reserve.reserve_factor = 1.5F;
  reserve.reserve_minimum = 8u << 20;
  dWorldSetStepMemoryReservationPolicy(world, &reserve);
  robot_space = dSimpleSpaceCreate(nullptr);
  obstacle_space = dSimpleSpaceCreate(nullptr);
  contact_group = dJointGroupCreate(0);
  {
    // The contact group's arena grows when a step has more contacts than any before: grow it to the cap now (the
    // joints are destroyed again at once and the arena kept), so the step never allocates for contacts.
    dContact none{};
    for (int i = 0; i < kMaxContactJoints; ++i) (void)dJointCreateContact(world, contact_group, &none);
    dJointGroupEmpty(contact_group);
  }
  ground = dCreatePlane(nullptr, 0, 0, 1, 0);
  dGeomSetData(ground, &ground_tag);

  // Bodies at the zero pose (base at the origin): ODE's body frame is the CoM with the link's axes.
  LinkStates zero;
  core::ConfigVector q_zero = core::ConfigVector::Zero();
  q_zero[6] = 1.0;  // identity quaternion (x y z w)
  ComputeLinkStates(desc, q_zero, core::VelocityVector::Zero(), &zero);
  for (int i = 0; i < core::kNumBodies; ++i) {
    const auto& bd = desc.bodies[static_cast<std::size_t>(i)];
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetZero(&m);
    // Inertia about the CoM in body axes; the CoM is the ODE body origin.
    dMassSetParameters(&m, bd.mass, 0, 0, 0, bd.inertia(0, 0), bd.inertia(1, 1), bd.inertia(2, 2), bd.inertia(0, 1),
                       bd.inertia(0, 2), bd.inertia(1, 2));
    dBodySetMass(b, &m);
    body[static_cast<std::size_t>(i)] = b;
    dMass back;
    dBodyGetMass(b, &back);
    body_mass[static_cast<std::size_t>(i)] = back.mass;
  }
  PlaceBodies(zero);

  // Hinges (child, parent) at the zero pose: ODE's angle is then the URDF joint angle with the URDF sign.
  for (int j = 0; j < core::kNumJoints; ++j) {
    const auto& jd = desc.joints[static_cast<std::size_t>(j)];
    const Transform X_WJ = zero[static_cast<std::size_t>(jd.parent_body)].X_WL * jd.X_PJ;
    const Vec3 axis_W = X_WJ.R * jd.axis;
    dJointID h = dJointCreateHinge(world, nullptr);
    dJointAttach(h, body[static_cast<std::size_t>(j + 1)], body[static_cast<std::size_t>(jd.parent_body)]);
    dJointSetHingeAnchor(h, X_WJ.p.x(), X_WJ.p.y(), X_WJ.p.z());
    dJointSetHingeAxis(h, axis_W.x(), axis_W.y(), axis_W.z());
    dJointSetHingeParam(h, dParamLoStop, jd.lower);
    dJointSetHingeParam(h, dParamHiStop, jd.upper);
    hinge[static_cast<std::size_t>(j)] = h;
  }
  // Drivers: one angular motor row per actuated joint (separate from the hinge so its feedback is the driver torque
  // alone, without the joint-limit reaction).
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int j = core::kActuatedJoint[static_cast<std::size_t>(a)];
    const auto& jd = desc.joints[static_cast<std::size_t>(j)];
    const Transform X_WJ = zero[static_cast<std::size_t>(jd.parent_body)].X_WL * jd.X_PJ;
    const Vec3 axis_W = X_WJ.R * jd.axis;
    dJointID m = dJointCreateAMotor(world, nullptr);
    dJointAttach(m, body[static_cast<std::size_t>(j + 1)], body[static_cast<std::size_t>(jd.parent_body)]);
    dJointSetAMotorMode(m, dAMotorUser);
    dJointSetAMotorNumAxes(m, 1);
    dJointSetAMotorAxis(m, 0, 1, axis_W.x(), axis_W.y(), axis_W.z());  // fixed in the child (body 1)
    dJointSetAMotorParam(m, dParamFMax, 0.0);
    dJointSetFeedback(m, &motor_fb[static_cast<std::size_t>(a)]);
    motor[static_cast<std::size_t>(a)] = m;
  }
  // Rolling knees: thigh (parent of jp) <-> shank (child of jd), anchored on the jp and jd axes (AnchorKnees).
  for (int k = 0; k < core::kNumFeet; ++k) {
    const int jp = core::kKneeJp[static_cast<std::size_t>(k)];
    const int jd = core::kKneeJd[static_cast<std::size_t>(k)];
    thigh_body[static_cast<std::size_t>(k)] = desc.joints[static_cast<std::size_t>(jp)].parent_body;
    shank_body[static_cast<std::size_t>(k)] = jd + 1;
    dJointID t = dJointCreateTransmission(world, nullptr);
    dJointAttach(t, body[static_cast<std::size_t>(thigh_body[static_cast<std::size_t>(k)])],
                 body[static_cast<std::size_t>(shank_body[static_cast<std::size_t>(k)])]);
    dJointSetTransmissionMode(t, dTransmissionParallelAxes);
    dJointSetTransmissionRatio(t, 1.0);
    dJointSetTransmissionParam(t, dParamERP, cfg.knee_erp);
    dJointSetTransmissionParam(t, dParamCFM, cfg.knee_cfm);
    knee[static_cast<std::size_t>(k)] = t;
  }
  AnchorKnees();

  // Collision primitives of the robot.
  const auto feet = FindFootBoxes(desc);
  foot_geom = feet;
  for (int c = 0; c < desc.num_collisions; ++c) {
    const auto& col = desc.collisions[static_cast<std::size_t>(c)];
    dGeomID g = nullptr;
    switch (col.type) {
      case core::ShapeType::kSphere:
        g = dCreateSphere(robot_space, col.size.x());
        break;
      case core::ShapeType::kCylinder:
        g = dCreateCylinder(robot_space, col.size.x(), col.size.y());
        break;
      case core::ShapeType::kBox:
        g = dCreateBox(robot_space, col.size.x(), col.size.y(), col.size.z());
        break;
    }
    const auto& bd = desc.bodies[static_cast<std::size_t>(col.body)];
    dGeomSetBody(g, body[static_cast<std::size_t>(col.body)]);
    const Vec3 offset = col.X_BG.p - bd.com;  // relative to the ODE body origin (the CoM), body axes
    dGeomSetOffsetPosition(g, offset.x(), offset.y(), offset.z());
    dMatrix3 R;
    ToOde(col.X_BG.R, R);
    dGeomSetOffsetRotation(g, R);
    geom[static_cast<std::size_t>(c)] = g;
    geom_tag[static_cast<std::size_t>(c)] = GeomTag{GeomTag::Kind::kRobot, c};
    geom_foot[static_cast<std::size_t>(c)] = c == feet[0] ? 0 : (c == feet[1] ? 1 : -1);
    dGeomSetData(g, &geom_tag[static_cast<std::size_t>(c)]);
  }

  // Obstacles: kinematic bodies (infinite mass, moved by us), axes parallel to the world.
  for (int k = 0; k < cfg.num_obstacles; ++k) {
    const auto& o = cfg.obstacles[static_cast<std::size_t>(k)];
    dBodyID b = dBodyCreate(world);
    dBodySetKinematic(b);
    dGeomID g = nullptr;
    switch (o.shape) {
      case core::ShapeType::kSphere:
        g = dCreateSphere(obstacle_space, o.size.x());
        break;
      case core::ShapeType::kCylinder:
        g = dCreateCylinder(obstacle_space, o.size.x(), o.size.y());
        break;
      case core::ShapeType::kBox:
        g = dCreateBox(obstacle_space, 2.0 * o.size.x(), 2.0 * o.size.y(), 2.0 * o.size.z());
        break;
    }
    dGeomSetBody(g, b);
    obstacle_body[static_cast<std::size_t>(k)] = b;
    obstacle_geom[static_cast<std::size_t>(k)] = g;
    obstacle_tag[static_cast<std::size_t>(k)] = GeomTag{GeomTag::Kind::kObstacle, k};
    dGeomSetData(g, &obstacle_tag[static_cast<std::size_t>(k)]);
  }
  MoveObstacles(0.0);

  // Soft contact normal as a spring-damper per point (ODE manual: ERP = h k / (h k + c), CFM = 1 / (h k + c)).
  const double hk = dt * cfg.contact_stiffness;
  contact_erp = hk / (hk + cfg.contact_damping);
  contact_cfm = 1.0 / (hk + cfg.contact_damping);
}

void World::Impl::PlaceBodies(const LinkStates& s) {
  for (int i = 0; i < core::kNumBodies; ++i) {
    const auto& ls = s[static_cast<std::size_t>(i)];
    const Vec3 c_W = ls.X_WL.R * desc.bodies[static_cast<std::size_t>(i)].com;
    const Vec3 p = ls.X_WL.p + c_W;
    const Vec3 v = ls.v_W + ls.w_W.cross(c_W);
    dBodyID b = body[static_cast<std::size_t>(i)];
    dMatrix3 R;
    ToOde(ls.X_WL.R, R);
    dBodySetPosition(b, p.x(), p.y(), p.z());
    dBodySetRotation(b, R);
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
    dBodySetAngularVel(b, ls.w_W.x(), ls.w_W.y(), ls.w_W.z());
  }
}

// (Re-)anchors each knee transmission at the current pose: anchor 1 on the jp axis (fixed in the thigh), anchor 2
// on the jd axis (fixed in the shank), common axis = the jp axis. ODE takes its phase reference at the next step,
// so the constraint keeps q_jp - q_jd at its current value (0, since SetState forces jp = jd).
void World::Impl::AnchorKnees() {
  for (int k = 0; k < core::kNumFeet; ++k) {
    const int jp = core::kKneeJp[static_cast<std::size_t>(k)];
    const int jd = core::kKneeJd[static_cast<std::size_t>(k)];
    dVector3 a1, a2, axis;
    dJointGetHingeAnchor(hinge[static_cast<std::size_t>(jp)], a1);
    dJointGetHingeAnchor(hinge[static_cast<std::size_t>(jd)], a2);
    dJointGetHingeAxis(hinge[static_cast<std::size_t>(jp)], axis);
    dJointID t = knee[static_cast<std::size_t>(k)];
    dJointSetTransmissionAxis(t, axis[0], axis[1], axis[2]);
    dJointSetTransmissionAnchor1(t, a1[0], a1[1], a1[2]);
    dJointSetTransmissionAnchor2(t, a2[0], a2[1], a2[2]);
  }
}

void World::Impl::WeldBase() {
  if (!cfg.fixed_base) return;
  if (base_weld != nullptr) dJointDestroy(base_weld);
  base_weld = dJointCreateFixed(world, nullptr);
  dJointAttach(base_weld, body[0], nullptr);
  dJointSetFixed(base_weld);
}

// Driver law of every actuated joint for the coming physics step (see the World class comment).
void World::Impl::ApplyDrivers() {
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int j = core::kActuatedJoint[static_cast<std::size_t>(a)];
    const double effort = desc.joints[static_cast<std::size_t>(j)].effort;
    const auto& c = command.joint[static_cast<std::size_t>(a)];
    dJointID h = hinge[static_cast<std::size_t>(j)];
    dJointID m = motor[static_cast<std::size_t>(a)];
    const double q = dJointGetHingeAngle(h);
    const double tau_explicit = c.tau_ff + c.kp * (c.q_des - q);
    if (c.kd >= kMinImplicitKd) {
      dJointSetAMotorParam(m, dParamVel, c.qd_des + tau_explicit / c.kd);
      dJointSetAMotorParam(m, dParamCFM, 1.0 / c.kd);
      dJointSetAMotorParam(m, dParamFMax, effort);
      explicit_tau[static_cast<std::size_t>(a)] = 0.0;
    } else {
      const double qd = dJointGetHingeAngleRate(h);
      const double tau = std::clamp(tau_explicit + c.kd * (c.qd_des - qd), -effort, effort);
      dJointSetAMotorParam(m, dParamFMax, 0.0);
      dJointAddHingeTorque(h, tau);
      explicit_tau[static_cast<std::size_t>(a)] = tau;
    }
  }
}

void World::Impl::ApplyPushes(double t) {
  Vec3 f = Vec3::Zero();
  for (int i = 0; i < cfg.num_pushes; ++i) {
    const auto& p = cfg.pushes[static_cast<std::size_t>(i)];
    // Fraction of this physics step covered by the push, so the impulse is exactly force * duration.
    const double overlap = std::min(t + dt, p.t_start_s + p.duration_s) - std::max(t, p.t_start_s);
    if (overlap > 0.0) f += p.force_W * (overlap / dt);
  }
  if (f != Vec3::Zero()) dBodyAddForce(body[0], f.x(), f.y(), f.z());  // ODE body origin = torso CoM
}

Vec3 World::Impl::ObstaclePosition(int k, double t) const {
  const auto& o = cfg.obstacles[static_cast<std::size_t>(k)];
  if (t <= o.move_start_s) return o.start_W;
  if (t >= o.move_start_s + o.move_duration_s) return o.stop_W;
  return o.start_W + (o.stop_W - o.start_W) * ((t - o.move_start_s) / o.move_duration_s);
}

// Kinematic obstacles: exact position at the start of the physics step, velocity = mean over the step (ODE moves
// kinematic bodies by their velocity, so they end the step at the exact position too).
void World::Impl::MoveObstacles(double t) {
  for (int k = 0; k < cfg.num_obstacles; ++k) {
    const Vec3 p0 = ObstaclePosition(k, t);
    const Vec3 v = (ObstaclePosition(k, t + dt) - p0) / dt;
    dBodyID b = obstacle_body[static_cast<std::size_t>(k)];
    dBodySetPosition(b, p0.x(), p0.y(), p0.z());
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
  }
}

void World::Impl::Near(void* data, dGeomID a, dGeomID b) { static_cast<Impl*>(data)->OnNear(a, b); }

void World::Impl::OnNear(dGeomID a, dGeomID b) {
  const auto* ta = static_cast<const GeomTag*>(dGeomGetData(a));
  const auto* tb = static_cast<const GeomTag*>(dGeomGetData(b));
  if (tb->kind == GeomTag::Kind::kRobot) {
    std::swap(a, b);
    std::swap(ta, tb);
  }
  if (ta->kind != GeomTag::Kind::kRobot || tb->kind == GeomTag::Kind::kRobot) return;  // no self-contacts
  const int n = dCollide(a, b, cfg.max_contacts_per_pair, &scratch[0].geom, sizeof(dContact));
  if (n <= 0) return;
  if (tb->kind == GeomTag::Kind::kObstacle)
    touching_now[static_cast<std::size_t>(ta->index)][static_cast<std::size_t>(tb->index)] = true;
  dBodyID ba = dGeomGetBody(a);
  dBodyID bb = dGeomGetBody(b);  // nullptr for the ground
  for (int i = 0; i < n; ++i) {
    if (num_contacts >= kMaxContactJoints) {
      ++contact_overflows;
      return;
    }
    dContact& c = scratch[static_cast<std::size_t>(i)];
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = cfg.ground_mu;
    c.surface.soft_erp = contact_erp;
    c.surface.soft_cfm = contact_cfm;
    dJointID cj = dJointCreateContact(world, contact_group, &c);
    dJointAttach(cj, ba, bb);  // body 1 = robot: feedback f1 is the force on the robot
    const auto slot = static_cast<std::size_t>(num_contacts++);
    dJointSetFeedback(cj, &contact_fb[slot]);
    contact_foot[slot] = tb->kind == GeomTag::Kind::kGround || tb->kind == GeomTag::Kind::kObstacle
                             ? geom_foot[static_cast<std::size_t>(ta->index)]
                             : -1;
  }
}

void World::Impl::Collide() {
  num_contacts = 0;
  dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space), ground, this, &Impl::Near);
  if (cfg.num_obstacles > 0)
    dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space), reinterpret_cast<dGeomID>(obstacle_space), this,
                   &Impl::Near);
}

void World::Impl::AfterPhysicsStep() {
  foot_force = {Vec3::Zero(), Vec3::Zero()};
  for (int i = 0; i < num_contacts; ++i) {
    const int f = contact_foot[static_cast<std::size_t>(i)];
    if (f >= 0) foot_force[static_cast<std::size_t>(f)] += V3(contact_fb[static_cast<std::size_t>(i)].f1);
  }
  dJointGroupEmpty(contact_group);
  for (int g = 0; g < desc.num_collisions; ++g) {
    for (int k = 0; k < cfg.num_obstacles; ++k) {
      bool& now = touching_now[static_cast<std::size_t>(g)][static_cast<std::size_t>(k)];
      bool& prev = touching_prev[static_cast<std::size_t>(g)][static_cast<std::size_t>(k)];
      if (now && !prev) ++collision_count;
      prev = now;
      now = false;
    }
  }
}

void World::Impl::UpdateMeasurements(bool restart_imu) {
  const double t = static_cast<double>(steps * step_ns) * 1e-9;
  joints.t = t;
  for (int a = 0; a < core::kNumActuated; ++a) {
    const int j = core::kActuatedJoint[static_cast<std::size_t>(a)];
    auto& m = joints.joint[static_cast<std::size_t>(a)];
    m.q = dJointGetHingeAngle(hinge[static_cast<std::size_t>(j)]);
    m.qd = dJointGetHingeAngleRate(hinge[static_cast<std::size_t>(j)]);
    dVector3 axis;
    dJointGetAMotorAxis(motor[static_cast<std::size_t>(a)], 0, axis);
    const double motor_tau = dJointGetAMotorParam(motor[static_cast<std::size_t>(a)], dParamFMax) > 0.0
                                 ? V3(motor_fb[static_cast<std::size_t>(a)].t1).dot(V3(axis))
                                 : 0.0;
    m.tau = motor_tau + explicit_tau[static_cast<std::size_t>(a)];
    m.temperature_c = 0.0;
    m.error_flags = 0;
    m.age_cycles = 0;
  }

  // IMU: point velocity of the IMU origin, finite difference over the control step.
  dBodyID b = body[0];
  const Mat3 R_WB = FromOde(dBodyGetRotation(b));
  const Vec3 p_Wcom = V3(dBodyGetPosition(b));
  const Vec3 w_W = V3(dBodyGetAngularVel(b));
  const Vec3 p_WB = p_Wcom - R_WB * desc.bodies[0].com;
  const Vec3 p_WI = p_WB + R_WB * X_BI.p;
  const Vec3 v_WI = V3(dBodyGetLinearVel(b)) + w_W.cross(p_WI - p_Wcom);
  const Mat3 R_WI = R_WB * X_BI.R;
  const double dt_step = static_cast<double>(step_ns) * 1e-9;
  const Vec3 a_W = restart_imu ? Vec3::Zero() : Vec3((v_WI - prev_v_imu_W) / dt_step);
  prev_v_imu_W = v_WI;
  Vec3 a_I = R_WI.transpose() * (a_W - cfg.gravity_W);
  Vec3 w_I = R_WI.transpose() * w_W;
  Eigen::Quaterniond quat(R_WI);
  if (cfg.imu.enabled) {
    a_I += accel_bias + Gaussian3(&rng, cfg.imu.accel_noise_std);
    w_I += gyro_bias + Gaussian3(&rng, cfg.imu.gyro_noise_std);
    const Vec3 dtheta = Gaussian3(&rng, cfg.imu.orientation_noise_std);
    if (dtheta.norm() > 0.0) quat = quat * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()));
  }
  quat.normalize();
  imu.t = t;
  imu.quat_WI = Eigen::Vector4d(quat.x(), quat.y(), quat.z(), quat.w());
  imu.w_I = w_I;
  imu.a_I = a_I;
  imu.error_flags = 0;
}

// Running minimum of the robot-obstacle distance. A pair whose bounding-sphere distance cannot beat the running
// minimum is skipped (the bound is a true lower bound, so the minimum stays exact).
void World::Impl::UpdateClearance() {
  if (cfg.num_obstacles == 0) return;
  for (int k = 0; k < cfg.num_obstacles; ++k) {
    const auto& o = cfg.obstacles[static_cast<std::size_t>(k)];
    Transform X_WO;
    X_WO.p = V3(dGeomGetPosition(obstacle_geom[static_cast<std::size_t>(k)]));
    Primitive obs;
    switch (o.shape) {
      case core::ShapeType::kSphere:
        obs = Primitive::Sphere(X_WO.p, o.size.x());
        break;
      case core::ShapeType::kCylinder:
        obs = Primitive::Cylinder(X_WO, o.size.x(), o.size.y());
        break;
      case core::ShapeType::kBox:
        obs = Primitive::Box(X_WO, 2.0 * o.size);
        break;
    }
    const double r_obs = obs.bounding_radius();
    for (int g = 0; g < desc.num_collisions; ++g) {
      const auto& col = desc.collisions[static_cast<std::size_t>(g)];
      dGeomID geom_id = geom[static_cast<std::size_t>(g)];
      Transform X_WG;
      X_WG.p = V3(dGeomGetPosition(geom_id));
      Primitive rob;
      switch (col.type) {
        case core::ShapeType::kSphere:
          rob = Primitive::Sphere(X_WG.p, col.size.x());
          break;
        case core::ShapeType::kCylinder:
          rob = Primitive::Cylinder(X_WG, col.size.x(), col.size.y());
          break;
        case core::ShapeType::kBox:
          rob = Primitive::Box(X_WG, col.size);
          break;
      }
      const double lower = (X_WG.p - X_WO.p).norm() - r_obs - rob.bounding_radius();
      if (lower >= min_clearance) continue;
      rob.X_WG.R = FromOde(dGeomGetRotation(geom_id));
      min_clearance = std::min(min_clearance, Distance(rob, obs));
    }
  }
}

// ---- World ----------------------------------------------------------------------------------------------------------

World::World(const core::RobotDescription& desc, const WorldConfig& config) : impl_(std::make_unique<Impl>()) {
  ValidateConfig(config);
  Impl& w = *impl_;
  w.desc = desc;
  w.cfg = config;
  const int imu_frame = desc.FindFrame("torso_imu");
  if (imu_frame < 0) throw core::ConfigError("robot description: frame 'torso_imu' (IMU) is missing");
  const auto& f = desc.frames[static_cast<std::size_t>(imu_frame)];
  if (f.body != 0) throw core::ConfigError("robot description: frame 'torso_imu' must be on the torso (body 0)");
  w.X_BI = f.X_BF;
  const auto feet = FindFootBoxes(desc);
  if (feet[0] < 0 || feet[1] < 0)
    throw core::ConfigError(
        "robot description: a foot box (box collision on l_ankle_ie_link / r_ankle_ie_link) is missing");
  w.step_ns = std::llround(config.step_s * 1e9);
  w.dt = static_cast<double>(w.step_ns) * 1e-9 / config.substeps;
  w.rng.seed(config.seed);
  if (config.imu.enabled) {
    w.gyro_bias = Gaussian3(&w.rng, config.imu.gyro_bias_std);
    w.accel_bias = Gaussian3(&w.rng, config.imu.accel_bias_std);
  }
  w.rand_state = static_cast<unsigned long>(config.seed);
  for (auto& g : w.contact_foot) g = -1;

  AcquireOde();
  if (dCheckConfiguration("ODE_double_precision") == 0) {
    ReleaseOde();
    throw core::ConfigError("the installed ODE library is not built in double precision (Strider needs dDOUBLE)");
  }
  w.ode_thread = std::this_thread::get_id();
  w.Build();
  const core::ConfigVector q0 = PlaceOnGround(desc, core::JointVector::Zero());
  const core::Status s = SetState(q0, core::VelocityVector::Zero());
  (void)s;  // q0 is valid by construction
}

World::~World() {
  if (impl_ && impl_->world != nullptr) {
    Impl& w = *impl_;
    dJointGroupDestroy(w.contact_group);
    for (int c = 0; c < w.desc.num_collisions; ++c) dGeomDestroy(w.geom[static_cast<std::size_t>(c)]);
    for (int k = 0; k < w.cfg.num_obstacles; ++k) dGeomDestroy(w.obstacle_geom[static_cast<std::size_t>(k)]);
    dGeomDestroy(w.ground);
    dSpaceDestroy(w.robot_space);
    dSpaceDestroy(w.obstacle_space);
    dWorldDestroy(w.world);  // destroys bodies and joints
    ReleaseOde();
  }
}

core::Status World::SetState(const core::ConfigVector& q_in, const core::VelocityVector& v_in) noexcept {
  Impl& w = *impl_;
  w.error[0] = '\0';
  for (int i = 0; i < core::kNq; ++i)
    if (!std::isfinite(q_in[i])) {
      w.SetError("SetState: q[%d] = %g is not finite", i, q_in[i]);
      return core::Status::kInvalidInput;
    }
  for (int i = 0; i < core::kNv; ++i)
    if (!std::isfinite(v_in[i])) {
      w.SetError("SetState: v[%d] = %g is not finite", i, v_in[i]);
      return core::Status::kInvalidInput;
    }
  const double qn = q_in.segment<4>(3).norm();
  if (!(std::fabs(qn - 1.0) <= 1e-6)) {
    w.SetError("SetState: q[3..6] (quaternion x y z w) has norm %.9g; must be 1 (within 1e-6)", qn);
    return core::Status::kInvalidInput;
  }
  core::ConfigVector q = q_in;
  core::VelocityVector v = v_in;
  q.segment<4>(3) /= qn;
  for (int k = 0; k < core::kNumFeet; ++k) {
    q[7 + core::kKneeJp[static_cast<std::size_t>(k)]] = q[7 + core::kKneeJd[static_cast<std::size_t>(k)]];
    v[6 + core::kKneeJp[static_cast<std::size_t>(k)]] = v[6 + core::kKneeJd[static_cast<std::size_t>(k)]];
  }
  if (w.cfg.fixed_base) v.head<6>().setZero();
  LinkStates s;
  ComputeLinkStates(w.desc, q, v, &s);
  w.PlaceBodies(s);
  w.foot_force = {Vec3::Zero(), Vec3::Zero()};  // no physics step at this state yet
  w.AnchorKnees();
  w.WeldBase();
  w.MoveObstacles(time());
  w.UpdateMeasurements(true);
  w.UpdateClearance();
  return core::Status::kOk;
}

core::Status World::SetCommand(const core::JointCommandSet& cmd) noexcept {
  Impl& w = *impl_;
  w.error[0] = '\0';
  for (int a = 0; a < core::kNumActuated; ++a) {
    const auto& c = cmd.joint[static_cast<std::size_t>(a)];
    const char* name =
        w.desc.joints[static_cast<std::size_t>(core::kActuatedJoint[static_cast<std::size_t>(a)])].name.chars.data();
    const struct {
      const char* field;
      double value;
      bool non_negative;
      const char* unit;
    } fields[] = {{"tau_ff", c.tau_ff, false, "N m"},
                  {"q_des", c.q_des, false, "rad"},
                  {"qd_des", c.qd_des, false, "rad/s"},
                  {"kp", c.kp, true, "N m/rad"},
                  {"kd", c.kd, true, "N m s/rad"}};
    for (const auto& f : fields) {
      if (!std::isfinite(f.value) || (f.non_negative && f.value < 0.0)) {
        w.SetError("SetCommand: joint[%d] (%s).%s = %g; allowed: %s [%s]", a, name, f.field, f.value,
                   f.non_negative ? "finite and >= 0" : "finite", f.unit);
        return core::Status::kInvalidInput;
      }
    }
  }
  w.command = cmd;
  return core::Status::kOk;
}

core::Status World::Step() noexcept {
  Impl& w = *impl_;
  if (std::this_thread::get_id() != w.ode_thread) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    w.ode_thread = std::this_thread::get_id();
  }
  const bool quick = w.cfg.stepper == Stepper::kQuickStep;
  if (quick) dRandSetSeed(w.rand_state);
  const double t0 = time();
  bool touched = false;
  for (int i = 0; i < w.cfg.substeps; ++i) {
    const double t = t0 + i * w.dt;
    w.MoveObstacles(t);
    w.ApplyPushes(t);
    w.ApplyDrivers();
    w.Collide();
    if (quick)
      dWorldQuickStep(w.world, w.dt);
    else
      dWorldStep(w.world, w.dt);
    for (int g = 0; g < w.desc.num_collisions && !touched; ++g)
      for (int k = 0; k < w.cfg.num_obstacles; ++k)
        if (w.touching_now[static_cast<std::size_t>(g)][static_cast<std::size_t>(k)]) touched = true;
    w.AfterPhysicsStep();
  }
  if (quick) w.rand_state = dRandGetSeed();
  ++w.steps;
  if (touched) ++w.contact_ticks;
  // The robot's own links do not collide in this model (no contact joints between them): count the control steps
  // whose foot boxes overlap, which the real robot could not do.
  if (dCollide(w.geom[static_cast<std::size_t>(w.foot_geom[0])], w.geom[static_cast<std::size_t>(w.foot_geom[1])], 1,
               &w.scratch[0].geom, sizeof(dContact)) > 0)
    ++w.foot_overlap_ticks;
  w.UpdateMeasurements(false);
  w.UpdateClearance();
  if (touched) w.min_clearance = 0.0;
  const dReal* p = dBodyGetPosition(w.body[0]);
  if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) return core::Status::kSolverFailure;
  return core::Status::kOk;
}

double World::time() const noexcept { return static_cast<double>(time_ns()) * 1e-9; }
std::int64_t World::time_ns() const noexcept { return impl_->steps * impl_->step_ns; }
std::int64_t World::step_ns() const noexcept { return impl_->step_ns; }
std::int64_t World::step_count() const noexcept { return impl_->steps; }

GroundTruth World::ground_truth() const noexcept {
  const Impl& w = *impl_;
  GroundTruth gt;
  gt.t = time();
  dBodyID b = w.body[0];
  const Mat3 R = FromOde(dBodyGetRotation(b));
  const Vec3 c_W = R * w.desc.bodies[0].com;
  const Vec3 p_WB = V3(dBodyGetPosition(b)) - c_W;
  const Vec3 w_W = V3(dBodyGetAngularVel(b));
  const Vec3 v_WB = V3(dBodyGetLinearVel(b)) - w_W.cross(c_W);
  const dReal* quat = dBodyGetQuaternion(b);  // (w x y z)
  const double qn = std::sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3]);
  gt.q.head<3>() = p_WB;
  gt.q.segment<4>(3) = Eigen::Vector4d(quat[1], quat[2], quat[3], quat[0]) / qn;
  gt.v.segment<3>(0) = R.transpose() * v_WB;
  gt.v.segment<3>(3) = R.transpose() * w_W;
  for (int j = 0; j < core::kNumJoints; ++j) {
    gt.q[7 + j] = dJointGetHingeAngle(w.hinge[static_cast<std::size_t>(j)]);
    gt.v[6 + j] = dJointGetHingeAngleRate(w.hinge[static_cast<std::size_t>(j)]);
  }
  for (int k = 0; k < core::kNumFeet; ++k) {
    gt.knee_jp[static_cast<std::size_t>(k)] = gt.q[7 + core::kKneeJp[static_cast<std::size_t>(k)]];
    gt.knee_jd[static_cast<std::size_t>(k)] = gt.q[7 + core::kKneeJd[static_cast<std::size_t>(k)]];
  }
  gt.foot_force_W = w.foot_force;
  double m = 0.0;
  Vec3 mc = Vec3::Zero();
  Vec3 mv = Vec3::Zero();
  for (int i = 0; i < core::kNumBodies; ++i) {
    const double mi = w.body_mass[static_cast<std::size_t>(i)];
    m += mi;
    mc += mi * V3(dBodyGetPosition(w.body[static_cast<std::size_t>(i)]));
    mv += mi * V3(dBodyGetLinearVel(w.body[static_cast<std::size_t>(i)]));
  }
  gt.com_W = mc / m;
  gt.com_velocity_W = mv / m;
  gt.linear_momentum_W = mv;
  gt.base_height = p_WB.z();
  gt.torso_tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  gt.num_obstacles = w.cfg.num_obstacles;
  for (int k = 0; k < w.cfg.num_obstacles; ++k)
    gt.obstacle_p_W[static_cast<std::size_t>(k)] = V3(dBodyGetPosition(w.obstacle_body[static_cast<std::size_t>(k)]));
  return gt;
}

const core::JointSample& World::joints() const noexcept { return impl_->joints; }
const core::ImuSample& World::imu() const noexcept { return impl_->imu; }
const core::JointCommandSet& World::command() const noexcept { return impl_->command; }

core::ObstacleSet World::obstacle_states(double t) const noexcept {
  const Impl& w = *impl_;
  core::ObstacleSet set;
  set.t = t;
  set.count = w.cfg.num_obstacles;
  for (int k = 0; k < w.cfg.num_obstacles; ++k) {
    const auto& o = w.cfg.obstacles[static_cast<std::size_t>(k)];
    auto& s = set.obstacle[static_cast<std::size_t>(k)];
    s.id = static_cast<std::uint8_t>(k);
    s.shape = o.shape;
    s.size = o.size;
    s.p_WO = w.ObstaclePosition(k, t);
    const bool moving = o.move_duration_s > 0.0 && t >= o.move_start_s && t < o.move_start_s + o.move_duration_s;
    s.v_WO = moving ? Vec3((o.stop_W - o.start_W) / o.move_duration_s) : Vec3::Zero();
  }
  return set;
}

int World::collision_count() const noexcept { return impl_->collision_count; }
std::int64_t World::contact_ticks() const noexcept { return impl_->contact_ticks; }
std::int64_t World::foot_overlap_ticks() const noexcept { return impl_->foot_overlap_ticks; }
double World::min_clearance() const noexcept { return impl_->min_clearance; }
int World::contact_overflows() const noexcept { return impl_->contact_overflows; }

double World::total_mass() const noexcept {
  double m = 0.0;
  for (const double mi : impl_->body_mass) m += mi;
  return m;
}

core::Transform World::body_pose(int i) const noexcept {
  const Impl& w = *impl_;
  dBodyID b = w.body[static_cast<std::size_t>(i)];
  core::Transform X;
  X.R = FromOde(dBodyGetRotation(b));
  X.p = V3(dBodyGetPosition(b)) - X.R * w.desc.bodies[static_cast<std::size_t>(i)].com;
  return X;
}

const core::RobotDescription& World::description() const noexcept { return impl_->desc; }
const WorldConfig& World::config() const noexcept { return impl_->cfg; }
std::string_view World::last_error() const noexcept { return std::string_view(impl_->error); }

}  // namespace strider::sim
