// SPDX-License-Identifier: MIT
// CAN-side simulator: frame handling, bus-paced physics steps, replies with fault injection, IMU and obstacles.
#include "tools/busim/bus_simulator.hpp"

#include <poll.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "control/core/status.hpp"

namespace strider::busim {
namespace {

std::atomic<bool> g_stop{false};

}  // namespace

void BusSimulator::RequestStop() noexcept { g_stop.store(true); }

double BusSimulator::WallS() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

BusSimulator::BusSimulator(const hal::socketcan::Topology& topology, sim::World& world, std::vector<FaultSpec> faults,
                           const BusimConfig& config)
    : topo_(topology), world_(world), faults_(std::move(faults)), cfg_(config), rng_(config.seed) {
  hal::socketcan::ValidateTopology(topo_);
  dt_ = world_.config().step_s;
  ResolveFaults(topo_, dt_, &faults_);
  for (std::size_t b = 0; b < topo_.buses.size(); ++b) {
    Bus& bus = buses_[b];
    bus.node_to_driver.fill(-1);
    bus.fd = topo_.buses[b].fd;
    bus.brs = topo_.buses[b].brs();
    for (const auto& js : topo_.buses[b].joints) {
      drivers_[static_cast<std::size_t>(js.actuated)].Configure(js, topo_.command_timeout_ms * 1e-3);
      bus.node_to_driver[js.node] = js.actuated;
      bus_of_[static_cast<std::size_t>(js.actuated)] = static_cast<int>(b);
    }
  }
  if (cfg_.obstacle_port > 0) obstacles_ = std::make_unique<hal::udp::UdpObstacleSender>(cfg_.obstacle_port);
  res_.base_start = world_.ground_truth().q.head<3>();
  res_.base_controlled_end = res_.base_start;
}

void BusSimulator::Attach(int b, std::unique_ptr<hal::socketcan::CanTransport> transport) {
  if (b < 0 || b >= static_cast<int>(topo_.buses.size()))
    throw core::ConfigError("busim: no bus " + std::to_string(b));
  std::uint32_t ids[hal::socketcan::kMaxFilterIds];
  std::size_t n = 0;
  for (const auto& js : topo_.buses[static_cast<std::size_t>(b)].joints) ids[n++] = hal::socketcan::CommandId(js.node);
  transport->SetFilters(ids, n, 0);
  buses_[static_cast<std::size_t>(b)].transport = std::move(transport);
}

bool BusSimulator::Applies(const FaultSpec& f, int bus, int actuated) const noexcept {
  switch (f.kind) {
    case FaultKind::kBusOff:
    case FaultKind::kErrorPassive: return f.bus == bus;
    case FaultKind::kDrop: return f.actuated >= 0 ? f.actuated == actuated : f.bus == bus;
    default: return f.actuated == actuated;
  }
}

bool BusSimulator::Drop(int bus, int actuated, Direction d) {
  // Frames received now belong to the coming step; replies to the step just taken.
  const std::int64_t s = d == Direction::kRx ? step_ + 1 : step_;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (FaultSpec& f : faults_) {
    if (f.kind != FaultKind::kDrop || !Applies(f, bus, actuated)) continue;
    if (s < f.start_step || s >= f.end_step) continue;
    if (f.direction != Direction::kBoth && f.direction != d) continue;
    if (f.fraction >= 1.0 || u(rng_) < f.fraction) {
      if (f.effective_step < 0) f.effective_step = s;
      ++f.frames_affected;
      return true;
    }
  }
  return false;
}

bool BusSimulator::SetComplete() const noexcept {
  for (int a = 0; a < core::kNumActuated; ++a) {
    const DriverEmulator& d = drivers_[static_cast<std::size_t>(a)];
    if (buses_[static_cast<std::size_t>(bus_of_[static_cast<std::size_t>(a)])].off) continue;
    if (d.mode() == DriverEmulator::Mode::kDisabled) continue;
    if (!in_set_[static_cast<std::size_t>(a)] && !dropped_set_[static_cast<std::size_t>(a)]) return false;
  }
  return true;
}

bool BusSimulator::AllDisabled() const noexcept {
  for (std::size_t b = 0; b < topo_.buses.size(); ++b) {
    if (buses_[b].off) continue;
    for (const auto& js : topo_.buses[b].joints)
      if (!disabled_after_enable_[static_cast<std::size_t>(js.actuated)]) return false;
  }
  return true;
}

bool BusSimulator::NextSetCommand(int b, const hal::socketcan::CanFrame& f) const noexcept {
  namespace sc = hal::socketcan;
  const Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (!set_open_ || bus.off || f.is_error() || f.is_extended() || f.is_rtr()) return false;
  const std::uint32_t id = f.std_id();
  if (id == 0 || id > sc::kMaxNode || bus.node_to_driver[id] < 0) return false;
  const auto ai = static_cast<std::size_t>(bus.node_to_driver[id]);
  if (!in_set_[ai] && !dropped_set_[ai]) return false;
  sc::DriverCommand c;
  return sc::DecodeCommand(f.data.data(), f.len, drivers_[ai].spec().ranges, &c, nullptr) ==
         sc::CommandKind::kImpedance;
}

void BusSimulator::HandleFrame(int b, const hal::socketcan::CanFrame& f) {
  namespace sc = hal::socketcan;
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (bus.off) {
    ++res_.rx_dropped;
    return;
  }
  if (f.is_error() || f.is_extended() || f.is_rtr()) {
    ++res_.rx_unknown;
    return;
  }
  const std::uint32_t id = f.std_id();
  if (id == 0 || id > sc::kMaxNode || bus.node_to_driver[id] < 0) {
    ++res_.rx_unknown;
    return;
  }
  const int a = bus.node_to_driver[id];
  const auto ai = static_cast<std::size_t>(a);
  sc::DriverCommand c;
  sc::Special sp = sc::Special::kNone;
  const sc::CommandKind kind = sc::DecodeCommand(f.data.data(), f.len, drivers_[ai].spec().ranges, &c, &sp);
  if (kind == sc::CommandKind::kMalformed) {
    ++res_.rx_malformed;
    return;
  }
  if (Drop(b, a, Direction::kRx)) {
    ++res_.rx_dropped;
    if (kind == sc::CommandKind::kImpedance) {
      dropped_set_[ai] = true;
      set_open_ = true;
    }
    return;
  }
  const DriverEmulator::Rx rx = drivers_[ai].OnFrame(f, world_.joints().joint[ai]);
  switch (rx) {
    case DriverEmulator::Rx::kImpedance:
      in_set_[ai] = true;
      set_open_ = true;
      if (c.kp > 0.0) set_controlled_ = true;
      ++set_commands_;
      break;
    case DriverEmulator::Rx::kEnable:
      ++res_.enables;
      disabled_after_enable_[ai] = false;
      SendReply(a);
      break;
    case DriverEmulator::Rx::kDisable:
      ++res_.disables;
      if (drivers_[ai].enabled_once()) disabled_after_enable_[ai] = true;
      SendReply(a);
      if (AllDisabled()) res_.session_over = true;
      break;
    case DriverEmulator::Rx::kSetZero: SendReply(a); break;
    case DriverEmulator::Rx::kMalformed: ++res_.rx_malformed; break;
  }
}

void BusSimulator::ActivateBusFaults() {
  namespace sc = hal::socketcan;
  for (FaultSpec& f : faults_) {
    Bus& bus = buses_[static_cast<std::size_t>(f.bus)];
    if (f.kind == FaultKind::kBusOff) {
      if (step_ == f.start_step) {
        // The controller reports bus-off, then the bus carries nothing until it restarts.
        Send(f.bus, sc::MakeErrorFrame(CAN_ERR_BUSOFF, 0));
        bus.off = true;
        f.effective_step = step_;
        ++f.frames_affected;
      } else if (step_ == f.end_step && bus.off) {
        bus.off = false;
        Send(f.bus, sc::MakeErrorFrame(CAN_ERR_RESTARTED, 0));
      }
    } else if (f.kind == FaultKind::kErrorPassive && step_ == f.start_step) {
      Send(f.bus, sc::MakeErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE));
      f.effective_step = step_;
      ++f.frames_affected;
    }
  }
}

void BusSimulator::Step() {
  core::JointCommandSet wc;
  const core::JointSample& js = world_.joints();
  for (int a = 0; a < core::kNumActuated; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    drivers_[ai].OnStep(dt_, in_set_[ai]);
    wc.joint[ai] = drivers_[ai].JointCommand(js.joint[ai]);
  }
  wc.cycle = static_cast<std::uint64_t>(step_);
  // The drivers' commands are finite with kp, kd >= 0 by construction (decoded from their ranges).
  if (world_.SetCommand(wc) != core::Status::kOk) ++res_.rejected_commands;
  if (world_.Step() != core::Status::kOk) {
    res_.diverged = true;
    set_open_ = false;
    return;
  }
  ++step_;
  res_.steps = step_;
  res_.sim_time_s = static_cast<double>(step_) * dt_;
  ActivateBusFaults();

  const sim::GroundTruth gt = world_.ground_truth();
  // Damping after control: the robot was controlled (kp > 0) before and every command of this set has kp = 0.
  if (set_commands_ > 0 && !set_controlled_ && res_.last_controlled_step >= 0 && res_.first_damping_step < 0)
    res_.first_damping_step = step_;
  if (set_controlled_) {
    res_.last_controlled_step = step_;
    res_.base_controlled_end = gt.q.head<3>();
    res_.min_height_controlled = std::min(res_.min_height_controlled, gt.base_height);
    res_.max_tilt_controlled = std::max(res_.max_tilt_controlled, gt.torso_tilt);
  }
  if (!res_.fell && (gt.base_height < 0.5 || gt.torso_tilt > M_PI / 4.0)) {
    res_.fell = true;
    res_.fell_at_s = res_.sim_time_s;
    res_.fell_under_control = set_controlled_;
  }

  for (int a = 0; a < core::kNumActuated; ++a)
    if (in_set_[static_cast<std::size_t>(a)]) SendReply(a);
  for (int a = 0; a < core::kNumActuated; ++a) {
    auto& q = delayed_[static_cast<std::size_t>(a)];
    while (!q.empty() && q.front().due_step <= step_) {
      Send(bus_of_[static_cast<std::size_t>(a)], q.front().frame);
      ++res_.replies;
      q.pop_front();
    }
  }
  SendImu();
  if (obstacles_ && (world_.config().num_obstacles > 0 || step_ % 100 == 0)) {
    if (obstacles_->Send(world_.obstacle_states(world_.time()))) ++res_.obstacle_datagrams;
  }
  std::uint64_t timeouts = 0;
  for (const auto& d : drivers_) timeouts += d.timeouts();
  res_.driver_timeouts = timeouts;
  in_set_.fill(false);
  dropped_set_.fill(false);
  set_open_ = false;
  set_controlled_ = false;
  set_commands_ = 0;
}

void BusSimulator::SendReply(int a) {
  namespace sc = hal::socketcan;
  const auto ai = static_cast<std::size_t>(a);
  const int b = bus_of_[ai];
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (bus.off) return;
  std::uint8_t extra = 0;
  for (FaultSpec& f : faults_) {
    if (!Active(f) || !Applies(f, b, a)) continue;
    if (f.kind == FaultKind::kSilent) {
      if (f.effective_step < 0) f.effective_step = step_;
      ++f.frames_affected;
      return;
    }
    if (f.kind == FaultKind::kDriverError) {
      extra = static_cast<std::uint8_t>(extra | f.flags);
      if (f.effective_step < 0) f.effective_step = step_;
      ++f.frames_affected;
    }
  }
  sc::CanFrame fr = drivers_[ai].MakeReply(world_.joints().joint[ai], bus.fd, bus.brs, extra);
  for (FaultSpec& f : faults_) {
    if (!Active(f) || !Applies(f, b, a)) continue;
    bool hit = true;
    switch (f.kind) {
      case FaultKind::kOutOfRange:
        // The driver's encoder value sits at the top rail of its range (beyond the joint's limits by design).
        if (f.field == Field::kPosition) {
          fr.data[1] = 0xFF;
          fr.data[2] = 0xFF;
        } else if (f.field == Field::kVelocity) {
          fr.data[3] = 0xFF;
          fr.data[4] = static_cast<std::uint8_t>(fr.data[4] | 0xF0U);
        } else {
          fr.data[4] = static_cast<std::uint8_t>(fr.data[4] | 0x0FU);
          fr.data[5] = 0xFF;
        }
        break;
      case FaultKind::kCorrupt:
        if (f.mode == CorruptMode::kNode) {
          fr.data[0] = static_cast<std::uint8_t>((fr.data[0] & 0x80U) | ((fr.data[0] ^ 0x55U) & 0x7FU));
        } else if (f.mode == CorruptMode::kLength) {
          fr.len = 6;
        } else {
          std::uniform_int_distribution<int> byte(0, 255);
          for (std::size_t i = 0; i < sc::kReplyBytes; ++i) fr.data[i] = static_cast<std::uint8_t>(byte(rng_));
        }
        break;
      case FaultKind::kDelay:
        delayed_[ai].push_back(Pending{step_ + f.cycles, fr});
        if (f.effective_step < 0) f.effective_step = step_;
        ++f.frames_affected;
        return;
      default: hit = false; break;
    }
    if (hit) {
      if (f.effective_step < 0) f.effective_step = step_;
      ++f.frames_affected;
    }
  }
  if (Drop(b, a, Direction::kTx)) {
    ++res_.tx_dropped;
    return;
  }
  Send(b, fr);
  ++res_.replies;
}

void BusSimulator::SendImu() {
  namespace sc = hal::socketcan;
  const int b = topo_.imu.bus;
  const Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (bus.off || !bus.transport) return;
  sc::CanFrame frames[3];
  const int n = sc::EncodeImu(world_.imu(), imu_seq_++, topo_.imu.ranges, topo_.imu.base_id, bus.fd, bus.brs, frames);
  for (int i = 0; i < n; ++i) Send(b, frames[i]);
  ++res_.imu_samples;
}

void BusSimulator::Send(int b, const hal::socketcan::CanFrame& f) {
  Bus& bus = buses_[static_cast<std::size_t>(b)];
  if (!bus.transport) return;
  const core::Status st = bus.transport->Send(f);
  if (st == core::Status::kOk) {
    ++res_.tx_frames;
  } else if (st == core::Status::kWouldBlock) {
    ++res_.tx_would_block;
  } else if (bus.transport->last_errno() == EPIPE || bus.transport->last_errno() == ECONNRESET) {
    res_.peer_closed = true;
  }
}

int BusSimulator::Run() {
  for (std::size_t b = 0; b < topo_.buses.size(); ++b)
    if (!buses_[b].transport) throw core::ConfigError("busim: bus " + topo_.buses[b].interface + " has no transport");
  double last_rx = WallS(), last_imu = last_rx;
  SendImu();
  while (!g_stop.load()) {
    pollfd fds[hal::socketcan::kMaxBuses];
    nfds_t n = 0;
    for (std::size_t b = 0; b < topo_.buses.size(); ++b) {
      fds[n].fd = buses_[b].transport->fd();
      fds[n].events = POLLIN;
      fds[n].revents = 0;
      ++n;
    }
    bool held = false;
    for (std::size_t b = 0; b < topo_.buses.size(); ++b) held = held || buses_[b].has_held;
    const double wait_s = held ? 0.0 : (set_open_ ? cfg_.quiet_s : cfg_.idle_imu_s);
    (void)::poll(fds, n, static_cast<int>(std::ceil(wait_s * 1e3)));
    bool got = false;
    bool blocked = false;  // some bus holds a command of the next set
    for (std::size_t b = 0; b < topo_.buses.size() && !res_.peer_closed; ++b) {
      Bus& bus = buses_[b];
      for (int k = 0; k < 256; ++k) {
        hal::socketcan::CanFrame f;
        if (bus.has_held) {
          f = bus.held;
          bus.has_held = false;
        } else {
          const core::Status st = bus.transport->Receive(&f);
          if (st == core::Status::kWouldBlock) break;
          if (st == core::Status::kInvalidInput) {
            ++res_.rx_malformed;
            continue;
          }
          if (st != core::Status::kOk) {
            const int e = bus.transport->last_errno();
            if (e == EPIPE || e == ECONNRESET) res_.peer_closed = true;
            ++res_.rx_errors;
            break;
          }
          ++res_.rx_frames;
          got = true;
        }
        // A second impedance command for a driver already in the open set belongs to the next set: keep it
        // (this bus waits) until the open set is stepped. Buses are drained one after the other, so without this
        // a queue holding two cycles would split sets.
        if (NextSetCommand(static_cast<int>(b), f)) {
          bus.held = f;
          bus.has_held = true;
          blocked = true;
          break;
        }
        HandleFrame(static_cast<int>(b), f);
        if (res_.diverged) break;
      }
    }
    const double now = WallS();
    if (got) last_rx = now;
    if (set_open_ && !res_.diverged) {
      const bool complete = SetComplete();
      // Complete, or as complete as it will get: the host has moved on (blocked), or went quiet.
      if (complete || blocked || now - last_rx >= cfg_.quiet_s) {
        if (!complete) ++res_.incomplete_sets;
        Step();
        last_imu = now;
      }
    }
    if (!set_open_ && now - last_imu >= cfg_.idle_imu_s) {
      SendImu();
      last_imu = now;
    }
    if (res_.diverged || res_.session_over || res_.peer_closed) break;
    if (now - last_rx > cfg_.idle_exit_s) {
      res_.idle_exit = true;
      break;
    }
    if (static_cast<double>(step_) * dt_ >= cfg_.max_sim_s) break;
  }
  res_.signalled = g_stop.load();
  return res_.diverged ? 1 : 0;
}

std::string BusSimulator::ResultLine() const {
  std::ostringstream o;
  o.precision(6);
  const core::Vec3 d = res_.base_controlled_end - res_.base_start;
  o << "STRIDER-BUSIM RESULT steps=" << res_.steps << " sim_time_s=" << res_.sim_time_s
    << " fell=" << (res_.fell ? 1 : 0) << " fell_at_s=" << res_.fell_at_s
    << " fell_under_control=" << (res_.fell_under_control ? 1 : 0)
    << " last_controlled_step=" << res_.last_controlled_step << " first_damping_step=" << res_.first_damping_step
    << " moved_x=" << d.x() << " moved_y=" << d.y() << " min_height_controlled=" << res_.min_height_controlled
    << " max_tilt_controlled=" << res_.max_tilt_controlled << " incomplete_sets=" << res_.incomplete_sets
    << " rx_frames=" << res_.rx_frames << " rx_malformed=" << res_.rx_malformed << " rx_unknown=" << res_.rx_unknown
    << " rx_dropped=" << res_.rx_dropped << " tx_frames=" << res_.tx_frames << " tx_dropped=" << res_.tx_dropped
    << " tx_would_block=" << res_.tx_would_block << " replies=" << res_.replies << " imu_samples=" << res_.imu_samples
    << " obstacle_datagrams=" << res_.obstacle_datagrams << " driver_timeouts=" << res_.driver_timeouts
    << " rejected_commands=" << res_.rejected_commands << " enables=" << res_.enables << " disables=" << res_.disables
    << " session_over=" << (res_.session_over ? 1 : 0) << " peer_closed=" << (res_.peer_closed ? 1 : 0)
    << " idle_exit=" << (res_.idle_exit ? 1 : 0) << " diverged=" << (res_.diverged ? 1 : 0)
    << " signalled=" << (res_.signalled ? 1 : 0) << " faults=" << faults_.size();
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultSpec& f = faults_[i];
    o << " fault" << i << "=" << ToString(f.kind) << ":" << f.target << ":" << f.start_step << ":" << f.effective_step
      << ":" << f.frames_affected;
  }
  return o.str();
}

}  // namespace strider::busim
