// SPDX-License-Identifier: MIT
// strider-busim: DRACO3 seen from the CAN side. ODE physics behind emulated joint drivers and the IMU node on
// SocketCAN interfaces (can0.. / vcan0..) or inherited socketpair descriptors, with fault injection; obstacle
// states over UDP on 127.0.0.1. Prints one `STRIDER-BUSIM RESULT key=value ...` line when the session ends.
#include <signal.h>

#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "control/core/status.hpp"
#include "control/model/knee_coupling.hpp"
#include "control/model/robot_model.hpp"
#include "control/locomotion/standing_configuration.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "firmware/loaders/cli.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "firmware/loaders/params.hpp"
#include "firmware/loaders/scenario.hpp"
#include "firmware/loaders/scenario_world.hpp"
#include "firmware/loaders/version.hpp"
#include "hal/socketcan/transport.hpp"
#include "sim_hal/world/world.hpp"
#include "tools/busim/bus_simulator.hpp"

namespace strider::busim {
namespace {

namespace sc = hal::socketcan;

void OnSignal(int) { BusSimulator::RequestStop(); }

int Main(int argc, char** argv) {
  firmware::Cli cli("strider-busim",
                    "DRACO3 from the CAN side: ODE physics behind emulated joint drivers and an IMU node, stepped once "
                    "per received command set, with fault injection.");
  cli.AddString("--topology", "FILE", "CAN topology (YAML)", firmware::DataDir() + "/params/can_topology.yaml");
  cli.AddString("--interfaces", "LIST", "replace the topology's interface names, in bus order (e.g. vcan0,..,vcan4)");
  cli.AddChoice("--transport", {"can", "socketpair-fd"}, "SocketCAN interfaces, or inherited socketpair ends", "can");
  cli.AddString("--bus-fds", "LIST", "with --transport socketpair-fd: one descriptor per bus, in bus order");
  cli.AddString("--model", "FILE", "robot model file (URDF)", firmware::DataDir() + "/robot/draco3.urdf");
  cli.AddString("--config", "FILE", "controller parameter file (rate and nominal stance)", "");
  cli.AddString("--scenario", "NAME|FILE", "scenario whose pushes and obstacles the world plays", "stand");
  cli.AddString("--faults", "FILE", "fault injection plan (YAML, tools/busim/README.md)");
  cli.AddString("--fault", "SPEC", "fault(s) KIND:TARGET@START_S[+DURATION_S][,key=value] separated by ';'");
  cli.AddInt("--seed", 0, 4294967295LL, "seed of the fault injection's random choices", 1);
  cli.AddInt("--obstacle-port", 0, 65535, "send obstacle datagrams to 127.0.0.1:PORT (0: off)", 0);
  cli.AddDouble("--idle-exit", 0.1, 3600.0, "end the session after this long without a frame [s]", 30.0);
  cli.AddDouble("--quiet-ms", 1.0, 10000.0, "step an incomplete command set after this quiet time [ms]", 50.0);
  cli.AddDouble("--duration", 0.0, 3600.0, "simulated time limit [s] (0: none)", 0.0);
  cli.AddSwitch("--imu-noise", "add seeded IMU noise and bias");
  cli.AddSwitch("--quiet", "print only the result line and errors");
  if (!cli.Parse(argc, argv, firmware::VersionText("strider-busim"))) return 0;

  sc::Topology topo = firmware::LoadTopologyFile(cli.str("--topology"));
  if (cli.given("--interfaces")) firmware::RenameInterfaces(cli.str("--interfaces"), &topo);
  const firmware::RobotSetup setup = firmware::LoadRobotSetup(cli.str("--model"), cli.str("--config"));
  const core::RobotDescription& desc = setup.desc;
  const firmware::ControllerParams& params = setup.params;
  const firmware::Scenario scenario = firmware::LoadScenario(cli.str("--scenario"));
  std::vector<FaultSpec> faults;
  if (cli.given("--faults")) faults = LoadFaultFile(cli.str("--faults"));
  if (cli.given("--fault")) {
    const auto more = ParseFaultFlags(cli.str("--fault"));
    faults.insert(faults.end(), more.begin(), more.end());
  }

  sim::WorldConfig wc;
  wc.step_s = 1.0 / params.rate_hz;
  wc.seed = static_cast<std::uint64_t>(cli.integer("--seed"));
  wc.imu.enabled = cli.on("--imu-noise");
  firmware::AddScenarioEvents(scenario, &wc);
  sim::World world(desc, wc);
  model::RobotModel robot_model;  // the program's one model: where the robot stands at the start
  if (robot_model.Init(desc) != core::Status::kOk)
    throw core::ConfigError("robot model: " + std::string(robot_model.init_error()));
  const core::ConfigVector q0 = locomotion::NominalStandingConfiguration(robot_model, params.posture);
  const core::VelocityVector v0 = core::VelocityVector::Zero();
  if (world.SetState(q0, v0) != core::Status::kOk)
    throw core::ConfigError("busim: cannot place the robot: " + std::string(world.last_error()));

  BusimConfig bc;
  bc.seed = static_cast<std::uint64_t>(cli.integer("--seed"));
  bc.obstacle_port = static_cast<int>(cli.integer("--obstacle-port"));
  bc.idle_exit_s = cli.num("--idle-exit");
  bc.quiet_s = cli.num("--quiet-ms") * 1e-3;
  if (cli.num("--duration") > 0.0) bc.max_sim_s = cli.num("--duration");
  BusSimulator busim(topo, world, faults, bc);

  if (cli.str("--transport") == "socketpair-fd") {
    if (!cli.given("--bus-fds")) throw core::ConfigError("--transport socketpair-fd needs --bus-fds");
    const std::vector<int> fds = firmware::ParseBusFds(cli.str("--bus-fds"), topo.buses.size());
    for (std::size_t b = 0; b < fds.size(); ++b)
      busim.Attach(static_cast<int>(b), std::make_unique<sc::SeqPacketTransport>(fds[b], topo.buses[b].interface,
                                                                                 topo.buses[b].fd));
  } else {
    for (std::size_t b = 0; b < topo.buses.size(); ++b)
      busim.Attach(static_cast<int>(b),
                   std::make_unique<sc::SocketCanTransport>(topo.buses[b].interface, topo.buses[b].fd));
  }

  firmware::InstallStopSignals(OnSignal);

  if (!cli.on("--quiet")) {
    std::fprintf(stderr, "strider-busim: %zu buses (%s..%s), %zu fault(s), step %.4f s, bus-paced\n",
                 topo.buses.size(), topo.buses.front().interface.c_str(), topo.buses.back().interface.c_str(),
                 faults.size(), wc.step_s);
  }
  const int rc = busim.Run();
  std::printf("%s\n", busim.ResultLine().c_str());
  std::fflush(stdout);
  if (rc != 0) std::fprintf(stderr, "strider-busim: the simulated world diverged at step %lld\n",
                            static_cast<long long>(busim.result().steps));
  return rc;
}

}  // namespace
}  // namespace strider::busim

int main(int argc, char** argv) {
  return strider::firmware::RunMain("strider-busim", strider::busim::Main, argc, argv);
}
