// SPDX-License-Identifier: MIT
// strider-sim: the full controller against the in-process ODE HAL; runs a scenario and writes summary.json, the
// per-tick log and the footstep table to --out.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/mpc/mpc_solver.hpp"
#include "firmware/sim/campaign.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/data_dir.hpp"
#include "firmware/loaders/flight_log.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "control/locomotion/controller.hpp"
#include "control/locomotion/standing_configuration.hpp"
#include "firmware/runtime/fault_json.hpp"
#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/link_json.hpp"
#include "firmware/runtime/log_flags.hpp"
#include "firmware/runtime/log_sink.hpp"
#include "firmware/runtime/mpc_runtime.hpp"
#include "firmware/runtime/planner_request_text.hpp"
#include "firmware/runtime/startup.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "firmware/runtime/rt_setup.hpp"
#include "firmware/runtime/solver_json.hpp"
#include "firmware/loaders/scenario.hpp"
#include "firmware/loaders/scenario_world.hpp"
#include "firmware/runtime/timing_stats.hpp"
#include "firmware/loaders/version.hpp"
#include "hal/lcm/lcm_comms.hpp"
#include "hal/lcm/link_mailbox.hpp"
#include "hal/lcm/protocol.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/scripted_operator_link.hpp"
#include "sim_hal/sim_hal.hpp"
#include "sim_hal/world/world.hpp"

namespace strider::firmware {
namespace {

namespace fs = std::filesystem;

RtLoop* g_loop = nullptr;
void OnStopSignal(int) {
  if (g_loop != nullptr) g_loop->RequestExit();  // an atomic store: async-signal-safe
}

/// Ground-truth observer: fills the simulator columns of the log and the scenario outcome.
class SimObserver final : public TickObserver {
 public:
  SimObserver(sim::World& world, const Scenario& scenario, bool use_truth, std::size_t expected_solves)
      : world_(world), scenario_(scenario), use_truth_(use_truth) {
    mpc_iterations_.reserve(expected_solves + 64);  // no allocation inside the loop
    const double c = std::cos(scenario.walk.heading_rad), s = std::sin(scenario.walk.heading_rad);
    heading_ = core::Vec3(c, s, 0.0);
    truth_state_ = Truth(world.ground_truth());
  }

  void OnTick(std::uint64_t, double t, Mode mode, LogRecord* rec) noexcept override {
    const sim::GroundTruth gt = world_.ground_truth();
    truth_state_ = Truth(gt);
    TruthRecord& tr = rec->truth;
    tr.cycle = rec->state.cycle;
    Put3(tr.base, gt.q.head<3>());
    for (int i = 0; i < 4; ++i) tr.quat[i] = static_cast<float>(gt.q(3 + i));
    const core::Quat qb(gt.q(6), gt.q(3), gt.q(4), gt.q(5));
    Put3(tr.vel, qb.normalized() * gt.v.head<3>());
    Put3(tr.com, gt.com_W);
    for (std::size_t f = 0; f < 2; ++f) Put3(tr.foot[f], world_.body_pose(f == 0 ? 7 : 14) * kSoleInAnkle);
    const core::ObstacleSet obs = world_.obstacle_states(gt.t);
    tr.obstacles = static_cast<std::uint8_t>(std::min(obs.count, kLogObstacles));
    for (int i = 0; i < kLogObstacles; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (i < obs.count) Put3(tr.obstacle[k], obs.obstacle[k].p_WO);
      else tr.obstacle[k][0] = tr.obstacle[k][1] = tr.obstacle[k][2] = 0.0F;
    }
    tr.clearance = static_cast<float>(obs.count > 0 ? world_.min_clearance() : -1.0);
    rec->has_truth = true;
    if (!fell_ && (gt.base_height < 0.5 || gt.torso_tilt > M_PI / 4.0)) {
      fell_ = true;
      fell_at_ = t;
    }
    if (scenario_.goal_x_m && heading_.dot(gt.q.head<3>()) >= *scenario_.goal_x_m) goal_reached_ = true;
    if (rec->state.mpc_solved) {
      mpc_ms_.Add(static_cast<double>(rec->timing.mpc_solve_ms));
      if (mpc_iterations_.size() < mpc_iterations_.capacity()) mpc_iterations_.push_back(rec->state.mpc_iterations);
    }
    const core::Vec3 est(rec->state.est[0], rec->state.est[1], rec->state.est[2]);
    max_est_error_ = std::max(max_est_error_, (est - gt.q.head<3>()).norm());
    if (mode == Mode::kWalk) walked_ = true;
    if (end_ != nullptr) CheckSettled(t, mode);
    final_base_ = gt.q.head<3>();
    final_base_est_ = est;
    final_yaw_ = std::atan2(2.0 * (qb.w() * qb.z() + qb.x() * qb.y()), 1.0 - 2.0 * (qb.y() * qb.y() + qb.z() * qb.z()));
  }
  const core::RobotState* Truth() noexcept override { return use_truth_ ? &truth_state_ : nullptr; }

  static core::RobotState Truth(const sim::GroundTruth& gt) {
    core::RobotState s;
    s.t = gt.t;
    s.q = gt.q;
    s.v = gt.v;
    return s;
  }

  // The sole frame in the ankle_ie body (URDF l/r_foot_contact).
  static inline const core::Vec3 kSoleInAnkle = core::Vec3(0, 0, -0.0877995);

  /// end_when_settled_s: ask `loop` to exit `after_s` after the walk is over (the controller idle after walking, or
  /// damping) with every scenario obstacle at rest. @rt init-only
  void EndWhenSettled(RtLoop* loop, const locomotion::Controller* controller, double after_s) {
    end_ = loop;
    controller_ = controller;
    end_after_s_ = after_s;
    obstacles_rest_s_ = 0.0;
    for (const ObstacleSpec& ob : scenario_.obstacles)
      obstacles_rest_s_ = std::max(obstacles_rest_s_, ob.move_start_s + ob.move_duration_s);
  }
  bool fell() const { return fell_; }
  double fell_at() const { return fell_at_; }
  bool goal_reached() const { return goal_reached_; }
  const TimingStats& mpc_ms() const { return mpc_ms_; }
  /// Quantile q in [0, 1] of the completed solves' Ipopt iterations (nearest rank).
  double mpc_iterations_quantile(double q) const {
    if (mpc_iterations_.empty()) return 0.0;
    std::vector<int> v = mpc_iterations_;
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - (q > 0.0 ? 1 : 0);
    const auto i = std::min(k, v.size() - 1);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
    return v[i];
  }
  double max_estimation_error() const { return max_est_error_; }
  const core::Vec3& final_base() const { return final_base_; }
  double final_yaw() const { return final_yaw_; }
  const core::Vec3& final_base_est() const { return final_base_est_; }

 private:
  void CheckSettled(double t, Mode mode) noexcept {
    const locomotion::WalkStatus& ws = controller_->walk_status();
    if (ws.phase != locomotion::WalkPhase::kIdle) walk_started_ = true;
    const bool over = mode == Mode::kDamping || (walk_started_ && ws.phase == locomotion::WalkPhase::kIdle);
    if (!over || t < obstacles_rest_s_) {
      settled_at_ = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    if (std::isnan(settled_at_)) settled_at_ = t;
    if (t - settled_at_ >= end_after_s_) end_->RequestExit();
  }

  sim::World& world_;
  const Scenario& scenario_;
  RtLoop* end_ = nullptr;
  const locomotion::Controller* controller_ = nullptr;
  double end_after_s_ = 0.0;
  double obstacles_rest_s_ = 0.0;
  bool walk_started_ = false;
  double settled_at_ = std::numeric_limits<double>::quiet_NaN();
  bool use_truth_;
  core::RobotState truth_state_;
  core::Vec3 heading_ = core::Vec3::UnitX();
  bool fell_ = false;
  double fell_at_ = -1.0;
  bool goal_reached_ = false;
  bool walked_ = false;
  TimingStats mpc_ms_;
  std::vector<int> mpc_iterations_;
  double max_est_error_ = 0.0;
  core::Vec3 final_base_ = core::Vec3::Zero();
  double final_yaw_ = 0.0;
  core::Vec3 final_base_est_ = core::Vec3::Zero();
};

/// Real-time pacing of the simulation: loop time is the wall clock; SleepUntil() first steps the world up to the
/// deadline (the simulated plant runs inside the RT thread's sleep), then sleeps to it.
class RealtimeSimClock final : public hal::Clock {
 public:
  explicit RealtimeSimClock(sim::World& world) : world_(world), t0_(mono_.now_ns()) {}
  /// Loop time 0 is now: call right before RtLoop::Run, after the thread set-up (mlockall and the stack prefault
  /// take seconds on a loaded machine; the world must not run ahead of the loop by that much). @rt init-only
  void Restart() noexcept { t0_ = mono_.now_ns() - world_.time_ns(); }
  std::int64_t now_ns() const noexcept override { return mono_.now_ns() - t0_; }
  void SleepUntil(std::int64_t t_ns) noexcept override {
    while (world_.time_ns() + world_.step_ns() / 2 < t_ns)
      if (world_.Step() != core::Status::kOk) break;
    mono_.SleepUntil(t0_ + t_ns);
  }

 private:
  sim::World& world_;
  hal::MonotonicClock mono_;
  std::int64_t t0_;
};

/// Lockstep: every MPC and planner solve with its measured and modelled time (the latency models' calibration
/// data, tools/calibrate_latency.py).
void WriteSolveTables(const std::string& out, const ControllerStack& stack) {
  if (const LockstepMpcClient* m = stack.has_mpc_runtime() ? stack.mpc_runtime_const().lockstep() : nullptr) {
    std::ofstream o(out + "/mpc_solves.csv");
    o << "t_snapshot,t_start,wall_ms,modelled_ms,iterations,factorizations,backsolves,outcome\n";
    for (const LockstepSolveRecord& r : m->records())
      o << r.t_snapshot << ',' << r.t_start << ',' << r.wall_ms << ',' << r.modelled_ms << ',' << r.work.iterations
        << ',' << r.work.factorizations << ',' << r.work.backsolves << ',' << core::ToString(r.outcome) << '\n';
  }
  if (const LockstepPlannerClient* p = stack.planner_runtime().lockstep()) {
    std::ofstream o(out + "/planner_solves.csv");
    o << "t_request,t_start,wall_us,modelled_us,iterations,inner_iterations,safe\n";
    for (const LockstepPlanRecord& r : p->records())
      o << r.t_request << ',' << r.t_start << ',' << r.wall_us << ',' << r.modelled_us << ',' << r.iterations << ','
        << r.inner_iterations << ',' << (r.safe ? 1 : 0) << '\n';
  }
}

/// Lockstep: the captured planner requests with the longest modelled latency, hardest first, as YAML documents
/// (BM_FootstepPlanHard's fixtures, tests/bench/fixtures/README.md).
void WritePlannerRequests(const std::string& path, const ControllerStack& stack, const std::string& origin) {
  const LockstepPlannerClient* p = stack.planner_runtime().lockstep();
  if (p == nullptr) throw core::ConfigError("--dump-planner-requests: lockstep only (not with --realtime)");
  std::vector<const CapturedPlannerRequest*> v;
  for (int i = 0; i < p->num_captured(); ++i) v.push_back(&p->captured()[static_cast<std::size_t>(i)]);
  std::stable_sort(v.begin(), v.end(), [](const auto* a, const auto* b) { return a->modelled_us > b->modelled_us; });
  std::ofstream o(path);
  if (!o) throw core::ConfigError("--dump-planner-requests: cannot create '" + path + "'");
  for (std::size_t k = 0; k < v.size(); ++k) {
    const PlannerRequestSolveInfo info{v[k]->iterations, v[k]->inner_iterations, v[k]->modelled_us, v[k]->wall_us,
                                       v[k]->safe};
    o << "---\n"
      << PlannerRequestToText(v[k]->request, &info, origin + ", rank " + std::to_string(k + 1) + " by modelled latency");
  }
}

/// The operator link of a run: the scenario's `commands:` (scripted, loop time) or LCM (--lcm-url, real time).
struct OperatorSide {
  std::unique_ptr<hal::ScriptedOperatorLink> scripted;
  std::unique_ptr<hal::lcm::LinkMailbox> mailbox;
  std::unique_ptr<hal::lcm::LcmObstacleSource> obstacles;  ///< --lcm-url: STRIDER_OBSTACLES replaces the world's
  std::unique_ptr<hal::lcm::LcmComms> comms;
  hal::OperatorLink* link() const {
    return scripted ? static_cast<hal::OperatorLink*>(scripted.get()) : mailbox.get();
  }
};

/// Opens the link the flags and the scenario ask for (none: nullptr link). With LCM, obstacles come from
/// STRIDER_OBSTACLES (stamped into the loop's time by `loop_clock`), as on the robot: the simulated world's
/// obstacles stay physical (they collide) but the controller sees only what perception publishes.
/// @throws core::ConfigError naming the flag, the key file or commands[i]. @rt init-only
OperatorSide OpenOperatorLink(const Cli& cli, const Scenario& scenario, bool realtime, const hal::Clock& loop_clock) {
  OperatorSide o;
  const bool lcm = cli.given("--lcm-url");
  if ((cli.given("--key-file") || cli.given("--lcm-log")) && !lcm)
    throw UsageError{"strider-sim: --key-file and --lcm-log need --lcm-url URL"};
  if (lcm && !realtime)
    throw UsageError{"strider-sim: --lcm-url needs --realtime (lockstep runs take a scenario's commands: list)"};
  if (lcm && !scenario.commands.empty())
    throw UsageError{"strider-sim: --lcm-url and the scenario's commands: list exclude each other (" +
                     scenario.source + ")"};
  if (lcm) {
    hal::lcm::CommsConfig cc;
    cc.url = cli.str("--lcm-url");
    if (cli.given("--key-file")) cc.key_file = cli.str("--key-file");
    if (cli.given("--lcm-log")) cc.log_file = cli.str("--lcm-log");
    o.mailbox = std::make_unique<hal::lcm::LinkMailbox>();
    o.obstacles = std::make_unique<hal::lcm::LcmObstacleSource>(loop_clock, cc.limits.obstacle_max_age_s,
                                                                &hal::lcm::MonotonicNowNs);
    o.comms = std::make_unique<hal::lcm::LcmComms>(cc, *o.mailbox, o.obstacles.get());
    if (!scenario.obstacles.empty() && !cli.on("--quiet"))
      std::fprintf(stderr, "strider-sim: note: with --lcm-url the controller sees the obstacles published on %s, "
                           "not the scenario's (they stay in the world)\n", hal::lcm::kObstacleChannel);
    if (!o.comms->has_key())
      std::fprintf(stderr, "strider-sim: no --key-file: every operator command is rejected (no_key); the robot "
                           "stands and publishes telemetry\n");
  } else if (!scenario.commands.empty()) {
    o.scripted = std::make_unique<hal::ScriptedOperatorLink>();
    core::RejectReason why = core::RejectReason::kNone;
    const int bad = o.scripted->Load(scenario.commands.data(), static_cast<int>(scenario.commands.size()),
                                     hal::OperatorLimits{}, &why);
    if (bad >= 0)
      throw core::ConfigError(scenario.source + ": commands[" + std::to_string(bad) + "] refused: " +
                              hal::lcm::ToString(why));
  }
  return o;
}

/// summary.json's "operator" object (only when there is a link) and operator_events.csv (scripted link).
void OperatorJson(JsonWriter& j, const OperatorSide& o, const RtLoop& loop, const locomotion::Controller& c,
                  const std::string& out) {
  const OperatorStats& s = loop.operator_stats();
  const locomotion::WalkStatus& w = c.walk_status();
  j.BeginObject("operator");
  j.String("link", o.scripted ? "scripted" : "lcm");
  OperatorCountersJson(j, s, w);
  j.Bool("walk_goal_reached", w.goal_reached);
  j.Numbers("walk_goal", {w.goal.x(), w.goal.y(), w.goal.z()});
  j.Number("walk_goal_distance_m", w.goal_distance_m);
  if (o.scripted) {
    j.Integer("telemetry_kept", static_cast<long long>(o.scripted->telemetry_kept()));
    j.Integer("event_drops", static_cast<long long>(o.scripted->event_drops()));
    std::ofstream f(out + "/operator_events.csv");
    f << "t,cycle,kind,code,value,command_seq\n";
    for (std::size_t i = 0; i < o.scripted->events(); ++i) {
      const core::OperatorEvent& e = o.scripted->event(i);
      f << e.t_s << ',' << e.cycle << ',' << static_cast<int>(e.kind) << ',' << e.code << ',' << e.value << ','
        << e.command_seq << '\n';
    }
  } else if (o.comms) {
    LinkJson(j, *o.comms, o.obstacles.get(), s);
  }
  j.EndObject();
}

void WriteFootsteps(const std::string& path, const locomotion::Controller& c) {
  std::ofstream o(path);
  o << "kind,index,foot,x,y,z,yaw,t_touchdown,t_liftoff\n";
  auto dump = [&o](const char* kind, const core::ContactPlan& p) {
    for (int i = 0; i < p.count; ++i) {
      const auto& k = p.contact[static_cast<std::size_t>(i)];
      o << kind << ',' << i << ',' << int{k.foot} << ',' << k.p_WS.x() << ',' << k.p_WS.y() << ',' << k.p_WS.z()
        << ',' << k.yaw << ',' << (std::isfinite(k.t_touchdown) ? k.t_touchdown : -1.0) << ','
        << (std::isfinite(k.t_liftoff) ? k.t_liftoff : -1.0) << '\n';
    }
  };
  dump("nominal", c.nominal_plan());
  dump("planned", c.planned_plan());
}

int Main(int argc, char** argv) {
  Cli cli("strider-sim", "Runs the Strider controller against the ODE simulation of DRACO3 (lockstep by default).");
  cli.AddString("--scenario", "NAME|FILE", "built-in scenario (stand, walk, push, obstacle) or a scenario file", "stand");
  cli.AddString("--out", "DIR",
                "run directory: summary.json, the flight log (log-*.sfl), log.csv, timing.csv, footsteps.csv", "");
  cli.AddString("--log-root", "ROOT",
                "write the flight log into a new run directory under ROOT (never overwrites; ROOT/latest) "
                "instead of --out");
  cli.AddSwitch("--no-csv", "do not convert the flight log into log.csv / timing.csv after the run");
  {
    LogFlagDefaults d;
    d.log_rate_hz = 0.0;  // simulation runs are short: every tick (log.csv as before)
    d.budget_mb = 4096.0;
    d.min_free_mb = 256.0;
    AddLogFlags(&cli, d);
  }
  cli.AddString("--config", "FILE", kConfigFlagHelp, "");
  cli.AddString("--model", "FILE", "robot model file (URDF)", DataDir() + "/robot/draco3.urdf");
  cli.AddInt("--seed", 0, 4294967295LL, "seed of the simulation's random processes (IMU noise)", 1);
  cli.AddDouble("--duration", 0.0, 3600.0, "override the scenario duration [s] (0: the scenario's)", 0.0);
  cli.AddSwitch("--ground-truth", "feed the controller the simulator's state instead of the estimator's");
  cli.AddSwitch("--imu-noise", "add seeded IMU noise and bias");
  cli.AddSwitch("--realtime", "pace by the wall clock with the RT, MPC and log threads (default: lockstep)");
  cli.AddInt("--priority", 0, 99, "--realtime: SCHED_FIFO priority of the RT loop (0: none; MPC gets half)", 80);
  cli.AddInt("--cpu", -1, 255, "--realtime: pin the RT loop to this CPU (-1: no pinning; the MPC takes the next)", -1);
  cli.AddSwitch("--require-rt", "--realtime: refuse to run unless memory locking and SCHED_FIFO are granted");
  cli.AddString("--campaign", "FILE", "run a robustness campaign (firmware/campaigns/*.yaml) instead of one scenario");
  cli.AddString("--shard", "K/N", "with --campaign: run only the runs (push map: cells) i with i % N == K-1");
  cli.AddString("--campaign-merge", "DIR...",
                "merge shard output directories (--campaign --shard) into --out DIR, as one unsharded campaign");
  cli.AddString("--lcm-url", "URL",
                "--realtime: run the operator link over LCM (commands in, telemetry and events out; hal/lcm/README.md)");
  cli.AddString("--key-file", "FILE",
                "with --lcm-url: the robot's operator key (32 bytes, mode 0600); without it every command is rejected");
  cli.AddString("--lcm-log", "FILE", "with --lcm-url: write every message of the link to an LCM log");
  cli.AddSwitch("--quiet", "print only errors");
  cli.AddString("--dump-planner-requests", "FILE",
                "lockstep: write the 8 planner requests with the longest modelled latency (YAML, hardest first)");
  for (int i = 1; i < argc; ++i)  // a variable number of directories: parsed by the merge itself
    if (std::string(argv[i]) == "--campaign-merge") return CampaignMergeMain(argc, argv);
  if (!cli.Parse(argc, argv, VersionText("strider-sim"))) return 0;
  if (cli.given("--shard") && !cli.given("--campaign")) throw UsageError{"strider-sim: --shard needs --campaign FILE"};

  if (cli.given("--campaign")) {
    const Shard shard = cli.given("--shard") ? ParseShard(cli.str("--shard")) : Shard{};
    CampaignSpec spec = LoadCampaign(cli.str("--campaign"));
    if (cli.given("--config")) {  // every run gets it; checked here so a bad file fails before 100 runs do
      spec.config = fs::absolute(cli.str("--config")).string();
      (void)LoadRobotSetup(cli.str("--model"), spec.config);
    }
    const std::string out = cli.given("--out") ? cli.str("--out") : "out/" + spec.name;
    std::error_code ec;
    const std::string self = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec) throw core::ConfigError("cannot find this executable (/proc/self/exe): " + ec.message());
    const int rc = RunCampaign(spec, self, out, cli.on("--quiet"), shard);
    if (rc == 0) RunCampaignPlots(out, cli.on("--quiet"));
    return rc;
  }

  TuneMalloc();
  const Scenario scenario = LoadScenario(cli.str("--scenario"));
  const RobotSetup setup = LoadRobotSetup(cli.str("--model"), cli.str("--config"));
  const core::RobotDescription& desc = setup.desc;
  const ControllerParams& params = setup.params;
  const double duration = cli.num("--duration") > 0.0 ? cli.num("--duration") : scenario.duration_s;
  const std::string out = cli.given("--out") ? cli.str("--out") : "out/" + scenario.name;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw core::ConfigError("--out: cannot create '" + out + "': " + ec.message());

  // Controller, MPC, loop. Lockstep: the MPC is solved synchronously at its snapshot instants (MpcRuntime). Real
  // time: the MPC worker thread, the log worker thread, and the loop on a SCHED_FIFO thread when granted.
  const bool realtime = cli.on("--realtime");
  if (realtime && cli.given("--dump-planner-requests"))
    throw UsageError{"strider-sim: --dump-planner-requests is lockstep only (not with --realtime)"};
  StackOptions so;
  so.threaded_mpc = realtime;
  so.lockstep = !realtime;
  so.duration_s = duration;
  so.initial_damping_s = 0.002;  // the simulated robot starts standing: pass through DAMPING (INIT -> DAMPING -> STAND)
  so.walk_after_stand = scenario.walk.enabled || !scenario.pushes.empty() || !scenario.obstacles.empty();
  // On the heap: the stack (controller, planner, MPC workspaces) is ~1 MB, too much for a frame under ASan.
  const auto stack_owner = std::make_unique<ControllerStack>(setup, &scenario, so);
  ControllerStack& stack = *stack_owner;
  locomotion::MpcClient& mpc_client = stack.mpc_client();
  mpc::MpcWorker& worker = stack.mpc_runtime().worker();
  locomotion::Controller& controller = stack.controller();

  // World.
  sim::WorldConfig wc;
  wc.step_s = 1.0 / params.rate_hz;
  wc.seed = static_cast<std::uint64_t>(cli.integer("--seed"));
  wc.imu.enabled = cli.on("--imu-noise");
  AddScenarioEvents(scenario, &wc);
  sim::World world(desc, wc);
  const core::ConfigVector q0 = locomotion::NominalStandingConfiguration(controller.model(), params.posture);
  const core::VelocityVector v0 = core::VelocityVector::Zero();
  if (world.SetState(q0, v0) != core::Status::kOk)
    throw core::ConfigError("simulation: cannot place the robot: " + std::string(world.last_error()));
  sim::SimHal sim_hal(world);
  (void)sim_hal.joints().Enable();

  LogSink log;
  {
    LogOptions lo = LogOptionsFromFlags(cli);
    lo.program = "strider-sim";
    if (cli.given("--log-root")) lo.root = cli.str("--log-root");
    else lo.run_dir = out;
    lo.rate_hz = params.rate_hz;
    lo.lockstep = !realtime;
    lo.fsync_s = realtime ? 2.0 : 0.0;
    lo.truth = true;
    lo.info = {{"version", VersionText("strider-sim").substr(0, VersionText("strider-sim").find('\n'))},
               {"scenario", scenario.name}, {"seed", std::to_string(cli.integer("--seed"))},
               {"duration_s", std::to_string(duration)}};
    log.Open(lo);
  }
  const auto expected_solves = static_cast<std::size_t>(duration / params.mpc.dt) + 16;
  SimObserver observer(world, scenario, cli.on("--ground-truth"), expected_solves);
  RealtimeSimClock rt_clock(world);
  const OperatorSide op = OpenOperatorLink(cli, scenario, realtime, rt_clock);
  hal::ObstacleSource& obstacle_source =
      op.obstacles ? static_cast<hal::ObstacleSource&>(*op.obstacles) : sim_hal.obstacles();
  const hal::Hal hal = realtime ? hal::Hal{sim_hal.joints(), sim_hal.imu(), obstacle_source, rt_clock}
                                : sim_hal.hal();
  RtLoop loop(hal, controller, desc, stack.loop_config(), &log, &observer);
  loop.SetOperatorLink(op.link());
  if (scenario.end_when_settled_s) {
    if (realtime) throw UsageError{"strider-sim: end_when_settled_s (scenario key) is lockstep only (not with --realtime)"};
    observer.EndWhenSettled(&loop, &controller, *scenario.end_when_settled_s);
  }
  if (!cli.on("--quiet"))
    std::printf("strider-sim: scenario '%s' (%.1f s, %s), output in %s\n", scenario.name.c_str(), duration,
                realtime ? "real time" : "lockstep", out.c_str());
  int rc = 0;
  RtGrant grant;
  if (realtime) {
    // ODE sizes its stepping arena at the first step: take it here, before the loop, as strider-jitter does
    // (the loop counts every allocation of the RT thread in real time, the plant step included).
    (void)world.Step();
    const int prio = static_cast<int>(cli.integer("--priority"));
    const int cpu = static_cast<int>(cli.integer("--cpu"));
    RtRequest req;
    req.priority = prio;
    req.cpu = cpu;
    bool refused = false;
    log.StartWorker();
    if (op.comms) op.comms->Start();
    if (worker.Start() != core::Status::kOk) throw core::ConfigError("mpc: cannot start the worker thread");
    const RtGrant mpc_grant = SetUpThread(static_cast<std::uint64_t>(worker.thread().native_handle()), prio / 2,
                                          cpu >= 0 ? cpu + 1 : -1);
    g_loop = &loop;  // SIGTERM / SIGINT end a real-time run after the tick (the summary is written)
    InstallStopSignals(OnStopSignal);
    std::thread rt([&] {
      grant = SetUpRealtimeThread(req);
      if (cli.on("--require-rt") && !grant.all_granted(req)) {
        refused = true;
        return;
      }
      rt_clock.Restart();
      rc = loop.Run();
    });
    rt.join();
    g_loop = nullptr;
    if (op.comms) op.comms->Stop();
    worker.Stop();
    stack.StopPlanner();
    if (!cli.on("--quiet") || refused) {
      std::printf("strider-sim: RT loop thread: %s\n", grant.Describe().c_str());
      std::printf("strider-sim: MPC thread: %s\n", mpc_grant.Describe().c_str());
      if (!grant.errors.empty()) std::printf("strider-sim: refused: %s", grant.errors.c_str());
    }
    if (refused) {
      log.Stop("refused: no real-time privileges");
      throw core::ConfigError("--require-rt: real-time privileges were not granted (" + grant.Describe() +
                              "); run as root or with CAP_SYS_NICE/CAP_IPC_LOCK and RLIMIT_RTPRIO/MEMLOCK");
    }
  } else {
    rc = loop.Run();
  }
  log.Stop(rc == 0 ? "closed" : "closed after a fault");
  // log.csv / timing.csv: the flight log converted by the reader strider-log csv uses.
  if (!cli.on("--no-csv")) {
    flog::RunFiles files;
    std::string err;
    if (!flog::RunFiles::Find(log.run_dir(), &files, &err)) {
      std::fprintf(stderr, "strider-sim: log.csv: %s\n", err.c_str());
    } else {
      for (const char* view : {"log", "timing"}) {
        const std::string path = out + "/" + view + ".csv";
        std::FILE* f = std::fopen(path.c_str(), "w");
        flog::CsvOptions co;
        co.view = view;
        const long long rows = f != nullptr ? flog::WriteCsv(files, co, f, &err) : -1;
        const bool closed = f != nullptr && std::fclose(f) == 0;
        if (rows < 0 || !closed)
          std::fprintf(stderr, "strider-sim: %s: %s\n", path.c_str(), f == nullptr ? "cannot create" : err.c_str());
      }
    }
  }
  WriteFootsteps(out + "/footsteps.csv", controller);
  WriteSolveTables(out, stack);
  if (cli.given("--dump-planner-requests"))
    WritePlannerRequests(cli.str("--dump-planner-requests"), stack,
                         "strider-sim --scenario " + cli.str("--scenario") + " --seed " +
                             std::to_string(cli.integer("--seed")));
  {
    std::ofstream o(out + "/obstacles.csv");
    o << "index,shape,size_x,size_y,size_z\n";
    for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
      const auto& ob = scenario.obstacles[i];
      const char* shape = ob.shape == core::ShapeType::kSphere ? "sphere" : (ob.shape == core::ShapeType::kCylinder ? "cylinder" : "box");
      o << i << ',' << shape << ',' << ob.size.x() << ',' << ob.size.y() << ',' << ob.size.z() << '\n';
    }
  }

  // summary.json (DESIGN §6).
  const LoopStats& st = loop.stats();
  JsonWriter j;
  j.BeginObject();
  j.String("scenario", scenario.name);
  j.Integer("seed", cli.integer("--seed"));
  j.Number("sim_time_s", world.time());
  j.Bool("fell", observer.fell());
  j.Integer("collisions", world.collision_count());
  j.Integer("foot_overlap_ticks", world.foot_overlap_ticks());
  j.Number("min_obstacle_clearance_m", scenario.obstacles.empty() ? std::numeric_limits<double>::quiet_NaN() : world.min_clearance());
  const core::Vec3 b = observer.final_base();
  j.Numbers("base_final_xyz", {b.x(), b.y(), b.z()});
  const locomotion::WalkStatus& ws = controller.walk_status();
  bool goal_reached = observer.goal_reached();
  if (scenario.walk.goal) {
    // Goal form: the true base within the goal tolerance of the goal pose, the walk over, standing.
    const core::Vec3& g = *scenario.walk.goal;
    const double err_m = std::hypot(b.x() - g.x(), b.y() - g.y());
    const double err_rad = std::remainder(observer.final_yaw() - g.z(), 2.0 * M_PI);
    const bool reached = !observer.fell() && ws.phase == locomotion::WalkPhase::kIdle && !ws.goal_unreachable &&
                         err_m <= locomotion::kGoalTolerance_m && std::fabs(err_rad) <= locomotion::kGoalTolerance_rad;
    goal_reached = reached;
    j.Bool("goal_reached", reached);
    j.Numbers("goal", {g.x(), g.y(), g.z()});
    j.Number("goal_error_m", err_m);
    j.Number("goal_error_rad", err_rad);
    // The same for the estimated base (what the controller steers by: the difference is odometry drift).
    const core::Vec3 be = observer.final_base_est();
    j.Number("goal_error_est_m", std::hypot(be.x() - g.x(), be.y() - g.y()));
    j.Bool("goal_unreachable", ws.goal_unreachable);
  } else {
    j.Bool("goal_reached", observer.goal_reached());
  }
  j.Integer("steps_taken", ws.steps_taken);
  // Push recovery: MPC snapshots at which the capture-point adjustment moved footholds, and the largest first shift.
  j.BeginObject("capture");
  j.Integer("adjustments", static_cast<long long>(controller.telemetry().capture_adjustments));
  j.Number("shift_max_m", controller.telemetry().capture_shift_max_m);
  j.Integer("timing_advances", static_cast<long long>(controller.telemetry().capture_advances));
  j.Number("advance_max_s", controller.telemetry().capture_advance_max_s);
  j.Integer("lateral_margin_moves", static_cast<long long>(controller.telemetry().capture_lateral));
  j.Number("lateral_margin_max_m", controller.telemetry().capture_lateral_max_m);
  j.Integer("viability_moves", static_cast<long long>(controller.telemetry().capture_viability));
  j.Number("viability_max_m", controller.telemetry().capture_viability_max_m);
  j.Integer("viability_advances", static_cast<long long>(controller.telemetry().capture_viability_advances));
  j.EndObject();
  // Goal walks: touchdowns whose footsteps went around a standing obstacle, and the route's side changes.
  j.BeginObject("detour");
  j.Bool("enabled", setup.params.detour_enabled);
  j.Integer("routes", static_cast<long long>(controller.telemetry().detour_routes));
  j.Integer("side_switches", static_cast<long long>(controller.telemetry().detour_side_switches));
  j.EndObject();
  // Swing feet: mid-swing retargets, those cut to the acceleration bound, and MPC footholds left unused because they
  // were solved for an earlier target (swing_tracker.hpp).
  {
    const locomotion::SwingStats& sw = controller.swing().stats();
    j.BeginObject("swing");
    j.Integer("retargets", static_cast<long long>(sw.retargets));
    j.Integer("retargets_cut", static_cast<long long>(sw.retargets_cut));
    j.Number("cut_max_m", sw.cut_max_m);
    j.Integer("mpc_footholds_ignored", static_cast<long long>(sw.mpc_footholds_ignored));
    j.Integer("mpc_footholds_clamped", static_cast<long long>(sw.mpc_footholds_clamped));
    j.Number("clamp_max_m", sw.clamp_max_m);
    j.EndObject();
  }
  // Goal walks: touchdowns after which the footsteps were steps in place (a moving obstacle left no safe plan).
  j.BeginObject("wait");
  j.Bool("enabled", setup.params.wait_enabled);
  j.Integer("steps", static_cast<long long>(controller.telemetry().wait_steps));
  j.Bool("retreat_enabled", setup.params.retreat.enabled);
  j.Integer("retreats", static_cast<long long>(controller.telemetry().retreats));
  j.Number("retreat_max_m", controller.telemetry().retreat_max_m);
  j.EndObject();
  LoopTimingJson(j, st, &observer.mpc_ms());
  MpcJson(j, mpc_client, setup.params.mpc_latency, observer.mpc_iterations_quantile(0.5),
          observer.mpc_iterations_quantile(0.99));
  PlannerJson(j, stack.planner_client(), setup.params.planner_latency, controller.telemetry().planner_side_switches);
  WbcJson(j, controller.wbc().stats(), controller.wbc().config());
  j.Integer("rt_heap_allocations", static_cast<long long>(st.rt_heap_allocations));
  j.String("mode_final", ToString(loop.mode()));
  FaultsJson(j, loop.faults());
  j.Number("max_estimation_error_m", observer.max_estimation_error());
  j.Integer("wbc_failures", static_cast<long long>(st.wbc_failures));
  j.Integer("log_drops", static_cast<long long>(log.drops()));
  LogSummaryJson(j, log);
  j.String("time_mode", realtime ? "realtime" : "lockstep");
  if (op.link() != nullptr) OperatorJson(j, op, loop, controller, out);
  if (realtime) {
    j.Integer("overruns", static_cast<long long>(st.overruns));
    StatsJson(j, "period_error_us", st.period_error_us);
    j.String("rt_privileges", grant.Describe());
  }
  j.EndObject();
  std::ofstream(out + "/summary.json") << j.str() << "\n";

  if (!cli.on("--quiet")) {
    std::printf("strider-sim: %s after %.2f s: fell=%s goal_reached=%s collisions=%d mpc solves=%llu failures=%llu\n",
                rc == 0 ? "finished" : "FAULT", world.time(), observer.fell() ? "true" : "false",
                goal_reached ? "true" : "false", world.collision_count(),
                static_cast<unsigned long long>(mpc_client.solves()),
                static_cast<unsigned long long>(mpc_client.failures()));
    // The 3D replay (tools/viewer), when this is a source tree.
    std::error_code vec;
    const fs::path viewer = fs::path(config::DataDir()).parent_path() / "tools" / "viewer" / "strider-view";
    if (fs::exists(viewer, vec))
      std::printf("strider-sim: view it  %s %s\n", viewer.lexically_normal().c_str(),
                  fs::absolute(out, vec).lexically_normal().c_str());
  }
  if (rc != 0) {
    const core::FaultRecord& f = loop.faults().first();
    std::fprintf(stderr, "strider-sim: fault %s at cycle %llu (index %d, value %g); robot put in damping\n",
                 core::ToString(f.id), static_cast<unsigned long long>(f.cycle), f.index, f.value);
  }
  return rc;
}

}  // namespace
}  // namespace strider::firmware

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-sim", strider::firmware::Main, argc, argv);
}
