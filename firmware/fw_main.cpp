// SPDX-License-Identifier: MIT
// strider-fw: the robot image. The same RtLoop + Controller as strider-sim against the SocketCAN joint drivers and
// IMU (hal/socketcan), obstacles over UDP. Time: MonotonicClock on a real bus, or the bus-paced clock when the
// other end steps its physics per command set (strider-busim; qemu). Prints one `STRIDER-FW RESULT` line.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "control/core/fault.hpp"
#include "control/core/status.hpp"
#include "control/mpc/mpc_worker.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "control/locomotion/controller.hpp"
#include "firmware/runtime/fault_json.hpp"
#include "firmware/runtime/json_writer.hpp"
#include "firmware/runtime/link_json.hpp"
#include "firmware/runtime/log_flags.hpp"
#include "firmware/runtime/log_sink.hpp"
#include "firmware/runtime/mpc_runtime.hpp"
#include "firmware/runtime/solver_json.hpp"
#include "firmware/runtime/startup.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/runtime/rt_loop.hpp"
#include "firmware/runtime/rt_setup.hpp"
#include "firmware/loaders/scenario.hpp"
#include "firmware/loaders/version.hpp"
#include "hal/socketcan/socketcan_joint_bus.hpp"
#include "hal/socketcan/transport.hpp"
#include "hal/null/null_hal.hpp"
#include "hal/lcm/lcm_comms.hpp"
#include "hal/lcm/link_mailbox.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/udp_obstacles/udp_obstacle_source.hpp"

namespace strider::firmware {
namespace {

namespace sc = hal::socketcan;
namespace fs = std::filesystem;

RtLoop* g_loop = nullptr;
void OnSignal(int) {
  if (g_loop != nullptr) g_loop->RequestExit();
}

/// Hands the backend's own faults (bus-off, error-passive, transport failure, IMU age) to the supervisor.
class FwObserver final : public TickObserver {
 public:
  explicit FwObserver(const sc::SocketCanJointBus& bus) : bus_(bus) {}
  void OnTick(std::uint64_t, double, Mode, LogRecord*) noexcept override {}
  void OnHalRead(std::uint64_t cycle, core::FaultSet* faults) noexcept override { bus_.LatchFaults(cycle, faults); }

 private:
  const sc::SocketCanJointBus& bus_;
};

// What a fault's index names: a joint for the per-joint faults, a bus for the bus faults.
std::string FaultTarget(const core::FaultRecord& r, const sc::SocketCanJointBus& bus) {
  using core::FaultId;
  switch (r.id) {
    case FaultId::kBusOff:
    case FaultId::kBusErrorPassive:
    case FaultId::kHalReadError:
      return r.index >= 0 && r.index < bus.num_buses() ? bus.interface(r.index) : std::string("-");
    case FaultId::kJointPositionLimit:
    case FaultId::kJointVelocityLimit:
    case FaultId::kJointTorqueLimit:
    case FaultId::kDriverError:
    case FaultId::kReplyTimeout:
    case FaultId::kNonFiniteCommand:
      if (r.index >= 0 && r.index < core::kNumActuated) {
        std::string s = bus.DescribeJoint(r.index);
        for (char& c : s)
          if (c == ' ') c = '_';
        return s;
      }
      return "-";
    default: return "-";
  }
}

/// The systemd unit's fallback credential content when the key file is missing (strider-fw.service:
/// SetCredential=operator.key:none): the robot runs without a key.
constexpr const char* kNoKeyCredential = "none";

/// Where the operator key comes from: --key-file FILE, or --key-credential NAME (systemd LoadCredential=, read from
/// $CREDENTIALS_DIRECTORY/NAME: DynamicUser cannot read a root-owned 0600 file, systemd hands the service a copy).
/// Returns the key file's path ("" = no key; *why says why) after checking that it is a valid key, so that a bad key
/// fails before any bus is opened. @throws UsageError, core::ConfigError (exit 2). @rt init-only
std::string ResolveKeyFile(const Cli& cli, std::string* why) {
  if (cli.given("--key-credential")) {
    if (cli.given("--key-file")) throw UsageError{"strider-fw: --key-file and --key-credential exclude each other"};
    const std::string name = cli.str("--key-credential");
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      throw UsageError{"strider-fw: --key-credential: '" + name + "' is not a credential name (no '/')"};
    const char* dir = std::getenv("CREDENTIALS_DIRECTORY");
    if (dir == nullptr || *dir == '\0')
      throw core::ConfigError("--key-credential " + name +
                              ": $CREDENTIALS_DIRECTORY is not set (the service must be started by systemd with "
                              "LoadCredential=" + name + ":/etc/strider/operator.key)");
    const std::string path = std::string(dir) + "/" + name;
    std::ifstream f(path, std::ios::binary);
    if (!f) throw core::ConfigError("--key-credential " + name + ": no credential '" + path + "'");
    std::string head(8, '\0');
    f.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(f.gcount()));
    if (head == kNoKeyCredential) {
      *why = "credential '" + name + "' is '" + kNoKeyCredential +
             "': the key file was missing when the service started (strider-ctl keygen /etc/strider/operator.key, "
             "then systemctl restart strider-fw)";
      return "";
    }
    (void)hal::lcm::LoadKeyFile(path);  // 32 bytes, mode 0400 (systemd's), else exit 2 naming the credential
    return path;
  }
  std::error_code ec;
  if (cli.given("--key-file") || fs::exists(cli.str("--key-file"), ec)) {
    (void)hal::lcm::LoadKeyFile(cli.str("--key-file"));
    return cli.str("--key-file");
  }
  *why = "no key file '" + cli.str("--key-file") + "'";
  return "";
}

int Main(int argc, char** argv) {
  Cli cli("strider-fw",
          "The Strider robot image: the controller against DRACO3's SocketCAN joint drivers and IMU (or "
          "strider-busim).");
  cli.AddString("--config", "FILE", kConfigFlagHelp, "");
  cli.AddString("--topology", "FILE", "CAN bus topology (YAML)", DataDir() + "/params/can_topology.yaml");
  cli.AddString("--interfaces", "LIST", "replace the topology's interface names, in bus order (vcan0,..,vcan4)");
  cli.AddString("--scenario", "NAME|FILE", "stand, walk or a scenario file (its walk and duration are used)",
                "stand");
  cli.AddDouble("--duration", 0.0, 86400.0, "run this long [s] (0: the scenario's duration)", 0.0);
  cli.AddSwitch("--until-stopped", "run until SIGTERM or SIGINT, not for a duration (the service)");
  cli.AddString("--model", "FILE", "robot model file (URDF)", DataDir() + "/robot/draco3.urdf");
  cli.AddChoice("--transport", {"can", "socketpair-fd"},
                "SocketCAN interfaces, or inherited socketpair(AF_UNIX, SOCK_SEQPACKET) ends (tests)", "can");
  cli.AddString("--bus-fds", "LIST", "with --transport socketpair-fd: one descriptor per bus, in bus order");
  cli.AddChoice("--pace", {"auto", "bus", "wall"},
                "loop clock: wall = CLOCK_MONOTONIC deadlines; bus = wait for the drivers' replies (strider-busim); "
                "auto = bus for socketpair-fd, wall for can",
                "auto");
  cli.AddDouble("--bus-wait-ms", 1.0, 60000.0, "bus pacing: longest wait for a cycle's replies [ms]", 100.0);
  cli.AddInt("--obstacle-port", 0, 65535,
             "receive obstacle datagrams on 127.0.0.1:PORT (0: none); not with --lcm-url, whose obstacles arrive "
             "signed on STRIDER_OBSTACLES", 0);
  cli.AddDouble("--initial-damping-s", 0.0, 10.0,
                "damping before the stand ramp [s] (a robot that starts standing, e.g. strider-busim's: 0.002)",
                LoopConfig{}.damping_s);
  cli.AddDouble("--shutdown-s", 0.0, 10.0, "damping time before the drivers are disabled [s]", 0.2);
  cli.AddDouble("--probe-timeout", 0.1, 600.0, "start-up: wait this long for every driver and the IMU [s]", 2.0);
  cli.AddString("--out", "ROOT",
                "log root: each run writes its flight log and summary.json into a new directory ROOT/run-N-TIME "
                "(ROOT/latest points at it; previous runs stay, within --log-budget-mb)");
  AddLogFlags(&cli, LogFlagDefaults{});  // robot: 100 Hz, full rate 120 s before / 60 s after a fault
  cli.AddInt("--rt-priority", 0, 99, "SCHED_FIFO priority of the RT loop (0: SCHED_OTHER)", 0);
  cli.AddInt("--rt-cpu", -1, 1023, "pin the RT loop to this CPU (-1: no affinity)", -1);
  cli.AddSwitch("--require-rt", "refuse to run unless memory locking and the requested priority/affinity are granted");
  cli.AddString("--lcm-url", "URL",
                "run the operator link over LCM (commands in, telemetry and events out; hal/lcm/README.md), e.g. "
                "udpm://239.255.76.67:7667?ttl=0");
  cli.AddString("--key-file", "FILE",
                "with --lcm-url: the robot's operator key (32 bytes, mode 0600 or 0400); without one every command "
                "is rejected (no_key)", "/etc/strider/operator.key");
  cli.AddString("--key-credential", "NAME",
                "with --lcm-url: the operator key is systemd credential NAME ($CREDENTIALS_DIRECTORY/NAME, from "
                "LoadCredential=; content 'none': no key), instead of --key-file");
  cli.AddString("--lcm-log", "FILE", "with --lcm-url: write every message of the link to an LCM log");
  cli.AddSwitch("--quiet", "print only the result line and errors");
  if (!cli.Parse(argc, argv, VersionText("strider-fw"))) return 0;
  const bool quiet = cli.on("--quiet");

  // Configuration: everything is checked before any bus is opened (bad input -> exit 2).
  const RobotSetup setup = LoadRobotSetup(cli.str("--model"), cli.str("--config"));
  const core::RobotDescription& desc = setup.desc;
  const ControllerParams& params = setup.params;
  sc::Topology topo = LoadTopologyFile(cli.str("--topology"));
  if (cli.given("--interfaces")) RenameInterfaces(cli.str("--interfaces"), &topo);
  sc::ValidateAgainstRobot(topo, desc);
  sc::ValidateGains(topo, params.stand.kp, params.stand.kd, "stand gains");
  sc::ValidateGains(topo, params.wbc.kp_stance, params.wbc.kd_stance, "wbc stance gains");
  sc::ValidateGains(topo, params.wbc.kp_swing, params.wbc.kd_swing, "wbc swing gains");
  sc::ValidateGains(topo, core::ActuatedVector::Zero(), params.damping_kd, "damping gains");
  const std::vector<sc::BusLoad> loads = sc::ComputeBusLoads(topo, params.rate_hz);
  sc::CheckBusLoad(topo, params.rate_hz);
  const Scenario scenario = LoadScenario(cli.str("--scenario"));
  if (cli.on("--until-stopped") && cli.given("--duration"))
    throw UsageError{"strider-fw: --until-stopped and --duration exclude each other"};
  const double duration = cli.on("--until-stopped")       ? std::numeric_limits<double>::infinity()
                          : cli.num("--duration") > 0.0 ? cli.num("--duration")
                                                        : scenario.duration_s;
  // The operator link's flags and key, checked here (exit 2) before any bus is opened.
  const bool lcm = cli.given("--lcm-url");
  if (!lcm && (cli.given("--lcm-log") || cli.given("--key-credential")))
    throw UsageError{"strider-fw: --lcm-log and --key-credential need --lcm-url URL"};
  if (lcm && cli.integer("--obstacle-port") > 0)
    throw UsageError{"strider-fw: --obstacle-port and --lcm-url exclude each other: with the LCM link, obstacles "
                     "arrive signed on STRIDER_OBSTACLES (hal/lcm/README.md)"};
  std::string no_key_why;
  const std::string key_file = lcm ? ResolveKeyFile(cli, &no_key_why) : std::string();
  const bool socketpair = cli.str("--transport") == "socketpair-fd";
  const bool bus_paced = cli.str("--pace") == "bus" || (cli.str("--pace") == "auto" && socketpair);
  if (!scenario.pushes.empty() || !scenario.obstacles.empty()) {
    if (!quiet)
      std::fprintf(stderr, "strider-fw: note: the scenario's pushes and obstacles are played by the world "
                           "(strider-busim), not by the firmware\n");
  }
  std::vector<int> fds;
  if (socketpair) {
    if (!cli.given("--bus-fds")) throw core::ConfigError("--transport socketpair-fd needs --bus-fds");
    fds = ParseBusFds(cli.str("--bus-fds"), topo.buses.size());
  }
  if (!quiet) std::fprintf(stderr, "strider-fw: worst-case bus load at %.0f Hz:\n%s", params.rate_hz,
                           sc::DescribeLoads(loads, params.rate_hz).c_str());

  // Backend.
  sc::BackendOptions bo;
  bo.probe_timeout_s = cli.num("--probe-timeout");
  bo.position_margin_rad = LoopConfig{}.safety.position_margin_rad;
  bo.max_imu_age_cycles = static_cast<std::uint32_t>(LoopConfig{}.safety.max_reply_age_cycles);
  sc::SocketCanJointBus bus(topo, desc, bo);
  for (std::size_t b = 0; b < topo.buses.size(); ++b) {
    if (socketpair)
      bus.Attach(static_cast<int>(b), std::make_unique<sc::SeqPacketTransport>(fds[b], topo.buses[b].interface,
                                                                               topo.buses[b].fd));
    else
      bus.Attach(static_cast<int>(b),
                 std::make_unique<sc::SocketCanTransport>(topo.buses[b].interface, topo.buses[b].fd));
  }
  hal::MonotonicClock wall_clock;
  sc::BusPacedClock paced_clock(bus, static_cast<std::int64_t>(cli.num("--bus-wait-ms") * 1e6));
  hal::Clock& clock = bus_paced ? static_cast<hal::Clock&>(paced_clock) : static_cast<hal::Clock&>(wall_clock);
  bus.SetClock(&clock);
  // Obstacles: with --lcm-url from STRIDER_OBSTACLES (authenticated, bounded, stamped into loop time, stale after
  // obstacle_max_age_s), replacing the UDP datagrams: the planner takes one whole set at a time, so two sources
  // would replace each other's obstacles at every message, and the link's source is the authenticated one.
  std::unique_ptr<hal::ObstacleSource> obstacles;
  hal::lcm::LcmObstacleSource* lcm_obstacles = nullptr;
  hal::lcm::CommsConfig cc;
  if (lcm) {
    auto src = std::make_unique<hal::lcm::LcmObstacleSource>(clock, cc.limits.obstacle_max_age_s,
                                                             &hal::lcm::MonotonicNowNs);
    lcm_obstacles = src.get();
    obstacles = std::move(src);
  } else if (cli.integer("--obstacle-port") > 0) {
    obstacles = std::make_unique<hal::udp::UdpObstacleSource>(static_cast<int>(cli.integer("--obstacle-port")));
  } else {
    obstacles = std::make_unique<hal::NullObstacleSource>();
  }
  // The operator link (its comms thread, SCHED_OTHER, starts with the loop): the URL and the key are opened here,
  // before the drivers are enabled. Without a key the robot stands and reports, and rejects every command.
  std::unique_ptr<hal::lcm::LinkMailbox> mailbox;
  std::unique_ptr<hal::lcm::LcmComms> comms;
  if (lcm) {
    cc.url = cli.str("--lcm-url");
    cc.key_file = key_file;
    if (cli.given("--lcm-log")) cc.log_file = cli.str("--lcm-log");
    mailbox = std::make_unique<hal::lcm::LinkMailbox>();
    comms = std::make_unique<hal::lcm::LcmComms>(cc, *mailbox, lcm_obstacles);
    if (!comms->has_key())
      std::fprintf(stderr, "strider-fw: no operator key (%s): every command is rejected (no_key)\n",
                   no_key_why.c_str());
  }

  // Controller and MPC. Bus-paced: time is virtual and advances one period per cycle, so the MPC is solved in the
  // loop's thread at its node instants (MpcRuntime, as in strider-sim's lockstep): the trajectory does not depend on
  // the machine's speed (qemu). Wall clock: the MPC worker thread.
  StackOptions so;
  so.threaded_mpc = !bus_paced;
  so.lockstep = bus_paced;
  so.duration_s = duration;
  so.initial_damping_s = cli.num("--initial-damping-s");
  so.walk_after_stand = scenario.walk.enabled;
  // On the heap: the stack (controller, planner, MPC workspaces) is ~1 MB, too much for a frame under ASan.
  const auto stack_owner = std::make_unique<ControllerStack>(setup, &scenario, so);
  ControllerStack& stack = *stack_owner;
  locomotion::MpcClient& mpc_client = stack.mpc_client();
  mpc::MpcWorker& worker = stack.mpc_runtime().worker();
  locomotion::Controller& controller = stack.controller();
  std::unique_ptr<LogSink> log;
  if (cli.given("--out")) {
    LogOptions lo = LogOptionsFromFlags(cli);
    lo.program = "strider-fw";
    lo.root = cli.str("--out");
    lo.rate_hz = params.rate_hz;
    lo.lockstep = bus_paced;
    lo.fsync_s = bus_paced ? 0.0 : 2.0;
    const std::string version = VersionText("strider-fw");
    lo.info = {{"version", version.substr(0, version.find('\n'))}, {"scenario", scenario.name},
               {"pace", bus_paced ? "bus" : "wall"}};
    log = std::make_unique<LogSink>();
    log->Open(lo);
    if (!quiet) std::fprintf(stderr, "strider-fw: flight log in %s\n", log->run_dir().c_str());
    if (!bus_paced) log->StartWorker();
  }

  // Real-time set-up of this thread (the RT loop runs in it) and, in wall-clock mode, of the MPC worker (half the
  // priority, the next CPU).
  const int prio = static_cast<int>(cli.integer("--rt-priority"));
  const int cpu = static_cast<int>(cli.integer("--rt-cpu"));
  if (prio > 0 || cpu >= 0 || cli.on("--require-rt")) {
    RtRequest req;
    req.priority = prio;
    req.cpu = cpu;
    const RtGrant g = SetUpRealtimeThread(req);
    if (!quiet) std::fprintf(stderr, "strider-fw: RT loop thread: %s\n", g.Describe().c_str());
    if (cli.on("--require-rt") && !g.all_granted(req)) {
      std::fprintf(stderr, "strider-fw: --require-rt: real-time privileges not granted:\n%s", g.errors.c_str());
      return 1;
    }
  }
  if (!bus_paced) {
    if (worker.Start() != core::Status::kOk) throw core::ConfigError("mpc: cannot start the worker thread");
    const RtGrant mg = SetUpThread(static_cast<std::uint64_t>(worker.thread().native_handle()), prio / 2,
                                   cpu >= 0 ? cpu + 1 : -1);
    if (!quiet && (prio > 0 || cpu >= 0)) std::fprintf(stderr, "strider-fw: MPC thread: %s\n", mg.Describe().c_str());
  }

  // Start-up: every driver answers inside its limits, the IMU talks, then motor mode.
  const sc::StartReport start = bus.Start();
  if (!start.ok) {
    std::printf("STRIDER-FW RESULT rc=1 stage=start fault=%s\n", core::ToString(start.fault));
    std::fprintf(stderr, "strider-fw: start-up failed (%s): %s; drivers left disabled\n", core::ToString(start.fault),
                 start.Describe().c_str());
    (void)bus.Disable();
    worker.Stop();
    stack.StopPlanner();
    return 1;
  }
  if (!quiet) std::fprintf(stderr, "strider-fw: %d buses, 25 drivers enabled; %s clock; scenario '%s' (%.2f s)\n",
                           bus.num_buses(), bus_paced ? "bus-paced" : "monotonic", scenario.name.c_str(), duration);

  FwObserver observer(bus);
  RtLoop loop(hal::Hal{bus, bus, *obstacles, clock}, controller, desc, stack.loop_config(), log.get(), &observer);
  if (comms) {
    loop.SetOperatorLink(mailbox.get());
    comms->Start();
  }
  g_loop = &loop;
  InstallStopSignals(OnSignal);
  const int rc = loop.Run();
  g_loop = nullptr;
  if (comms) comms->Stop();
  worker.Stop();
  stack.StopPlanner();

  // Shutdown through damping, then disable.
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / params.rate_hz));
  const core::Status sd = bus.Shutdown(clock, period_ns,
                                       static_cast<int>(std::llround(cli.num("--shutdown-s") * params.rate_hz)),
                                       params.damping_kd);
  if (log) log->Stop(rc == 0 ? "closed" : "closed after a fault");

  // Result.
  const LoopStats& st = loop.stats();
  const core::FaultSet& faults = loop.faults();
  std::ostringstream o;
  o.precision(6);
  o << "STRIDER-FW RESULT rc=" << rc << " mode=" << ToString(loop.mode()) << " cycles=" << st.cycles
    << " t_s=" << static_cast<double>(st.cycles) / params.rate_hz << " walk_end_s=" << controller.walk_end_s();
  if (faults.any()) {
    const core::FaultRecord& f = faults.first();
    o << " fault=" << core::ToString(f.id) << " fault_cycle=" << f.cycle << " fault_index=" << f.index
      << " fault_target=" << FaultTarget(f, bus) << " fault_value=" << f.value;
  } else {
    o << " fault=none";
  }
  o << " faults=";
  bool first = true;
  for (int id = 1; id < static_cast<int>(core::FaultId::kCount); ++id) {
    const auto fid = static_cast<core::FaultId>(id);
    if (!faults.has(fid)) continue;
    o << (first ? "" : ",") << core::ToString(fid) << "@" << faults.record(fid).cycle;
    first = false;
  }
  if (first) o << "-";
  std::uint64_t tx = 0, txwb = 0, rxr = 0, rxm = 0, rxu = 0, miss = 0, errf = 0, clip = 0;
  for (int b = 0; b < bus.num_buses(); ++b) {
    const sc::BusStats& s = bus.stats(b);
    tx += s.tx_frames;
    txwb += s.tx_would_block;
    rxr += s.rx_replies;
    rxm += s.rx_malformed;
    rxu += s.rx_unknown_id;
    miss += s.missed_replies;
    errf += s.error_frames;
    clip += s.tx_clipped;
  }
  o << " tx_frames=" << tx << " tx_would_block=" << txwb << " tx_clipped=" << clip << " rx_replies=" << rxr
    << " rx_malformed=" << rxm << " rx_unknown=" << rxu << " missed_replies=" << miss << " error_frames=" << errf
    << " imu_samples=" << bus.imu_samples() << " wait_timeouts=" << bus.wait_timeouts()
    << " overruns=" << st.overruns << " rt_heap_allocations=" << st.rt_heap_allocations
    << " mpc_solves=" << mpc_client.solves() << " mpc_failures=" << mpc_client.failures()
    << " operator_commands=" << loop.operator_stats().commands << " operator_refused=" << loop.operator_stats().refused
    << " obstacles_accepted=" << (comms ? comms->stats().obstacles_accepted : 0)
    << " shutdown=" << (sd == core::Status::kOk ? "ok" : core::ToString(sd));
  for (int b = 0; b < bus.num_buses(); ++b) o << " state_" << bus.interface(b) << "=" << sc::ToString(bus.stats(b).state);
  if (log) o << " " << LogResultFields(*log);
  std::printf("%s\n", o.str().c_str());
  std::fflush(stdout);

  if (cli.given("--out")) {
    JsonWriter j;
    j.BeginObject();
    j.String("scenario", scenario.name);
    j.Integer("rc", rc);
    j.String("mode_final", ToString(loop.mode()));
    j.Integer("cycles", static_cast<long long>(st.cycles));
    j.Integer("rt_heap_allocations", static_cast<long long>(st.rt_heap_allocations));
    j.Integer("overruns", static_cast<long long>(st.overruns));
    LoopTimingJson(j, st, nullptr);
    MpcJson(j, mpc_client, params.mpc_latency, -1.0, -1.0);
    PlannerJson(j, stack.planner_client(), params.planner_latency, stack.controller().telemetry().planner_side_switches);
    FaultsJson(j, faults, [&bus](const core::FaultRecord& r) { return FaultTarget(r, bus); });
    j.BeginArray("buses");
    for (int b = 0; b < bus.num_buses(); ++b) {
      const sc::BusStats& s = bus.stats(b);
      j.BeginObject()
          .String("interface", bus.interface(b))
          .String("state", sc::ToString(s.state))
          .Number("load_worst_case", loads[static_cast<std::size_t>(b)].load)
          .Integer("tx_frames", static_cast<long long>(s.tx_frames))
          .Integer("tx_would_block", static_cast<long long>(s.tx_would_block))
          .Integer("tx_clipped", static_cast<long long>(s.tx_clipped))
          .Integer("rx_replies", static_cast<long long>(s.rx_replies))
          .Integer("rx_malformed", static_cast<long long>(s.rx_malformed))
          .Integer("rx_unknown_id", static_cast<long long>(s.rx_unknown_id))
          .Integer("missed_replies", static_cast<long long>(s.missed_replies))
          .Integer("error_frames", static_cast<long long>(s.error_frames))
          .EndObject();
    }
    j.EndArray();
    if (comms) {
      const OperatorStats& ops = loop.operator_stats();
      const locomotion::WalkStatus& w = controller.walk_status();
      j.BeginObject("operator");
      j.String("link", "lcm");
      OperatorCountersJson(j, ops, w);
      LinkJson(j, *comms, lcm_obstacles, ops);
      j.EndObject();
    }
    LogSummaryJson(j, *log);
    j.EndObject();
    std::ofstream(log->run_dir() + "/summary.json") << j.str() << "\n";
  }
  if (rc != 0) {
    const core::FaultRecord& f = faults.first();
    std::fprintf(stderr, "strider-fw: fault %s at cycle %llu (%s, value %g); robot put in damping\n",
                 core::ToString(f.id), static_cast<unsigned long long>(f.cycle), FaultTarget(f, bus).c_str(), f.value);
  }
  return rc;
}

}  // namespace
}  // namespace strider::firmware

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-fw", strider::firmware::Main, argc, argv);
}
